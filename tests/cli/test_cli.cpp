// End-to-end checks of the segmix executable:
//  * bad input: one message naming the file, the key and the reason, exit
//    status 2, and no output file created or left behind;
//  * --json, -o (HDF5) and --csv outputs carry the documented fields and layouts;
//  * a CVODE failure reports the time reached, exits 3, and leaves a valid HDF5 file with the
//    rows computed so far;
//  * docs/cli.md reproduces every subcommand's --help verbatim.

#include <gtest/gtest.h>
#include <hdf5.h>

#include <nlohmann/json.hpp>

#include <regex>

#include "cli_support.hpp"

using namespace segmix::test_support;

namespace {

// A complete valid size case; each bad-input case edits one line of it.
const std::string kValidSize = R"([mixture]
kind = "size"
d_S = 0.002
d_L = 0.004
rho = 2500.0
phi = 0.6
[flow]
shear_rate = 5.0
gravity = 9.8
height = 0.025
overburden_lithostatic = 1.0
[numerics]
cells = 50
[initial]
kind = "mixed"
c0 = 0.5
[run]
t_end = 2.0
output_interval = 0.5
)";

const std::string kValidDensity = R"([mixture]
kind = "density"
d = 0.003
rho_L = 500.0
rho_H = 4500.0
[flow]
shear_rate = 5.0
height = 0.025
overburden = 367.5
)";

