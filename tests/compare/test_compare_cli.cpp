// `segmix compare` end to end.
//
// 1. A "DEM run" that IS the continuum model: a file in segmix's DEM layout whose yR(t) and
//    profiles come from the 1D transient of the same case (size mixture 2/4 mm, h = 25 mm,
//    P = rho_B g h, gdot = 25 1/s, C_D = 0.042, mixed start; yR(t) with seeded Gaussian noise of
//    sd 0.003, profiles in 1.5 mm bins every 0.1 s, MSD_z = 2 D t). compare must find what went
//    in: yR_f within 1 % (the plateau window starts at 4 tau, where the gap is e^-4 = 1.8 %
//    of the rise, so its mean sits up to ~0.7 % low), tau_DEM / tau_continuum within 3 % of 1
//    (the first 0.1 s profile window stands in for the start), the steady profile within 0.01
//    RMS (bin averaging), C_D = 0.042 to 1e-9 (measured: +0.20 %, 1.003, 0.0008).
// 2. Bad input: a file that is not a DEM run, a case of another mixture, an empty window, a
//    run too short to give D_z an uncertainty: exit 2, one line, nothing written.
// 2a. A bed that segregates 10^4 times slower: no relaxation to fit, so compare asks for
//    --window, and with one compares the DEM's yR_f over it with the continuum's steady one.
// 2d. The settled window (the default) moves the plateau's start on while yR drifts (a slow
//     second stage), and leaves a stationary plateau where 4 tau put it.
// 2c. Seeds of different lengths are pooled over the time all of them hold; runs sampled at
//    other times are refused. A run extended in stages (an extra sample at each stage's end):
//    alone, the continuum is interpolated there; pooled, those samples are left out.
// 2b. --versus (DEM against DEM): a run against itself agrees in every figure with z = 0; two
//    seeds of the noise of one truth agree (every z <= 2, u_x(y) chi^2/n <= 2); a run of
//    C_D = 0.063 against one of 0.042 differs in D_z and C_D by 50 % (z far above 2) and in tau.
// 3. Regression on the shipped 60 s run of the standard cell (dem_reference/, docs/validation.md):
//    the figures the documentation states stay what they are.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "../cli/cli_support.hpp"
#include "dressed_run.hpp"
#include "segmix/config/case.hpp"

using namespace segmix;
using namespace segmix::test_support;

namespace {

const char* kCase = R"([mixture]
kind = "size"
d_S = 0.002
d_L = 0.004
rho = 2500.0
phi = 0.6
[flow]
shear_rate = 25.0
height = 0.025
overburden_lithostatic = 1.0
[initial]
kind = "mixed"
c0 = 0.5
[run]
t_end = 25.0
output_interval = 0.05
)";

void write_continuum_as_dem(const std::filesystem::path& path) {
  test_support::write_continuum_as_dem(path, DressedRun{kCase});
}

}  // namespace

