"""The calibrated closures the validation figures draw (docs/validation.md, "The calibrated
closures"; each file a `segmix calibrate -o` case, its command and fit in its header and in
the .txt beside it, dem_reference/calibrated/README.md). One place, read by
scripts/plot_campaign.py and scripts/plot_closures.py; the CTest of the figures reads the
paths back from the figures' JSON.
"""
CLOSURES = {
    # the power law in P and gdot (docs/model.md section 7.2) with the walls' damping of D
    # (section 7.3: r = 0.1, l = 4 mm), all fifteen size conditions (three depths; five shear
    # rates at X = 4), every condition's fills pooled (X = 1, 4, 10, 20 at gdot = 25, X = 4 at
    # 15 and 40), settled plateaus,
    # C_D = 0.040, yR_f against the continuum's steady state: the size closure that holds the
    # conditions out best, fitted on all the size evidence
    "size": ("dem_reference/calibrated/size_power_law_wall0.1_15conditions_allfills_steady_CD040_spread0.toml",
             "power law, walls' damping of D (15 conditions)"),
    # the density power law with the walls' damping of D (r = 0.1, l = 3 mm), eleven density
    # conditions (the shallow bed included), fills pooled (the three of X = 4 run to 100-125 s),
    # settled plateaus, C_D = 0.040, yR_f weighted with a 4 % spread between fills
    "density": ("dem_reference/calibrated/density_power_law_wall0.1_11conditions_shallow_steady_CD040_spread0.04.toml",
                "power law, walls' damping of D (11 conditions)"),
}