std::string replace_line(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

struct BadInput {
  const char* name;
  std::string toml;
  const char* key_and_reason;  // expected after "case.toml: "
};

std::vector<BadInput> bad_inputs() {
  return {
      {"unknown key", replace_line(kValidSize, "phi = 0.6", "phi = 0.6\nshape = \"round\""),
       "mixture.shape: unknown key"},
      {"unknown section", kValidSize + "[solver]\ntype = \"bdf\"\n", "solver.type: unknown key"},
      {"missing key", replace_line(kValidSize, "height = 0.025\n", ""),
       "flow.height: required key is missing"},
      {"wrong type", replace_line(kValidSize, "cells = 50", "cells = \"fifty\""),
       "numerics.cells: expected an integer, got a string \"fifty\""},
      {"float for integer", replace_line(kValidSize, "cells = 50", "cells = 50.5"),
       "numerics.cells: expected an integer, got a number 50.5"},
      {"d_L <= d_S", replace_line(kValidSize, "d_L = 0.004", "d_L = 0.002"),
       "mixture.d_L: = 0.002 must exceed mixture.d_S = 0.002"},
      {"rho_H <= rho_L", replace_line(kValidDensity, "rho_H = 4500.0", "rho_H = 400.0"),
       "mixture.rho_H: = 400 must exceed mixture.rho_L = 500"},
      {"non-positive size", replace_line(kValidSize, "d_S = 0.002", "d_S = 0.0"),
       "mixture.d_S: must be positive, got 0"},
      {"non-positive diameter", replace_line(kValidDensity, "d = 0.003", "d = -0.003"),
       "mixture.d: must be positive, got -0.003"},
      {"non-positive density", replace_line(kValidSize, "rho = 2500.0", "rho = -2500.0"),
       "mixture.rho: must be positive, got -2500"},
      {"non-positive light density", replace_line(kValidDensity, "rho_L = 500.0", "rho_L = 0"),
       "mixture.rho_L: must be positive, got 0"},
      {"non-positive height", replace_line(kValidSize, "height = 0.025", "height = 0"),
       "flow.height: must be positive, got 0"},
      {"non-positive shear rate", replace_line(kValidSize, "shear_rate = 5.0", "shear_rate = -5"),
       "flow.shear_rate: must be positive, got -5"},
      {"negative pressure", replace_line(kValidDensity, "overburden = 367.5", "overburden = -1"),
       "flow.overburden: must be >= 0, got -1"},
      {"negative lithostatic pressure",
       replace_line(kValidSize, "overburden_lithostatic = 1.0", "overburden_lithostatic = -2"),
       "flow.overburden_lithostatic: must be >= 0, got -2"},
      {"phi above 1", replace_line(kValidSize, "phi = 0.6", "phi = 1.2"),
       "mixture.phi: must lie in [0.4, 0.74], got 1.2 (a bed of spheres: below 0.4 it is no "
       "longer a dense granular flow, above 0.74 it is denser than the densest packing, "
       "pi/sqrt(18) = 0.7405)"},
      {"phi zero", replace_line(kValidSize, "phi = 0.6", "phi = 0"),
       "mixture.phi: must lie in [0.4, 0.74], got 0 (a bed of spheres: below 0.4 it is no "
       "longer a dense granular flow, above 0.74 it is denser than the densest packing, "
       "pi/sqrt(18) = 0.7405)"},
      {"c0 outside", replace_line(kValidSize, "c0 = 0.5", "c0 = 1.5"),
       "initial.c0: must lie in [0, 1], got 1.5"},
      {"too few cells", replace_line(kValidSize, "cells = 50", "cells = 2"),
       "numerics.cells: must be at least 3, got 2"},
      {"both overburden keys",
       replace_line(kValidSize, "overburden_lithostatic = 1.0",
                    "overburden_lithostatic = 1.0\noverburden = 100.0"),
       "flow.overburden: give exactly one of flow.overburden (Pa) and flow.overburden_lithostatic "
       "(multiples of rho_B g h), not both"},
      {"no overburden", replace_line(kValidSize, "overburden_lithostatic = 1.0\n", ""),
       "flow.overburden: required: give flow.overburden (Pa) or flow.overburden_lithostatic "
       "(multiples of rho_B g h)"},
      {"unknown choice", replace_line(kValidSize, "kind = \"mixed\"", "kind = \"stirred\""),
       "initial.kind: \"stirred\" is not one of \"mixed\", \"rising_top\", \"rising_bottom\""},
      {"malformed file", replace_line(kValidSize, "cells = 50", "cells = = 50"),
       "malformed TOML at line 13, column 9"},
      // [calibration] (segmix calibrate -o): each range min <= max, both ends or neither
      {"calibration range reversed",
       kValidSize + "[calibration]\nshear_rate_min = 50\nshear_rate_max = 40\n",
       "calibration.shear_rate_min: = 50 exceeds calibration.shear_rate_max = 40"},
      {"calibration range without its minimum", kValidSize + "[calibration]\nheight_max = 0.03\n",
       "calibration.height_max: is given without calibration.height_min: a range needs both ends"},
      {"calibration negative overburden",
       kValidSize +
           "[calibration]\noverburden_lithostatic_min = -1\noverburden_lithostatic_max = 2\n",
       "calibration.overburden_lithostatic_min: must be >= 0, got -1"},
      {"calibration unknown key", kValidSize + "[calibration]\nruns = 3\nshear_rate = 5\n",
       "calibration.shear_rate: unknown key"},
  };
}

bool no_output_left(const std::filesystem::path& dir) {
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const auto name = e.path().filename().string();
    if (name != "case.toml") {
      ADD_FAILURE() << "left behind: " << name;
      return false;
    }
  }
  return true;
}

}  // namespace

TEST(CliBadInput, EveryCaseGetsOneMessageExitTwoAndNoOutput) {
  const auto dir = scratch_dir();
  for (const auto& bad : bad_inputs()) {
    write_file(dir / "case.toml", bad.toml);
    for (const char* cmd : {"steady", "run"}) {
      const auto r = run_segmix(std::string(cmd) + " case.toml -o out.h5 --json", dir);
      EXPECT_EQ(r.status, 2) << bad.name << " (" << cmd << ")";
      const std::string expected = std::string("segmix: error: case.toml: ") + bad.key_and_reason;
      EXPECT_EQ(r.err.substr(0, expected.size()), expected) << bad.name << "\n" << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad.name << ": one line";
      EXPECT_TRUE(r.out.empty()) << bad.name;
      EXPECT_TRUE(no_output_left(dir)) << bad.name;
    }
  }
}

