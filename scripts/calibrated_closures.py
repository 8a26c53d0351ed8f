"""The calibrated closures the validation figures draw (docs/validation.md, "The calibrated
closures"; each file a `segmix calibrate -o` case, its command and fit in its header and in
the .txt beside it, dem_reference/calibrated/README.md). One place, read by
scripts/plot_campaign.py and scripts/plot_closures.py; the CTest of the figures reads the
paths back from the figures' JSON.
"""
CLOSURES = {
    # the exponential in the shear rate with the pressure exponent sloped in ln gdot (docs/model.md
    # section 7.2: S = K P^(-1/2) (P/P_ref)^(1/2 - n - c ln gdot*) exp(-beta gdot*)) and the
    # walls' damping of D (section 7.3: r = 0.1, l = 4 mm), all twenty-four size conditions
    # (three depths; five shear rates at X = 4, four at X = 1, 10 and 20, two at X = 2, X = 15
    # at 10 1/s), every condition's fills pooled (two at X = 20 and 40 1/s, three at 10),
    # settled plateaus, C_D = 0.040, yR_f against the continuum's steady state: the size closure
    # that holds the conditions out best (5.6 %; the power law 9.4 %)
    "size": ("dem_reference/calibrated/size_exponential_sloped_wall0.1_24conditions_steady_CD040_spread0.toml",
             "exponential in gdot, sloped n, walls' damping of D (24 conditions)"),
    # the density power law with the walls' damping of D (r = 0.1, l = 3 mm), eleven density
    # conditions (the shallow bed included), fills pooled (the three of X = 4 run to 100-125 s),
    # settled plateaus, C_D = 0.040, yR_f weighted with a 4 % spread between fills
    "density": ("dem_reference/calibrated/density_power_law_wall0.1_11conditions_shallow_steady_CD040_spread0.04.toml",
                "power law, walls' damping of D (11 conditions)"),
}
