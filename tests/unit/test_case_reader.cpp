// Case files: typed access, defaults recorded in the resolved case, --set overrides, and the
// rejection of unknown keys, wrong types and non-physical values with messages naming the key.

#include <gtest/gtest.h>

#include <cmath>

#include "segmix/config/calibration_envelope.hpp"
#include "segmix/config/case.hpp"
#include "support.hpp"

using namespace segmix;

namespace {
std::string message_of(std::vector<std::string> overrides) {
  try {
    test_support::make_case(std::move(overrides));
  } catch (const config::InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(CaseReader, DefaultCaseDerivedQuantities) {
  const auto c = test_support::make_case({});
  EXPECT_EQ(c.mixture.kind, config::MixtureKind::Size);
  EXPECT_DOUBLE_EQ(c.mixture.d_bar(), 0.003);
  EXPECT_DOUBLE_EQ(c.rho_B(), 1500.0);
  EXPECT_NEAR(c.lithostatic(), 367.5, 1e-12);
  EXPECT_NEAR(c.overburden(), 367.5, 1e-12);
  EXPECT_FALSE(c.p_crit().has_value());
  EXPECT_NEAR(c.diffusivity(), 1.89e-6, 1e-20);
}

TEST(CaseReader, OverridesApplyAndAreTyped) {
  const auto c = test_support::make_case({"flow.overburden_lithostatic=10", "model.pressure=local",
                                          "model.p_crit_lithostatic=20", "numerics.cells=64"});
  EXPECT_NEAR(c.overburden(), 3675.0, 1e-9);
  EXPECT_EQ(c.model.pressure, config::PressureMode::Local);
  EXPECT_NEAR(*c.p_crit(), 7350.0, 1e-9);
  EXPECT_EQ(c.numerics.cells, 64);
}

TEST(CaseReader, OverrideReplacesTheAlternativeKeyOfTheFile) {
  const auto c = test_support::make_case({"flow.overburden=100"});  // file: overburden_lithostatic
  EXPECT_DOUBLE_EQ(c.overburden(), 100.0);
  EXPECT_FALSE(c.flow.overburden_lithostatic.has_value());
}

TEST(CaseReader, ResolvedCaseRecordsDefaults) {
  const auto c = test_support::make_case({});
  EXPECT_NE(c.resolved_toml.find("C_D = 0.042"), std::string::npos);
  EXPECT_NE(c.resolved_toml.find("rtol"), std::string::npos);
  EXPECT_NE(c.resolved_json.find("\"shear_rate\""), std::string::npos);
}

TEST(CaseReader, RejectsWithKeyAndReason) {
  EXPECT_EQ(message_of({"flow.shear_rat=5"}),
            "<built-in default case>: flow.shear_rat (from --set): unknown key");
  EXPECT_EQ(message_of({"flow.shear_rate=\"fast\""}),
            "<built-in default case>: flow.shear_rate (from --set): expected a number, got a "
            "string \"fast\"");
  EXPECT_EQ(message_of({"mixture.d_L=0.001"}),
            "<built-in default case>: mixture.d_L (from --set): = 0.001 must exceed mixture.d_S = "
            "0.002");
  EXPECT_EQ(message_of({"numerics.cells=2"}),
            "<built-in default case>: numerics.cells (from --set): must be at least 3, got 2");
  EXPECT_EQ(message_of({"model.pressure=median"}),
            "<built-in default case>: model.pressure (from --set): \"median\" is not one of "
            "\"mean\" or \"local\"");
  EXPECT_EQ(message_of({"flow.overburden=100", "flow.overburden_lithostatic=2"}),
            "<built-in default case>: flow.overburden (from --set): give exactly one of "
            "flow.overburden (Pa) and flow.overburden_lithostatic (multiples of rho_B g h), not "
            "both");
  EXPECT_EQ(message_of({"bogus"}), "--set: bogus: expected SECTION.KEY=VALUE");
}

// [calibration] (written by segmix calibrate -o): every key read into the case, an empty or
// absent section is no calibration, and each rule's refusal names its key.
TEST(CaseReader, CalibrationSectionIsParsedAndItsRulesNameTheKey) {
  const auto c = test_support::make_case(
      {"calibration.runs=4", "calibration.shear_rate_min=5", "calibration.shear_rate_max=40",
       "calibration.overburden_lithostatic_min=0", "calibration.overburden_lithostatic_max=8",
       "calibration.height_min=0.02", "calibration.height_max=0.03",
       "calibration.held_out_yR_f_error=0.012"});
  ASSERT_TRUE(c.calibration.has_value());
  const auto& cal = *c.calibration;
  EXPECT_EQ(cal.runs, 4);
  EXPECT_EQ(cal.shear_rate->min, 5.0);
  EXPECT_EQ(cal.shear_rate->max, 40.0);
  EXPECT_EQ(cal.overburden_lithostatic->min, 0.0);
  EXPECT_EQ(cal.overburden_lithostatic->max, 8.0);
  EXPECT_EQ(cal.height->min, 0.02);
  EXPECT_EQ(cal.height->max, 0.03);
  EXPECT_EQ(cal.held_out_yR_f_error, 0.012);
  EXPECT_NE(c.resolved_toml.find("[calibration]"), std::string::npos) << c.resolved_toml;
  EXPECT_FALSE(test_support::make_case({}).calibration.has_value());
  // a range alone is a section; the others stay unset
  const auto one =
      test_support::make_case({"calibration.height_min=0.02", "calibration.height_max=0.02"});
  ASSERT_TRUE(one.calibration.has_value());
  EXPECT_FALSE(one.calibration->runs.has_value());
  EXPECT_FALSE(one.calibration->shear_rate.has_value());

  EXPECT_EQ(message_of({"calibration.shear_rate_min=50", "calibration.shear_rate_max=40"}),
            "<built-in default case>: calibration.shear_rate_min (from --set): = 50 exceeds "
            "calibration.shear_rate_max = 40");
  EXPECT_EQ(message_of({"calibration.height_min=0.02"}),
            "<built-in default case>: calibration.height_min (from --set): is given without "
            "calibration.height_max: a range needs both ends");
  EXPECT_EQ(message_of({"calibration.overburden_lithostatic_max=8"}),
            "<built-in default case>: calibration.overburden_lithostatic_max (from --set): is "
            "given without calibration.overburden_lithostatic_min: a range needs both ends");
  EXPECT_EQ(message_of({"calibration.shear_rate_min=-5", "calibration.shear_rate_max=40"}),
            "<built-in default case>: calibration.shear_rate_min (from --set): must be positive, "
            "got -5");
  EXPECT_EQ(message_of({"calibration.held_out_yR_f_error=-0.1"}),
            "<built-in default case>: calibration.held_out_yR_f_error (from --set): must be >= 0, "
            "got -0.1");
  EXPECT_EQ(message_of({"calibration.runs=0"}),
            "<built-in default case>: calibration.runs (from --set): must be at least 1, got 0");
  EXPECT_EQ(message_of({"calibration.shear_rate=5"}),
            "<built-in default case>: calibration.shear_rate (from --set): unknown key");
  // from a file: the file named, no "(from --set)"
  auto reader =
      config::CaseReader::from_string(std::string(config::default_case_toml()) +
                                          "[calibration]\nheight_min = 0.03\nheight_max = 0.02\n",
                                      "cal.toml");
  try {
    config::parse_case(reader);
    ADD_FAILURE() << "a reversed range was accepted";
  } catch (const config::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "cal.toml: calibration.height_min: = 0.03 exceeds calibration.height_max = 0.02");
  }
}

// The envelope (config/calibration_envelope.hpp): each range the case leaves, in the order
// shear rate, overburden, height, with the value as the note quotes it; the ends themselves are
// inside, and an overburden in Pa is compared in multiples of rho_B g h (367.5 Pa here).
TEST(CaseReader, CalibrationEnvelopeListsTheRangesTheCaseLeaves) {
  const std::vector<std::string> section{
      "calibration.runs=2", "calibration.shear_rate_min=5", "calibration.shear_rate_max=40",
      "calibration.overburden_lithostatic_min=1", "calibration.overburden_lithostatic_max=8"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.begin(), section.begin(), section.end());
    return test_support::make_case(more);
  };
  const auto at_the_ends = config::calibration_envelope(with({"flow.shear_rate=40"}));
  ASSERT_TRUE(at_the_ends.has_value());
  EXPECT_TRUE(at_the_ends->within());
  EXPECT_EQ(at_the_ends->runs, 2);
  EXPECT_FALSE(at_the_ends->held_out_yR_f_error.has_value());
  EXPECT_TRUE(config::calibration_envelope(with({"flow.overburden=2940"}))->within());  // 8 exactly

  const auto c = with({"flow.shear_rate=2.5", "flow.overburden=3675", "flow.height=1"});
  const auto e = config::calibration_envelope(c);
  ASSERT_TRUE(e.has_value());
  EXPECT_FALSE(e->within());
  ASSERT_EQ(e->outside.size(), 2u);  // no height range given: height is not checked
  EXPECT_EQ(e->outside[0].quantity, "flow.shear_rate");
  EXPECT_EQ(e->outside[0].value, 2.5);
  EXPECT_EQ(e->outside[1].quantity, "flow.overburden_lithostatic");
  EXPECT_NEAR(e->outside[1].value, 3675.0 / (1500.0 * 9.8 * 1.0), 1e-12);
  EXPECT_EQ(config::describe(c, e->outside[0]),
            "<built-in default case>: flow.shear_rate = 2.5 1/s is outside the calibration's DEM "
            "runs (5-40 1/s): the closure is extrapolated");
  EXPECT_EQ(config::describe(c, e->outside[1]),
            "<built-in default case>: flow.overburden = 3675 Pa = 0.25 rho_B g h is outside the "
            "calibration's DEM runs (1-8 rho_B g h): the closure is extrapolated");
  EXPECT_FALSE(config::calibration_envelope(test_support::make_case({})).has_value());
}

TEST(CaseReader, MalformedTomlNamesLine) {
  try {
    config::CaseReader::from_string("[flow]\nshear_rate = = 5\n", "x.toml");
    FAIL() << "no error";
  } catch (const config::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.toml: malformed TOML at line 2"), std::string::npos)
        << e.what();
  }
}

// The segregation prefactors are case keys (defaults 0.26 and 0.081, docs/model.md section 2):
// S scales with them, only the mixture's own is read, and a cutoff shape needs a cutoff.
TEST(CaseReader, SegregationPrefactorsAndCutoffShape) {
  const auto base = test_support::make_case({});
  EXPECT_EQ(base.model.S_size_prefactor, 0.26);
  EXPECT_NE(base.resolved_toml.find("S_size_prefactor = 0.26"), std::string::npos);
  EXPECT_EQ(base.resolved_toml.find("S_density_prefactor"), std::string::npos);
  const auto c = test_support::make_case({"model.S_size_prefactor=0.39"});
  EXPECT_NEAR(c.segregation_prefactor() / base.segregation_prefactor(), 1.5, 1e-15);
  EXPECT_EQ(message_of({"model.S_density_prefactor=0.1"}),
            "<built-in default case>: model.S_density_prefactor (from --set): belongs to density "
            "mixtures, but mixture.kind = \"size\"");
  EXPECT_EQ(
      message_of({"model.S_size_prefactor=0"}),
      "<built-in default case>: model.S_size_prefactor (from --set): must be positive, got 0");
  EXPECT_EQ(message_of({"model.cutoff=smooth"}),
            "<built-in default case>: model.cutoff (from --set): needs a critical pressure: "
            "model.p_crit or model.p_crit_lithostatic");
  const auto s = test_support::make_case({"model.p_crit_lithostatic=2", "model.cutoff=smooth"});
  EXPECT_EQ(s.segregation_field_params().cutoff, physics::CutoffShape::Smooth);
  // the knee: S_pressure_exponent is its exponent above P_crit, and K is not rescaled by the
  // power law's reference pressure (P_crit is the knee's scale); mean pressure only
  const auto k = test_support::make_case(
      {"model.p_crit_lithostatic=2", "model.cutoff=knee", "model.S_pressure_exponent=0.8"});
  EXPECT_EQ(k.segregation_field_params().cutoff, physics::CutoffShape::Knee);
  EXPECT_EQ(k.segregation_field_params().knee_exponent, 0.8);
  EXPECT_EQ(k.segregation_field_params().pressure_exponent, 0.5);
  EXPECT_EQ(k.segregation_field_params().K, s.segregation_field_params().K);
  EXPECT_EQ(message_of({"model.p_crit_lithostatic=2", "model.cutoff=knee", "model.pressure=local"}),
            "<built-in default case>: model.cutoff (from --set): = \"knee\" is for the mean "
            "pressure (no closed-form integral over a cell with the local one); set "
            "model.pressure = \"mean\" or use another cutoff");
  EXPECT_EQ(message_of({"model.I_c=0.1", "model.p_crit_lithostatic=2", "model.cutoff=knee"}),
            "<built-in default case>: model.I_c (from --set): cannot be combined with "
            "model.cutoff = \"knee\" (the product has no closed-form integral over a cell); "
            "use the step cutoff or leave the cutoff out");
  // the inertial weakening: a = gdot d_bar sqrt(rho_bar) / I_c, recorded in the resolved case
  const auto w = test_support::make_case({"model.I_c=0.2"});
  EXPECT_NEAR(w.segregation_field_params().inertial_scale,
              w.flow.shear_rate * w.mixture.d_bar() * std::sqrt(w.mixture.rho_bar()) / 0.2, 1e-12);
  EXPECT_NE(w.resolved_toml.find("I_c = 0.2"), std::string::npos);
  EXPECT_EQ(base.segregation_field_params().inertial_scale, 0.0);
  EXPECT_EQ(message_of({"model.I_c=-1"}),
            "<built-in default case>: model.I_c (from --set): must be positive, got -1");
  EXPECT_EQ(message_of({"model.I_c=0.1", "model.p_crit_lithostatic=2", "model.cutoff=smooth"}),
            "<built-in default case>: model.I_c (from --set): cannot be combined with "
            "model.cutoff = \"smooth\" (the product has no closed-form integral over a cell); "
            "use the step cutoff or leave the cutoff out");
  // the power law S = K P^(-1/2) (P/(rho_bar g d_bar))^(1/2 - n) (gdot sqrt(d_bar/g))^(-alpha):
  // the field gets K' = K (rho_bar g d_bar)^(n - 1/2) (gdot sqrt(d_bar/g))^(-alpha) and n
  const auto q =
      test_support::make_case({"model.S_pressure_exponent=0.75", "model.S_shear_exponent=0.5"});
  const double P_ref = q.mixture.rho_bar() * q.flow.gravity * q.mixture.d_bar();
  const double rate = q.flow.shear_rate * std::sqrt(q.mixture.d_bar() / q.flow.gravity);
  EXPECT_NEAR(q.segregation_field_params().K,
              q.segregation_prefactor() * std::pow(P_ref, 0.25) * std::pow(rate, -0.5),
              1e-12 * q.segregation_field_params().K);
  EXPECT_EQ(q.segregation_field_params().pressure_exponent, 0.75);
  EXPECT_NE(q.resolved_toml.find("S_pressure_exponent = 0.75"), std::string::npos);
  EXPECT_NE(q.resolved_toml.find("S_shear_exponent = 0.5"), std::string::npos);
  // the exponent's growth: gdot*^(-alpha) exp(-beta gdot*), gdot* = 0.0875 at this case's
  // 5 1/s; beta = 0.5 adds exp(-0.0437) = 0.9572 to the power law's K'
  const auto x =
      test_support::make_case({"model.S_pressure_exponent=0.75", "model.S_shear_exponent=0.5",
                               "model.S_shear_exponent_growth=0.5"});
  EXPECT_NEAR(x.segregation_field_params().K / q.segregation_field_params().K,
              std::exp(-0.5 * rate), 1e-12);
  EXPECT_NEAR(std::exp(-0.5 * rate), 0.95720, 1e-5);
  EXPECT_NE(x.resolved_toml.find("S_shear_exponent_growth = 0.5"), std::string::npos);
  EXPECT_EQ(message_of({"model.S_shear_exponent_growth=25"}),
            "<built-in default case>: model.S_shear_exponent_growth (from --set): must lie in "
            "[-20, 20], got 25");
  // the defaults leave the manuscript's field untouched, bitwise
  EXPECT_EQ(base.segregation_field_params().K, base.segregation_prefactor());
  EXPECT_EQ(base.segregation_field_params().pressure_exponent, 0.5);
  EXPECT_EQ(message_of({"model.S_pressure_exponent=2"}),
            "<built-in default case>: model.S_pressure_exponent (from --set): must lie in [0, 2), "
            "got 2");
  EXPECT_EQ(message_of({"model.S_pressure_exponent=1", "model.pressure=local",
                        "flow.overburden_lithostatic=0"}),
            "<built-in default case>: model.S_pressure_exponent (from --set): = 1 makes S = K "
            "P^(-n) unintegrable at the top wall, where P = 0 without overburden in local mode; "
            "use n < 1 or an overburden");
  EXPECT_EQ(message_of({"model.S_pressure_exponent=0.8", "model.I_c=0.1"}),
            "<built-in default case>: model.S_pressure_exponent (from --set): = 0.8 cannot be "
            "combined with model.I_c (no closed-form integral over a cell); keep 0.5 or leave the "
            "other out");
  // the exponent's slope with the shear rate, n(gdot) = n + c ln(gdot sqrt(d_bar/g)): at this
  // case's gdot (5 1/s, d_bar 3 mm: ln 0.0875 = -2.44) n = 0.9 and c = 0.2 give 0.413, and the
  // field is the power law's at that exponent
  const auto sl = test_support::make_case(
      {"model.S_pressure_exponent=0.9", "model.S_pressure_exponent_slope=0.2"});
  const double n_here = 0.9 + 0.2 * std::log(rate);
  EXPECT_NEAR(n_here, 0.41273504488776, 1e-13);
  EXPECT_EQ(sl.pressure_exponent(), n_here);
  EXPECT_EQ(sl.segregation_field_params().pressure_exponent, n_here);
  EXPECT_NEAR(sl.segregation_field_params().K,
              sl.segregation_prefactor() * std::pow(P_ref, n_here - 0.5),
              1e-12 * sl.segregation_field_params().K);
  EXPECT_NE(sl.resolved_toml.find("S_pressure_exponent_slope = 0.2"), std::string::npos);
  EXPECT_EQ(base.pressure_exponent(), 0.5);
  EXPECT_EQ(q.pressure_exponent(), 0.75);
  EXPECT_EQ(
      message_of({"model.S_pressure_exponent_slope=0.3"}),
      "<built-in default case>: model.S_pressure_exponent_slope (from --set): gives the "
      "pressure exponent n + c ln(gdot sqrt(d_bar/g)) = -0.23089743266835294 at flow.shear_rate "
      "= 5, "
      "outside [0, 2)");
  EXPECT_EQ(
      message_of({"model.S_pressure_exponent=1.8", "model.S_pressure_exponent_slope=0.2",
                  "model.pressure=local", "flow.overburden_lithostatic=0"}),
      "<built-in default case>: model.S_pressure_exponent_slope (from --set): (the pressure "
      "exponent at this shear rate) = 1.3127350448877646 makes S = K P^(-n) unintegrable at the "
      "top wall, where P = 0 without overburden in local mode; use n < 1 or an overburden");
  EXPECT_EQ(message_of({"model.S_pressure_exponent_slope=0.1", "model.p_crit_lithostatic=2",
                        "model.cutoff=smooth"}),
            "<built-in default case>: model.S_pressure_exponent_slope (from --set): = 0.1 cannot "
            "be combined with model.cutoff = \"smooth\" (no closed-form integral over a cell); "
            "keep 0 or leave the other out");
}