TEST(CliBadInput, MissingCaseFileAndBadOverrideAndBadOutputDirectory) {
  const auto dir = scratch_dir();
  auto r = run_segmix("steady nowhere.toml", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "segmix: error: nowhere.toml: no such case file (or not a regular file)\n");
  r = run_segmix("steady --set flow.shear_rate=-1", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "segmix: error: <built-in default case>: flow.shear_rate (from --set): must be "
            "positive, got -1\n");
  r = run_segmix("steady -o no/such/dir/out.h5", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "segmix: error: -o: no/such/dir/out.h5: directory no/such/dir does not exist\n");
  r = run_segmix("steady --no-such-option", dir);
  EXPECT_EQ(r.status, 2);
}

TEST(CliOutputs, SteadyJsonFields) {
  const auto dir = scratch_dir();
  const auto r = run_segmix("steady --json --set numerics.cells=100", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"yR_final", "mean_c", "cells", "pressure", "p_crit", "rho_B", "lithostatic",
                        "y", "c", "yR_final_analytic"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["cells"], 100);
  EXPECT_EQ(j["pressure"], "mean");
  EXPECT_TRUE(j["p_crit"].is_null());
  EXPECT_DOUBLE_EQ(j["rho_B"].get<double>(), 1500.0);
  EXPECT_NEAR(j["lithostatic"].get<double>(), 367.5, 1e-9);
  EXPECT_EQ(j["y"].size(), 100u);
  EXPECT_EQ(j["c"].size(), 100u);
  // mean mode, c0 = 1/2: the discrete steady state is E1 at the centres (test_convergence).
  EXPECT_NEAR(j["yR_final"].get<double>(), j["yR_final_analytic"].get<double>(), 2e-4);
}

// A calibrated case's [calibration] (segmix calibrate -o) against the case: inside its ranges,
// "within": true and no note; at 60 1/s, outside 5-40 1/s, "within": false, the note on
// stderr, exit 0 and the same yR_f as without the section (the note changes nothing); an
// overburden given in Pa is checked in multiples of rho_B g h; without the section, no
// "calibration" field.
TEST(CliOutputs, SteadyNotesACaseOutsideItsCalibration) {
  const auto dir = scratch_dir();
  write_file(dir / "case.toml", kValidSize + R"([calibration]
runs = 3
shear_rate_min = 5
shear_rate_max = 40
overburden_lithostatic_min = 1
overburden_lithostatic_max = 8
height_min = 0.02
height_max = 0.03
held_out_yR_f_error = 0.015
)");
  auto r = run_segmix("steady case.toml --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["calibration"]["runs"], 3);
  EXPECT_EQ(j["calibration"]["within"], true);
  EXPECT_EQ(j["calibration"]["outside"], nlohmann::json::array());
  EXPECT_EQ(j["calibration"]["held_out_yR_f_error"].get<double>(), 0.015);
  EXPECT_EQ(j["case"]["calibration"]["shear_rate_max"].get<double>(), 40.0);  // resolved case

  r = run_segmix("steady case.toml --json --set flow.shear_rate=60", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err,
            "segmix steady: note: case.toml: flow.shear_rate = 60 1/s is outside the "
            "calibration's DEM runs (5-40 1/s): the closure is extrapolated\n");
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["calibration"]["within"], false);
  EXPECT_EQ(j["calibration"]["outside"], nlohmann::json::array({"flow.shear_rate"}));
  write_file(dir / "plain.toml", kValidSize);
  const auto plain = run_segmix("steady plain.toml --json --set flow.shear_rate=60", dir);
  ASSERT_EQ(plain.status, 0) << plain.err;
  const auto k = nlohmann::json::parse(plain.out);
  EXPECT_FALSE(k.contains("calibration"));
  EXPECT_EQ(j["yR_final"], k["yR_final"]);

  // at h = 0.05 m, rho_B g h = 735 Pa: 7350 Pa is 10 of them, above 8; the text summary notes
  // it too, one line for each range left
  r = run_segmix("steady case.toml --set flow.overburden=7350 --set flow.height=0.05", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err,
            "segmix steady: note: case.toml: flow.overburden = 7350 Pa = 10 rho_B g h is outside "
            "the calibration's DEM runs (1-8 rho_B g h): the closure is extrapolated\n"
            "segmix steady: note: case.toml: flow.height = 0.05 m is outside the calibration's "
            "DEM runs (0.02-0.03 m): the closure is extrapolated\n");
  // the text summary says where the closure was fitted and how well it held out, under yR_f
  EXPECT_NE(r.out.find("\n  calibration        3 DEM runs (gdot 5-40 1/s, P 1-8 rho_B g h, h "
                       "0.02-0.03 m), held out within 1.5 % of yR_f on average; this case is "
                       "outside them in flow.overburden_lithostatic, flow.height "
                       "(extrapolated)\n"),
            std::string::npos)
      << r.out;
  r = run_segmix("steady case.toml", dir);
  EXPECT_NE(r.out.find("; this case is within them\n"), std::string::npos) << r.out;
  EXPECT_EQ(run_segmix("steady plain.toml", dir).out.find("calibration"), std::string::npos);
}