TEST(CompareCli, VersusHoldsTwoDemSidesFigureByFigure) {
  const auto dir = scratch_dir();
  write_file(dir / "case.toml", kCase);
  const auto dressed = [](std::string c, unsigned long seed) {
    DressedRun run{std::move(c), 0.003, 2e-7, seed};
    run.ux_noise = 0.002;
    return run;
  };
  write_continuum_as_dem(dir / "a.h5", dressed(kCase, 3));
  write_continuum_as_dem(dir / "b.h5", dressed(kCase, 4));
  std::string faster = std::string(kCase) + "[model]\nC_D = 0.063\n";
  write_continuum_as_dem(dir / "c.h5", dressed(faster, 5));
  auto versus = [&](const char* b) {
    const auto r = run_segmix(
        std::string("compare case.toml --json --dem a.h5 --diffusion-window plateau --versus ") + b,
        dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["versus"];
  };
  const auto self = versus("a.h5");
  for (const char* f : {"h", "phi", "yR_f", "tau", "D_z", "C_D"}) {
    EXPECT_EQ(self["figures"][f]["z"].get<double>(), 0.0) << f;
    EXPECT_TRUE(self["figures"][f]["agree"].get<bool>()) << f;
  }
  EXPECT_EQ(self["u_x"]["chi2_per_bin"].get<double>(), 0.0);
  const auto seeds = versus("b.h5");
  for (const char* f : {"yR_f", "tau", "D_z", "C_D"})
    EXPECT_TRUE(seeds["figures"][f]["agree"].get<bool>()) << f << seeds["figures"][f];
  EXPECT_GT(seeds["u_x"]["y"].size(), 10u);
  EXPECT_TRUE(seeds["u_x"]["agree"].get<bool>()) << seeds["u_x"]["chi2_per_bin"];
  const auto other = versus("c.h5");
  EXPECT_NEAR(other["figures"]["C_D"]["relative"].get<double>(), 0.042 / 0.063 - 1.0, 0.01);
  EXPECT_GT(other["figures"]["D_z"]["z"].get<double>(), 10.0);
  EXPECT_FALSE(other["figures"]["tau"]["agree"].get<bool>());
}

// Seeds extended to different lengths (the campaign's rule stops each when its own yR(t) has
// relaxed) are pooled: their mean yR(t), relaxation, detected window start and D_z over the
// sheared time all of them hold, and each run's plateau from that start to its own end. A 25 s
// and a 30 s run of one case (the 30 s run's first samples and their noise are those of a 25 s
// run of its seed) give the window start of the two 25 s runs, and a yR_f that is the mean of
// each run's own plateau (compare of each alone over [start, its end]). Runs sampled at other
// times are refused.
TEST(CompareCli, SeedsOfDifferentLengthsArePooledOverTheirCommonTime) {
  const auto dir = scratch_dir();
  write_file(dir / "case.toml", kCase);
  std::string longer = kCase;
  longer.replace(longer.find("t_end = 25.0"), 12, "t_end = 30.0");
  std::string coarser = kCase;
  coarser.replace(coarser.find("output_interval = 0.05"), 22, "output_interval = 0.1");
  write_continuum_as_dem(dir / "a.h5", DressedRun{kCase, 0.003, 0.0, 3});
  write_continuum_as_dem(dir / "b25.h5", DressedRun{kCase, 0.003, 0.0, 4});
  write_continuum_as_dem(dir / "b30.h5", DressedRun{longer, 0.003, 0.0, 4});
  write_continuum_as_dem(dir / "coarse.h5", DressedRun{coarser, 0.003, 0.0, 4});
  const auto equal = run_segmix("compare case.toml --json --dem a.h5 b25.h5", dir);
  const auto mixed = run_segmix("compare case.toml --json --dem a.h5 b30.h5", dir);
  ASSERT_EQ(equal.status, 0) << equal.err;
  ASSERT_EQ(mixed.status, 0) << mixed.err;
  const auto je = nlohmann::json::parse(equal.out), jm = nlohmann::json::parse(mixed.out);
  EXPECT_FALSE(je.contains("pooled_until"));
  EXPECT_EQ(jm["pooled_until"].get<double>(), 25.0);
  EXPECT_EQ(jm["window_ends"], nlohmann::json::parse("[25.0, 30.0]"));
  EXPECT_NEAR(jm["dem"]["tau"].get<double>(), je["dem"]["tau"].get<double>(),
              1e-9 * je["dem"]["tau"].get<double>());
  const double start = jm["dem"]["window"][0].get<double>();
  EXPECT_NEAR(start, je["dem"]["window"][0].get<double>(), 1e-9 * start);
  auto alone = [&](const char* run, double end) {
    const auto r = run_segmix(
        fmt::format("compare case.toml --json --dem {} --window {:.17g}:{}", run, start, end), dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["dem"]["yR_final"].get<double>();
  };
  const double mean = 0.5 * (alone("a.h5", 25.0) + alone("b30.h5", 30.0));
  EXPECT_NEAR(jm["dem"]["yR_final"].get<double>(), mean, 1e-12);
  const auto text = run_segmix("compare case.toml --dem a.h5 b30.h5", dir);
  EXPECT_NE(text.out.find("  runs of different lengths: yR(t), the relaxation and D_z over 0 to "
                          "25 s, the time every run holds; each run's plateau to its own end (25 "
                          "to 30 s)\n"),
            std::string::npos)
      << text.out;
  // A given window ends every run's plateau at one time, printed once.
  const auto given = run_segmix("compare case.toml --dem a.h5 b30.h5 --window 20:25", dir);
  EXPECT_NE(given.out.find("the time every run holds; each run's plateau to the window's end "
                           "(25 s)\n"),
            std::string::npos)
      << given.out;
  const auto bad = run_segmix("compare case.toml --dem a.h5 coarse.h5 -o out.h5", dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err,
            "segmix: error: coarse.h5: --dem: has 251 samples, 125 profile rows of 18 bins; a.h5 "
            "has 501, 250 and 18, and the two do not sample at the same times: several runs must "
            "be seeds of one case, with the same output interval\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out.h5"));
}

// A run stopped and extended (the campaign's restarts to a later t_end) holds an extra sample
// and profile row at the end of each stage, between two regular output times. Alone, the
// continuum's yR(t) is taken at those times too (interpolated over one interval): its RMS
// difference from the DEM's is a number, and its tau and that RMS within 1e-3 and 1 % of the
// unextended run's. (Read by index, as before, the transient fell one interval behind at each
// stage end and ran out before the series did: the RMS was NaN and tau the fit's fallback,
// t_end / 3.) The stage-end profile row, a window of no length, is not a plateau window: the
// plateau profile and interior index are the unextended run's, to the bit. Pooled with a fill
// extended at other times, the samples only one holds are left out: the mean series, its
// relaxation and window start, and the continuum's curves are the two unextended runs', to the
// bit.
TEST(CompareCli, ExtendedRunsStageEndsAreInterpolatedAloneAndLeftOutPooled) {
  const auto dir = scratch_dir();
  write_file(dir / "case.toml", kCase);
  DressedRun a{kCase, 0.003, 0.0, 3}, b{kCase, 0.003, 0.0, 4};
  write_continuum_as_dem(dir / "a.h5", a);
  write_continuum_as_dem(dir / "b.h5", b);
  a.stage_ends = {7.3125, 13.7071};  // off the 0.05 s output times
  b.stage_ends = {10.0172};
  write_continuum_as_dem(dir / "a_ext.h5", a);
  write_continuum_as_dem(dir / "b_ext.h5", b);
  auto compared = [&](const char* runs) {
    const auto r = run_segmix(fmt::format("compare case.toml --json --dem {}", runs), dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const auto plain = compared("a.h5"), extended = compared("a_ext.h5");
  for (const char* curve : {"continuum_case_C_D", "continuum_measured_C_D"}) {
    const auto &p = plain[curve], &e = extended[curve];
    ASSERT_TRUE(e["yR_t_rms"].is_number()) << e;
    EXPECT_TRUE(e["tau_converged"].get<bool>());
    EXPECT_NEAR(e["yR_t_rms"].get<double>(), p["yR_t_rms"].get<double>(),
                0.01 * p["yR_t_rms"].get<double>());
    EXPECT_NEAR(e["tau"].get<double>(), p["tau"].get<double>(), 1e-3 * p["tau"].get<double>());
  }
  // the stage-end profile row (a copy of the row before, over a window of no length) is not
  // one of the plateau's output windows: the plateau profile is the unextended run's, to the bit
  ASSERT_TRUE(plain["dem"].contains("yR_final_interior"));
  EXPECT_EQ(extended["dem"]["yR_final_interior"], plain["dem"]["yR_final_interior"]);
  EXPECT_EQ(extended["dem"]["yR_final_interior_error"], plain["dem"]["yR_final_interior_error"]);
  const auto pooled = compared("a.h5 b.h5"), pooled_ext = compared("a_ext.h5 b_ext.h5");
  EXPECT_FALSE(pooled_ext.contains("pooled_until"));
  EXPECT_EQ(pooled_ext["dem"]["tau"], pooled["dem"]["tau"]);
  EXPECT_EQ(pooled_ext["dem"]["window"][0], pooled["dem"]["window"][0]);
  for (const char* curve : {"continuum_case_C_D", "continuum_measured_C_D"})
    for (const char* figure : {"tau", "yR_t_rms", "yR_final"})
      EXPECT_EQ(pooled_ext[curve][figure], pooled[curve][figure]) << curve << " " << figure;
  // (each run's plateau is its whole record: the three stage-end samples are three of ~700)
  EXPECT_NEAR(pooled_ext["dem"]["yR_final"].get<double>(), pooled["dem"]["yR_final"].get<double>(),
              1e-4);
}

// A bed that relaxes within one sample (C_D = 40: D = 9e-3 m^2/s, tau ~ h^2 / (pi^2 D) = 7 ms
// against samples 50 ms apart): compare says that 4 tau does not mark the plateau's start,
// and says nothing of it for the default bed (tau of seconds).
TEST(CompareCli, ARiseWithinOneSampleIsNamed) {
  const auto dir = scratch_dir();
  std::string fast = kCase;
  fast += "[model]\nC_D = 40.0\n";
  write_file(dir / "case.toml", fast);
  write_continuum_as_dem(dir / "fast.h5", DressedRun{fast, 0.0005});
  const auto r = run_segmix("compare case.toml --dem fast.h5", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("  (yR rises within one sample: tau is shorter than the series' 0.05 s "
                       "spacing, so 4 tau does not mark where the plateau starts; give --window "
                       "T0:T1, e.g. the run's second half)\n"),
            std::string::npos)
      << r.out;
  const auto tau_of = [&](const std::string& args) {
    return nlohmann::json::parse(run_segmix("compare --json " + args, dir).out)["dem"]["tau"]
        .get<double>();
  };
  EXPECT_LT(tau_of("case.toml --dem fast.h5"), 0.05);
  // the fit has no handle on a tau below the spacing: its error is not given (it was NaN,
  // printed as null), and the text says so
  const auto fast_json =
      nlohmann::json::parse(run_segmix("compare --json case.toml --dem fast.h5", dir).out);
  EXPECT_FALSE(fast_json["dem"].contains("tau_error"));
  EXPECT_NE(r.out.find(" s (its error undefined: the fit does not constrain it); the run covers "),
            std::string::npos)
      << r.out;
  write_file(dir / "slow.toml", kCase);
  write_continuum_as_dem(dir / "slow.h5", DressedRun{kCase});
  const auto slow = run_segmix("compare slow.toml --dem slow.h5", dir);
  ASSERT_EQ(slow.status, 0) << slow.err;
  EXPECT_EQ(slow.out.find("rises within one sample"), std::string::npos) << slow.out;
  EXPECT_GT(tau_of("slow.toml --dem slow.h5"), 1.0);
}

// --window settled, on a bed that relaxes in two stages: the continuum's yR(t) (tau about
// 2.6 s) plus a slow stage 0.05 (1 - exp(-t / 30 s)), 120 s, noise of sd 0.02. From 4 tau the
// window averages over the slow stage and drifts; the settled window starts late (past 40 s),
// and its yR_f exceeds that of the same noise without the slow stage over the same window by
// the slow stage's mean there (analytic), within three errors. The detected window's yR_f
// (--window detected) sits lower. The same noise without the slow stage is not moved: the
// drift is held to its own error, sqrt(12) times the mean's. A 30 s run of a two-stage bed
// (slow stage 0.1) cannot settle: window_settled is false, and the summary says so. A 120 s
// run that creeps to the end (a slow stage of 1000 s, nearly linear, +0.36 over the run)
// moves its start twice and no more: the window keeps a quarter of the one it started from,
// [4 tau + 3/4 (120 - 4 tau), 120] s, and is reported not settled. Settled is the default.
TEST(CompareCli, SettledWindowFollowsASlowSecondStage) {
  const auto dir = scratch_dir();
  std::string long_case = kCase;
  long_case.replace(long_case.find("t_end = 25.0"), 12, "t_end = 120.0");
  long_case.replace(long_case.find("output_interval = 0.05"), 22, "output_interval = 0.1");
  std::string short_case = long_case;
  short_case.replace(short_case.find("t_end = 120.0"), 13, "t_end = 30.0");
  write_file(dir / "case.toml", long_case);
  // (noise of sd 0.02: the blocked error of a late window is then ~0.001, the size of a DEM
  // plateau's; with less noise no exponential stage ever passes the drift rule)
  DressedRun two_stage{long_case, 0.02, 0.0, 3};
  two_stage.slow_amplitude = 0.05;
  two_stage.slow_time = 30.0;
  write_continuum_as_dem(dir / "two.h5", two_stage);
  write_continuum_as_dem(dir / "one.h5", DressedRun{long_case, 0.02, 0.0, 3});
  DressedRun short_run = two_stage;
  short_run.case_toml = short_case;
  short_run.slow_amplitude = 0.1;  // (0.05 over 12.7-30 s drifts by less than twice its error)
  write_continuum_as_dem(dir / "short.h5", short_run);
  DressedRun creeping = two_stage;
  creeping.slow_amplitude = 1.2;
  creeping.slow_time = 1000.0;
  write_continuum_as_dem(dir / "creep.h5", creeping);
  auto dem_of = [&](const std::string& args) {
    const auto r = run_segmix("compare case.toml --json " + args, dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["dem"];
  };
  const auto settled = dem_of("--dem two.h5");
  EXPECT_EQ(settled, dem_of("--dem two.h5 --window settled"));
  const auto detected = dem_of("--dem two.h5 --window detected");
  EXPECT_EQ(detected["window_moves"].get<int>(), 0);
  const auto stationary = dem_of("--dem one.h5");
  EXPECT_EQ(stationary["window_moves"].get<int>(), 0);
  EXPECT_TRUE(stationary["window_settled"].get<bool>());
  EXPECT_LE(std::fabs(stationary["window_drift"].get<double>()),
            2.0 * stationary["window_drift_error"].get<double>());
  EXPECT_TRUE(settled["window_settled"].get<bool>());
  EXPECT_GT(settled["window_moves"].get<int>(), 0);
  const double t0 = settled["window"][0].get<double>(), t1 = settled["window"][1].get<double>();
  EXPECT_GT(t0, 40.0);
  EXPECT_EQ(t1, 120.0);
  const auto base = dem_of(fmt::format("--dem one.h5 --window {:.17g}:{:.17g}", t0, t1));
  // mean of 0.05 (1 - exp(-t/30)) over [t0, t1]
  const double slow =
      0.05 * (1.0 - 30.0 * (std::exp(-t0 / 30.0) - std::exp(-t1 / 30.0)) / (t1 - t0));
  const double gap = settled["yR_final"].get<double>() - base["yR_final"].get<double>();
  EXPECT_NEAR(gap, slow, 3.0 * settled["yR_final_error"].get<double>()) << gap << " vs " << slow;
  EXPECT_LT(detected["yR_final"].get<double>(), settled["yR_final"].get<double>() - 0.004);
  // calibrate measures each run by the same rule, and takes --window detected alike
  for (const auto& [rule, want] :
       {std::pair{"", settled}, std::pair{" --window detected", detected}}) {
    const auto fit = run_segmix(
        std::string("calibrate case.toml --dem two.h5 --fit S_prefactor --residuals yR_f --json") +
            rule,
        dir);
    ASSERT_EQ(fit.status, 0) << fit.err;
    const auto run = nlohmann::json::parse(fit.out)["runs"][0]["dem"];
    EXPECT_EQ(run["window"], want["window"]) << rule;
    EXPECT_EQ(run["yR_final"], want["yR_final"]) << rule;
  }
  const auto twice = run_segmix(
      "calibrate case.toml --dem two.h5 --fit S_prefactor --residuals yR_f --window settled "
      "--window detected -o fit.toml",
      dir);
  EXPECT_EQ(twice.status, 2);
  EXPECT_EQ(twice.err, "segmix: error: --window: detected: the plateau rule is given twice\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "fit.toml"));
  const auto cut = dem_of("--dem short.h5");
  EXPECT_FALSE(cut["window_settled"].get<bool>());
  const auto text = run_segmix("compare case.toml --dem short.h5", dir);
  EXPECT_NE(text.out.find("NOT settled: yR drifts by +"), std::string::npos) << text.out;
  const auto creep = dem_of("--dem creep.h5");
  EXPECT_EQ(creep["window_moves"].get<int>(), 2);
  EXPECT_FALSE(creep["window_settled"].get<bool>());
  const double start = 4.0 * creep["tau"].get<double>();
  EXPECT_NEAR(creep["window"][0].get<double>(), start + 0.75 * (120.0 - start), 1e-9);
  EXPECT_EQ(creep["window"][1].get<double>(), 120.0);
}

TEST(CompareCli, ContinuumDressedAsDemIsFoundEqualToTheContinuum) {
  const auto dir = scratch_dir();
  write_file(dir / "case.toml", kCase);
  write_continuum_as_dem(dir / "run.h5");
  const auto r = run_segmix("compare case.toml --dem run.h5 --json -o cmp.h5", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& cont = j["continuum_case_C_D"];
  std::printf("yR_f relative error %.4f, tau ratio %.4f, profile RMS %.4f\n",
              cont["yR_final_relative_error"].get<double>(),
              cont["tau_ratio_dem_over_continuum"].get<double>(),
              cont["profile_rms"].get<double>());
  EXPECT_LT(std::fabs(cont["yR_final_relative_error"].get<double>()), 0.01) << r.out;
  EXPECT_NEAR(cont["tau_ratio_dem_over_continuum"].get<double>(), 1.0, 0.03) << r.out;
  EXPECT_LT(cont["profile_rms"].get<double>(), 0.01) << r.out;
  // the interior index (bins a largest diameter from either wall) of the continuum dressed as
  // a DEM is the continuum's own, within the same 1 %
  EXPECT_LT(std::fabs(cont["yR_final_interior_relative_error"].get<double>()), 0.01) << r.out;
  EXPECT_GT(j["dem"]["yR_final_interior"].get<double>(), 0.0);
  EXPECT_NEAR(j["dem"]["interior"][0].get<double>(), 0.0045, 1e-12);  // d_L = 4 mm, 1.5 mm bins
  EXPECT_NEAR(cont["yR_final_interior"].get<double>(),
              j["continuum_measured_C_D"]["yR_final_interior"].get<double>(), 1e-9);
  EXPECT_NEAR(j["dem"]["C_D"].get<double>(), 0.042, 1e-9);
  EXPECT_NEAR(j["D_z_relative_error"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["continuum_measured_C_D"]["yR_final"].get<double>(), cont["yR_final"].get<double>(),
              1e-9);
  EXPECT_TRUE(std::filesystem::exists(dir / "cmp.h5"));
}

TEST(CompareCli, BadInputIsExitTwoWithOneLineAndNoOutput) {
  const auto dir = scratch_dir();
  write_file(dir / "case.toml", kCase);
  write_continuum_as_dem(dir / "run.h5");
  // 0.5 s sampled every 0.1 s: the D_z window [0.1, 0.5] s has 2 samples in its first third
  std::string short_case = kCase;
  short_case.replace(short_case.find("t_end = 25.0"), 12, "t_end = 0.5");
  short_case.replace(short_case.find("output_interval = 0.05"), 22, "output_interval = 0.1");
  test_support::write_continuum_as_dem(dir / "short.h5", DressedRun{short_case});
  struct Bad {
    std::string args, message;
  };
  const std::vector<Bad> bad{
      {"compare case.toml --dem case.toml -o out.h5",
       "segmix: error: case.toml:1: --dem: neither a segmix DEM run (HDF5) nor a "
       "LAMMPS/LIGGGHTS dump (text whose first line is \"ITEM: TIMESTEP\")\n"},
      {"compare case.toml --dem nothing.h5 -o out.h5",
       "segmix: error: nothing.h5: --dem: no such file (or not a regular file)\n"},
      {"compare case.toml --set mixture.d_L=0.005 --dem run.h5 -o out.h5",
       "segmix: error: case.toml: mixture.d_L: = 0.005 does not match the DEM run run.h5 "
       "(0.004)\n"},
      {"compare case.toml --dem run.h5 --window 100:200 -o out.h5",
       "segmix: error: --window: 100:200: holds 0 samples of yR and 0 whole profile windows "
       "(0.1 s each) of the DEM run (sheared time 0 to 25 s): need at least 2 and 1\n"},
      {"compare case.toml --dem run.h5 --window 24.85:25 -o out.h5",
       "segmix: error: --window: 24.85:25: holds one whole profile window of the DEM run, and the "
       "plateau profile's error needs two: widen the window or run longer\n"},
      {"compare case.toml --dem run.h5 --window 3:1 -o out.h5",
       "segmix: error: --window: 3:1: needs 0 <= T0 < T1\n"},
      {"compare case.toml --dem short.h5 --window 0.2:0.5 -o out.h5",
       "segmix: error: short.h5: --dem: D_z has no uncertainty: its fit window [dem.fit_start, "
       "min(dem.fit_end, end of run)] = [0.1, 0.5] s holds 5 samples, and each third needs at "
       "least 3 (the run's samples are 0.1 s apart; run it longer or lower dem.fit_start)\n"},
      {"compare case.toml --dem run.h5 --diffusion-window 2:1 -o out.h5",
       "segmix: error: --diffusion-window: 2:1: needs 0 <= T0 < T1\n"},
      {"compare case.toml --dem run.h5 --diffusion-window 24.79:40 -o out.h5",
       "segmix: error: run.h5: --dem: D_z has no uncertainty: its fit window [T0, min(T1, end of "
       "run)] = [24.79, 25] s holds 5 samples, and each third needs at least 3 (the run's "
       "samples are 0.05 s apart; run it longer or widen --diffusion-window)\n"},
  };
  for (const auto& b : bad) {
    const auto r = run_segmix(b.args, dir);
    EXPECT_EQ(r.status, 2) << b.args;
    EXPECT_EQ(r.err, b.message) << b.args;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.h5")) << b.args;
  }
}

// A bed that segregates 10^4 times slower than the default (S and C_D / 10^4; noise-free):
// over 25 s, yR(t) rises in a straight line to 1e-4, so the relaxation fit trades tau against
// the rise and does not converge: no plateau is detected (the way the DEM's density_X20_g25
// fails). compare says so and asks for a window (exit 2, nothing written); given one, it
// compares over it: the DEM's yR_f there (below 1e-3) against the continuum's steady 0.84.
TEST(CompareCli, RunWithoutARelaxationNeedsAWindow) {
  const auto dir = scratch_dir();
  std::string flat = kCase;
  flat += "[model]\nS_size_prefactor = 0.000026\nC_D = 0.0000042\n";
  write_file(dir / "case.toml", flat);
  test_support::write_continuum_as_dem(dir / "flat.h5", DressedRun{flat, 0.0});
  const auto r = run_segmix("compare case.toml --dem flat.h5 -o out.h5", dir);
  EXPECT_EQ(r.status, 2);
  const std::string start =
      "segmix: error: flat.h5: --dem: the relaxation yR(t) = a + (b - a) exp(-t/tau) does not "
      "fit this run (the fit did not converge; last tau ";
  EXPECT_EQ(r.err.substr(0, start.size()), start) << r.err;
  EXPECT_NE(r.err.find("), so no plateau is detected; give --window T0:T1\n"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.h5"));
  const auto w = run_segmix("compare case.toml --dem flat.h5 --window 5:25 --json", dir);
  ASSERT_EQ(w.status, 0) << w.err;
  const auto j = nlohmann::json::parse(w.out);
  const double dem = j["dem"]["yR_final"].get<double>();
  EXPECT_GT(dem, 0.0);
  EXPECT_LT(dem, 1e-3);
  // the continuum's steady profile does not depend on the common factor (the Peclet number
  // S gdot h / D is the default's): yR_f = 0.8408, and the DEM's window sits far below it
  const auto& cont = j["continuum_case_C_D"];
  EXPECT_NEAR(cont["yR_final"].get<double>(), 0.8408, 1e-3);
  EXPECT_NEAR(cont["yR_final_relative_error"].get<double>(),
              cont["yR_final"].get<double>() / dem - 1.0,
              1e-9 * cont["yR_final"].get<double>() / dem);
  // nor does the continuum relax within the run (tau ~ h^2 / (pi^2 D) = 4e4 s): no tau is
  // reported as if fitted
  EXPECT_FALSE(cont["tau_converged"].get<bool>());
  const auto text = run_segmix("compare case.toml --dem flat.h5 --window 5:25", dir);
  EXPECT_NE(text.out.find("no relaxation time: the exponential does not fit the continuum's "
                          "yR(t)\n"),
            std::string::npos)
      << text.out;
}

// The shipped 60 s run of the standard cell (size 2/4 mm, h = 25 mm, P = rho_B g h,
// gdot = 5 1/s, seed 1; docs/validation.md): yR_f of the DEM 0.856 +- 0.004 over 37.5-60 s,
// of the continuum on the DEM's bed 0.858 (+0.2 %, within 2 sigma); the DEM relaxes in
// tau = 9.37 s, the continuum in 17.3 s (ratio 0.54); C_D = 0.0444 +- 0.0018 against 0.042
// over the run's fit window 0.1-3 s.
TEST(CompareCli, ShippedStandardCellRunKeepsItsStatedFigures) {
  const auto dir = scratch_dir();
  write_file(dir / "case.toml", R"([mixture]
kind = "size"
d_S = 0.002
d_L = 0.004
rho = 2500.0
[flow]
shear_rate = 5.0
height = 0.025
overburden_lithostatic = 1.0
)");
  const auto r = run_segmix("compare case.toml --json --dem '" SEGMIX_SOURCE_DIR
                            "/dem_reference/standard_size_P1_60s_2691dd9.h5'",
                            dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["dem"]["yR_final"].get<double>(), 0.856, 0.002);
  EXPECT_LT(j["dem"]["yR_final_error"].get<double>(), 0.006);
  EXPECT_NEAR(j["dem"]["tau"].get<double>(), 9.37, 0.05);
  EXPECT_NEAR(j["dem"]["C_D"].get<double>(), 0.0444, 0.0001);
  const auto& cont = j["continuum_case_C_D"];
  EXPECT_NEAR(cont["yR_final_relative_error"].get<double>(), 0.002, 0.005);
  EXPECT_FALSE(cont["yR_final_significant"].get<bool>());
  EXPECT_NEAR(cont["tau_ratio_dem_over_continuum"].get<double>(), 0.54, 0.02);
  // D_z over the run's own fit window unless --diffusion-window says otherwise; no D_y (the run
  // predates the MSD_y windows)
  EXPECT_EQ(j["dem"]["diffusion_window"], nlohmann::json::parse("[0.1, 3.0]"));
  EXPECT_FALSE(j["dem"].contains("D_y"));
  const auto same =
      run_segmix("compare case.toml --json --diffusion-window 0.1:3 --dem '" SEGMIX_SOURCE_DIR
                 "/dem_reference/standard_size_P1_60s_2691dd9.h5'",
                 dir);
  ASSERT_EQ(same.status, 0) << same.err;
  EXPECT_EQ(nlohmann::json::parse(same.out)["dem"]["D_z"], j["dem"]["D_z"]);
  // "plateau": over the plateau window, 37.5-60 s here: C_D = 0.059 +- 0.009 (the figure of
  // docs/validation.md), the same as that window given by hand
  const auto plateau =
      run_segmix("compare case.toml --json --diffusion-window plateau --dem '" SEGMIX_SOURCE_DIR
                 "/dem_reference/standard_size_P1_60s_2691dd9.h5'",
                 dir);
  ASSERT_EQ(plateau.status, 0) << plateau.err;
  const auto p = nlohmann::json::parse(plateau.out)["dem"];
  EXPECT_EQ(p["diffusion_window"], p["window"]);
  EXPECT_NEAR(p["C_D"].get<double>(), 0.0587, 0.0005);
  EXPECT_NEAR(p["C_D_error"].get<double>(), 0.0092, 0.0005);
  const auto hand = run_segmix(
      fmt::format("compare case.toml --json --diffusion-window {:.17g}:{:.17g} --dem '{}'",
                  p["window"][0].get<double>(), p["window"][1].get<double>(),
                  SEGMIX_SOURCE_DIR "/dem_reference/standard_size_P1_60s_2691dd9.h5"),
      dir);
  ASSERT_EQ(hand.status, 0) << hand.err;
  EXPECT_EQ(nlohmann::json::parse(hand.out)["dem"]["D_z"], p["D_z"]);
}