// The summary's exact reference: E1 at the mid-height pressure, which is the uniform-D
// profile; with the walls' damping of D (docs/model.md 7.3) the line says so, and the solution
// moves off it (r = 0.1, l = 4 mm steepens the profile at the walls: yR_f rises).
TEST(CliOutputs, SteadySummaryNamesTheUniformDOfItsExactReference) {
  const auto dir = scratch_dir();
  const std::regex line(R"(yR_f +([0-9.]+) +\(E1 at P_bar( with a uniform D)?: ([0-9.]+);)");
  std::smatch plain, damped;
  const auto a = run_segmix("steady", dir);
  const auto b =
      run_segmix("steady --set model.D_wall_ratio=0.1 --set model.D_wall_length=0.004", dir);
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  ASSERT_TRUE(std::regex_search(a.out, plain, line)) << a.out;
  ASSERT_TRUE(std::regex_search(b.out, damped, line)) << b.out;
  EXPECT_FALSE(plain[2].matched);
  EXPECT_TRUE(damped[2].matched);
  EXPECT_EQ(plain[3].str(), damped[3].str());  // the same E1: the closures of S are unchanged
  EXPECT_NEAR(std::stod(plain[1].str()), std::stod(plain[3].str()), 2e-4);
  EXPECT_GT(std::stod(damped[1].str()), std::stod(plain[1].str()) + 0.01);
}

TEST(CliOutputs, SteadyHdf5AndCsv) {
  const auto dir = scratch_dir();
  const auto r = run_segmix("steady -o s.h5 --csv s.csv --set model.pressure=local", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const hid_t f = H5Fopen((dir / "s.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* ds : {"/grid", "/grid/y", "/profiles", "/profiles/c"})
    EXPECT_GT(H5Lexists(f, ds, H5P_DEFAULT), 0) << ds;
  EXPECT_GT(H5Aexists(f, "case"), 0);
  H5Fclose(f);
  // Two comment lines (provenance, units), the header, then the rows.
  const auto csv = slurp(dir / "s.csv");
  EXPECT_EQ(csv.substr(0, 9), "# segmix ");
  const auto header = csv.find("\n# units: y m, c 1");
  ASSERT_NE(header, std::string::npos) << csv.substr(0, 200);
  EXPECT_EQ(csv.substr(csv.find('\n', header + 1) + 1, 4), "y,c\n");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 203);  // 2 comments + header + 200 cells
}

TEST(CliOutputs, RunHdf5LayoutAndJson) {
  const auto dir = scratch_dir();
  const auto r = run_segmix(
      "run -o r.h5 --json --set numerics.cells=40 --set run.t_end=5 "
      "--set run.output_interval=1 --set initial.kind=rising_bottom",
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["t"].size(), 6u);
  EXPECT_EQ(j["yR"].size(), 6u);
  EXPECT_NEAR(j["yR"][0].get<double>(), -1.0, 1e-12);  // fully segregated, upside down
  EXPECT_LT(j["mass_drift"].get<double>(), 1e-12);
  EXPECT_GT(j["cvode"]["steps"].get<long>(), 0);
  EXPECT_GT(j["cvode"]["jac_evals"].get<long>(), 0);
  const hid_t f = H5Fopen((dir / "r.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t ds = H5Dopen2(f, "/profiles/c", H5P_DEFAULT);
  const hid_t sp = H5Dget_space(ds);
  hsize_t dims[2] = {0, 0};
  EXPECT_EQ(H5Sget_simple_extent_ndims(sp), 2);
  H5Sget_simple_extent_dims(sp, dims, nullptr);
  EXPECT_EQ(dims[0], 6u);   // time
  EXPECT_EQ(dims[1], 40u);  // cells
  H5Sclose(sp);
  H5Dclose(ds);
  for (const char* d : {"/grid", "/grid/y", "/series", "/series/t", "/series/yR"})
    EXPECT_GT(H5Lexists(f, d, H5P_DEFAULT), 0) << d;
  H5Fclose(f);
}

TEST(CliOutputs, CvodeFailureKeepsValidPartialOutput) {
  const auto dir = scratch_dir();
  // 20 internal steps between outputs cannot resolve a sharp overturning start.
  const auto r = run_segmix(
      "run -o fail.h5 --set numerics.max_steps=20 --set run.t_end=50 "
      "--set initial.kind=rising_bottom --set run.output_interval=10",
      dir);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("CVODE failed at t = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.err;
  const hid_t f = H5Fopen((dir / "fail.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << "the partial output must be a valid HDF5 file";
  const hid_t ds = H5Dopen2(f, "/series/t", H5P_DEFAULT);
  const hid_t sp = H5Dget_space(ds);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(sp, &n, nullptr);
  EXPECT_GE(n, 1u);  // at least the initial row
  EXPECT_LT(n, 6u);  // ... and not the whole run
  H5Sclose(sp);
  H5Dclose(ds);
  H5Fclose(f);
}

TEST(CliDocs, CliReferenceMatchesHelp) {
  const auto dir = scratch_dir();
  const std::string doc = slurp(std::filesystem::path(SEGMIX_SOURCE_DIR) / "docs/cli.md");
  for (const char* sub : {"", "steady ", "run ", "sweep ", "dem ", "dem export ", "compare ",
                          "calibrate ", "keys "}) {
    const auto r = run_segmix(std::string(sub) + "--help", dir);
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(doc.find(r.out), std::string::npos)
        << "docs/cli.md is out of date for 'segmix " << sub
        << "--help'; regenerate it with scripts/gen_cli_docs.sh";
  }
}

TEST(CliInitialProfile, ProfileFileIsInterpolatedAndValidated) {
  const auto dir = scratch_dir();
  // A linear profile c = y/h: yR_bar = int y^2 / int y = 2h/3, so yR(0) = (2/3 - 1/2)/(1/4) = 2/3
  // up to the midpoint rule of the cell values (O(1/N^2), N = 100 here).
  write_file(dir / "p.csv", "y,c\n0,0\n0.025,1\n");
  write_file(dir / "case.toml", kValidSize);
  auto r = run_segmix(
      "run case.toml --json --set initial.kind=profile --set initial.file=p.csv "
      "--set numerics.cells=100 --set run.t_end=0.5",
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["yR"][0].get<double>(), 2.0 / 3.0, 1e-3);
  // Out-of-range values are rejected with the file and the line.
  write_file(dir / "bad.csv", "y,c\n0,0\n0.01,1.5\n");
  r = run_segmix("run case.toml --set initial.kind=profile --set initial.file=bad.csv", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.csv: line 3: c = 1.5 must lie in [0, 1]"), std::string::npos) << r.err;
  r = run_segmix("run case.toml --set initial.kind=profile", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("initial.file: required key is missing"), std::string::npos) << r.err;
}

TEST(CliSweep, OverburdenSweepIsMonotoneAndMatchesSteady) {
  // yR_f decreases with P / (rho_B g h) (S ~ P^(-1/2), D independent of P: manuscript Fig. 5),
  // and each entry is exactly what `segmix steady` gives for that value.
  const auto dir = scratch_dir();
  auto r = run_segmix(
      "sweep --key flow.overburden_lithostatic --range 0.1:100:5 --log --json "
      "--csv s.csv -o s.h5",
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["yR_final"].size(), 5u);
  for (std::size_t i = 1; i < 5; ++i) EXPECT_LT(j["yR_final"][i], j["yR_final"][i - 1]);
  EXPECT_NEAR(j["values"][2].get<double>(), std::sqrt(0.1 * 100.0), 1e-12);
  const auto s = nlohmann::json::parse(
      run_segmix("steady --json --set flow.overburden_lithostatic=10", dir).out);
  const auto p = nlohmann::json::parse(
      run_segmix("sweep --key flow.overburden_lithostatic --values 10 --json", dir).out);
  EXPECT_DOUBLE_EQ(p["yR_final"][0].get<double>(), s["yR_final"].get<double>());
  EXPECT_TRUE(std::filesystem::exists(dir / "s.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "s.h5"));
}

// A sweep of a calibrated case (5-40 1/s): "within" for each value, one note for the values
// outside, exit 0.
TEST(CliSweep, ValuesOutsideTheCalibrationAreMarkedAndNotedOnce) {
  const auto dir = scratch_dir();
  write_file(dir / "case.toml",
             kValidSize + "[calibration]\nruns = 2\nshear_rate_min = 5\nshear_rate_max = 40\n");
  const auto r = run_segmix("sweep case.toml --key flow.shear_rate --values 2,5,40,60 --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err,
            "segmix sweep: note: case.toml: 2 of 4 values of flow.shear_rate (2, 60) are outside "
            "the calibration's DEM runs (flow.shear_rate 5-40 1/s): the closure is extrapolated "
            "there\n");
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["within"], nlohmann::json::array({false, true, true, false}));
  write_file(dir / "plain.toml", kValidSize);
  const auto plain = run_segmix("sweep plain.toml --key flow.shear_rate --values 2,60 --json", dir);
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_EQ(plain.err, "");
  EXPECT_FALSE(nlohmann::json::parse(plain.out).contains("within"));
}

TEST(CliSweep, BadRangeAndBadValueAreInputErrors) {
  const auto dir = scratch_dir();
  auto r = run_segmix("sweep --key flow.overburden_lithostatic --range 1:10 -o x.h5", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "segmix: error: --range: 1:10: expected START:STOP:COUNT\n");
  r = run_segmix("sweep --key flow.shear_rate --values 5,-1 -o x.h5", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "segmix: error: <built-in default case>: flow.shear_rate (from --set): must be "
            "positive, got -1\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.h5"));
}

// No NaN leaves segmix as a result. Inputs that pass their own range checks but combine into a
// non-finite pressure (rho = 1e308 or g = 1e308 make rho_B g h infinite) are bad input: exit 2,
// one line naming the keys, no output. A bed segregated beyond double precision
// (C_D = 1e-6: the steady profile's logit spans 3.6e5 across the bed, c (1 - c) underflows)
// is a numerical failure of the steady solve: exit 3, no output (nothing was computed), never
// exit 0 with an all-NaN profile.
TEST(CliNanGuard, NonFiniteScalesAreBadInputAndUnresolvableProfilesFail) {
  const auto dir = scratch_dir();
  for (const char* set : {"mixture.rho=1e308", "flow.gravity=1e308"}) {
    for (const char* cmd :
         {"steady", "run", "sweep --key flow.overburden_lithostatic --range 1:2:2"}) {
      const auto r = run_segmix(std::string(cmd) + " --set " + set + " -o out.h5 --json", dir);
      EXPECT_EQ(r.status, 2) << cmd << " " << set;
      EXPECT_EQ(r.err,
                "segmix: error: <built-in default case>: mixture.phi, mixture.rho, flow.gravity, "
                "flow.height: these values make rho_B g h (Pa) = inf, which is not a positive "
                "finite number\n")
          << cmd << " " << set;
      EXPECT_TRUE(r.out.empty());
      EXPECT_FALSE(std::filesystem::exists(dir / "out.h5")) << cmd << " " << set;
    }
  }
  const auto r = run_segmix("steady --set model.C_D=1e-6 -o out.h5 --json", dir);
  EXPECT_EQ(r.status, 3);
  const std::string expected = "segmix: numerical failure: steady Newton solve did not converge";
  EXPECT_EQ(r.err.substr(0, expected.size()), expected) << r.err;
  EXPECT_NE(r.err.find("the profile's logit spans 3.64e+05 across the bed"), std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_FALSE(std::filesystem::exists(dir / "out.h5"));
}
