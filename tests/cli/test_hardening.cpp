// Inputs that used to crash segmix, hang it, exit 0 with a meaningless result or exit with the
// wrong status (docs/cli.md: 2 bad input, 3 numerical failure, 4 only for internal errors).
// One test per class:
//   CliResourceLimits  a run the machine cannot hold (memory, disk, PETSc's 32-bit indices,
//                      threads) is refused before it starts: exit 2, one line with the size
//   CliToleranceGuard  tolerances and concentrations the solver cannot resolve are refused
//   CliExitCodes       non-physical inputs are bad input wherever they would have failed; a
//                      sweep value that fails keeps the values before it (exit 3)
//   CliStrictReaders   profile and velocity files are read whole or refused; echoed values
//                      are cut to a short line
// The sizes are chosen beyond any machine (petabytes), so that the refusals do not depend on
// the memory or the disk of the one running the tests; the message's tail, which names what
// this machine has, is not compared.

#include <gtest/gtest.h>
#include <hdf5.h>

#include <nlohmann/json.hpp>

#include "../dem/tiny_cell.hpp"
#include "../support/h5_read.hpp"
#include "cli_support.hpp"

using namespace segmix::test_support;

namespace {

// The message up to "; " + the machine's own figure ("22.4 GB are available").
std::string before_machine_part(const std::string& err) {
  const auto cut = err.rfind("; ");
  return cut == std::string::npos ? err : err.substr(0, cut);
}

// Bad input: exit 2, exactly one line on stderr, nothing on stdout, no file but the inputs.
void expect_refused(const CommandResult& r, const std::filesystem::path& dir,
                    const std::string& what) {
  EXPECT_EQ(r.status, 2) << what << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err;
  EXPECT_TRUE(r.out.empty()) << what;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const auto ext = e.path().extension();
    EXPECT_TRUE(ext == ".toml" || ext == ".csv" || e.is_directory()) << what << ": " << e.path();
  }
}

std::string h5_status(const std::filesystem::path& p) { return h5_root_attribute(p, "status"); }

const std::string kCase2D = std::string(SEGMIX_SOURCE_DIR) + "/cases/2d/patch_low_overburden.toml";
const std::string kP20 =
    std::string(SEGMIX_SOURCE_DIR) + "/cases/segregated_size_rising_top_P20.toml";

}  // namespace

TEST(CliResourceLimits, RunsBeyondTheMachineAreRefusedUpFront) {
  const auto dir = scratch_dir();
  const std::string dflt = "segmix: error: <built-in default case>: ";
  struct Refusal {
    std::string args, expected;  // expected: the message before its machine-dependent tail
  };
  const std::vector<Refusal> refusals = {
      // 2e15 output times keep t and yR (16 bytes each) for the summary: 32 PB.
      {"run --set run.t_end=1e15",
       dflt + "run.t_end, run.output_interval: the run would need 32 PB of memory for the "
              "transient of 200 cells and 2000000000000001 output times"},
      // ... and their profiles on disk: 2e15 rows of 203 doubles.
      {"run --set run.t_end=1e15 -o out.h5",
       dflt + "run.t_end, run.output_interval: out.h5 would grow to 3.2e+18 B "
              "(2000000000000001 output times of 200 cells)"},
      // An interval the loop cannot count used to run no step and say "complete".
      {"run --set run.output_interval=5e-324",
       dflt + "run.output_interval: = 5e-324 gives inf output times up to run.t_end = 50; at "
              "most 2^53 can be told apart\n"},
      // 13 doubles a cell for the steady solve, 26 for the transient: std::bad_alloc before.
      {"steady --set numerics.cells=1000000000000",
       dflt + "numerics.cells: the run would need 104 TB of memory for the steady solve of "
              "1000000000000 cells"},
      {"run --set numerics.cells=1000000000000",
       dflt + "numerics.cells: the run would need 208 TB of memory for the transient of "
              "1000000000000 cells and 101 output times"},
      {"sweep --key flow.overburden_lithostatic --range 0:1:1000000000000",
       "segmix: error: --range: 0:1:1000000000000: the run would need 96 TB of memory for the "
       "table of 1000000000000 values"},
      // 3.2e10 cells do not fit PETSc's 32-bit indices; 1.9e9 do, in 852 GB.
      {"run " + kCase2D + " --set numerics.cells_x=1000000000",
       "segmix: error: " + kCase2D +
           ": numerics.cells_x, numerics.cells: the grid 1000000000 x 32 has 3.2e+10 cells; "
           "PETSc's indices (PetscInt) count at most 2147483647\n"},
      {"run " + kCase2D + " --set numerics.cells_x=60000000",
       "segmix: error: " + kCase2D +
           ": numerics.cells_x, numerics.cells: the run would need 852 GB of memory for a "
           "60000000 x 32 grid (1 rank) and 21 output times"},
      // 2e9 particles at 860 B each; a box of 5.9e11 neighbour cells; 1e14 samples.
      {"dem --dry-run --set flow.length=1000 --set flow.width=1",
       dflt + "flow.length, flow.width: the run would need 1.72 TB of memory for 1.99e+09 "
              "particles and 5001 samples of the shear cell"},
      {"dem --dry-run --set flow.length=1000 --set flow.width=1000",
       dflt + "flow.length (from --set): the box l x w x h = 1000 x 1000 x 0.025 m holds "
              "5.87e+11 cells of the largest diameter; the neighbour search counts at most "
              "2^31 - 1\n"},
      {"dem --dry-run --set dem.sample_interval=1e-12",
       dflt + "run.t_end, dem.sample_interval: the run would need 3.2 PB of memory for 2.44e+03 "
              "particles and 50000000000001 samples of the shear cell"},
      {"dem --dry-run --set run.t_end=1e12",
       dflt + "run.t_end (from --set): with dt = dem.collision_time / dem.timestep_fraction = "
              "3.125e-06 s, settling and shearing would take 3.2e+17 time steps; at most 2^53 "
              "can be told apart\n"},
      // More threads than dem.threads allows: the same bounds.
      {"dem --dry-run --threads 100000",
       "segmix: error: --threads: = 100000 must lie in [0, 1024] (as dem.threads; 0 = all "
       "cores)\n"},
  };
  for (const auto& [args, expected] : refusals) {
    const auto r = run_segmix(args, dir);
    expect_refused(r, dir, args);
    if (expected.ends_with('\n'))
      EXPECT_EQ(r.err, expected) << args;
    else
      EXPECT_EQ(before_machine_part(r.err), expected) << args;
  }
}

// Threads the system will not start (here: no address space for their stacks) used to abort
// in std::thread; now the members started are joined and the run is refused.
TEST(CliResourceLimits, ThreadsTheSystemWillNotStartAreRefused) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves its shadow memory beyond any ulimit -v";
#endif
  const auto dir = scratch_dir();
  const std::string cmd = "cd '" + dir.string() +
                          "' && ulimit -v 1000000 && '" SEGMIX_EXE
                          "' dem --threads 1024 --quiet --set run.t_end=0.01 --set "
                          "run.output_interval=0.01 -o out.h5 >out.txt 2>err.txt";
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 2);
  const std::string err = slurp(dir / "err.txt");
  const std::string head =
      "segmix: error: --threads: cannot start 1024 threads: the system "
      "refused thread ";
  EXPECT_EQ(err.substr(0, head.size()), head) << err;
  EXPECT_TRUE(err.ends_with("; lower it\n")) << err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.h5"));
}

TEST(CliToleranceGuard, UnresolvableTolerancesAndConcentrationsAreRefused) {
  const auto dir = scratch_dir();
  const std::string dflt = "segmix: error: <built-in default case>: ";
  const std::string atol_note = " (c is a volume fraction in [0, 1])\n";
  // atol = 1 gave yR(t_end) = 0.544 for 0.820 and exit 0; 1e10 let c run to +-1e5.
  for (const char* v : {"1", "1e10"}) {
    const auto r = run_segmix(std::string("run --json --set numerics.atol=") + v, dir);
    expect_refused(r, dir, v);
    EXPECT_EQ(r.err, dflt + "numerics.atol (from --set): must lie in (0, 0.001], got " +
                         (std::string(v) == "1" ? "1" : "1e+10") + atol_note);
  }
  auto r = run_segmix("run " + kCase2D + " --set numerics.atol=1e300", dir);
  expect_refused(r, dir, "2D atol");
  EXPECT_EQ(r.err, "segmix: error: " + kCase2D +
                       ": numerics.atol (from --set): must lie in (0, 0.001], got 1e+300" +
                       atol_note);
  // The bound is not too tight: at atol = 1e-3 the shipped P20 case's yR(t_end) is within
  // 5e-4 of the default tolerance's (0.368186 against 0.367773).
  r = run_segmix("run " + kP20 + " --json --set numerics.atol=1e-3", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const double loose = nlohmann::json::parse(r.out)["yR_final"].get<double>();
  r = run_segmix("run " + kP20 + " --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NEAR(loose, nlohmann::json::parse(r.out)["yR_final"].get<double>(), 5e-4);
  // A rising species below atol is not resolved: c0 = 1e-300 gave yR_f = 1.54 and E1 = NaN.
  for (const char* cmd : {"steady", "run"}) {
    r = run_segmix(std::string(cmd) + " --set initial.c0=1e-300", dir);
    expect_refused(r, dir, cmd);
    EXPECT_EQ(r.err, dflt +
                         "initial.c0 (from --set): = 1e-300 leaves the rising species at a "
                         "mean concentration below numerics.atol = 1e-09, which the solver "
                         "does not resolve; use 0 for a single species\n");
  }
  r = run_segmix("steady --set initial.c0=0.9999999999999", dir);
  expect_refused(r, dir, "c0 near 1");
  EXPECT_NE(r.err.find("leaves the sinking species"), std::string::npos) << r.err;
}

TEST(CliExitCodes, NonPhysicalInputsAreBadInputAndFailuresKeepTheirResults) {
  const auto dir = scratch_dir();
  const std::string dflt = "segmix: error: <built-in default case>: ";
  const std::string phi_note =
      " (a bed of spheres: below 0.4 it is no longer a dense granular flow, above 0.74 it "
      "is denser than the densest packing, pi/sqrt(18) = 0.7405)\n";
  // phi = 1e-320 segregated the bed beyond double precision (exit 3); in the DEM phi = 1e-4
  // was a segmentation fault, 0.01 "random insertion failed" (exit 4), 0.99 was accepted.
  const std::pair<const char*, const char*> phis[] = {
      {"steady", "1e-320"},       {"run", "1e-320"},         {"dem --dry-run", "1e-320"},
      {"dem --dry-run", "1e-04"}, {"dem --dry-run", "0.01"}, {"dem --dry-run", "0.99"},
      {"steady", "0.99"}};
  for (const auto& [cmd, phi] : phis) {
    const auto r = run_segmix(std::string(cmd) + " --set mixture.phi=" + phi + " -o out.h5", dir);
    expect_refused(r, dir, std::string(cmd) + " phi " + phi);
    EXPECT_EQ(r.err,
              dflt + "mixture.phi (from --set): must lie in [0.4, 0.74], got " + phi + phi_note);
  }
  // A top-level `dem = 1` was ignored by the continuum commands.
  write_file(dir / "case.toml", "dem = 1\n" + slurp(kP20));
  auto r = run_segmix("steady case.toml", dir);
  expect_refused(r, dir, "dem = 1");
  EXPECT_EQ(r.err, "segmix: error: case.toml: dem: must be a [dem] section, got an integer 1\n");
  // The -segmix_* options became [solver] keys; PETSc ignored -segmix_maxord 0 (exit 0).
  r = run_segmix("run " + kCase2D + " --set run.t_end=0.5 -segmix_maxord 0", dir);
  expect_refused(r, dir, "-segmix_maxord");
  EXPECT_EQ(r.err,
            "segmix: error: command line: -segmix_maxord: is not an option: the 2D solver's "
            "settings are case keys (segmix keys 2d, e.g. --set solver.max_order=2)\n");
  // A malformed command line is one line too (CLI11 printed two).
  r = run_segmix("steady --bogus", dir);
  expect_refused(r, dir, "--bogus");
  EXPECT_EQ(r.err,
            "segmix: error: command line: The following argument was not expected: --bogus "
            "(segmix --help lists the options)\n");
  // A value that fails stops the sweep: the value before it is kept in a valid file with
  // status "failed: ...", exit 3 (it used to write nothing and blame a residual of 4e-80).
  r = run_segmix("sweep --key model.C_D --values 0.042,1e-6,0.05 -o sweep.h5 --csv sweep.csv", dir);
  EXPECT_EQ(r.status, 3) << r.err;
  const std::string why =
      "model.C_D = 1e-06: steady Newton solve did not converge: the profile's logit spans "
      "3.64e+05 across the bed (beyond ~700, c (1 - c) underflows in double precision: the bed "
      "is segregated to round-off; raise model.C_D or lower the segregation); stopped after 2 "
      "iterations";
  EXPECT_EQ(r.err,
            "segmix: numerical failure: " + why + "; the 1 value before it is kept in sweep.h5\n");
  ASSERT_TRUE(std::filesystem::exists(dir / "sweep.h5"));
  EXPECT_EQ(h5_status(dir / "sweep.h5"), "failed: " + why);
  EXPECT_EQ(h5_doubles(dir / "sweep.h5", "/sweep/values"), std::vector<double>{0.042});
  const auto yR = h5_doubles(dir / "sweep.h5", "/sweep/yR_final");
  ASSERT_EQ(yR.size(), 1u);
  EXPECT_NEAR(yR[0], 0.840783, 1e-6);  // the default case's steady yR_f (segmix steady)
  EXPECT_NE(slurp(dir / "sweep.csv").find("# status: failed: model.C_D = 1e-06"),
            std::string::npos);
  // A DEM run that goes unstable before its first checkpoint does not name one.
  write_file(dir / "tiny.toml", std::string(segmix::dem::test::kTinyCell) + "max_overlap = 1e-4\n");
  r = run_segmix("dem tiny.toml --quiet -o tiny.h5", dir);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(r.err.ends_with("(before the first checkpoint: none was written)\n")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "tiny.h5.ckpt"));
}

TEST(CliStrictReaders, ProfileAndVelocityFilesAreReadWholeOrRefused) {
  const auto dir = scratch_dir();
  const std::string run = "run --set initial.kind=profile --set run.t_end=0.5 -o out.h5 ";
  std::filesystem::create_directory(dir / "folder");
  struct Bad {
    const char* name;
    std::string text;  // empty: the folder
    std::string message;
  };
  const std::vector<Bad> bad = {
      {"folder", "", "folder: is a directory, not a profile file"},
      {"abc.csv", "y,c\n0,0.2abc\n0.025,1\n", "abc.csv: line 2: '0.2abc' is not a number"},
      {"extra.csv", "y,c,z\n0,0.2,1\n0.025,1,1\n",
       "extra.csv: line 1: expected two comma-separated values \"y,c\", got 3"},
      {"spaces.csv", "0 0.2\n0.025 1\n",
       "spaces.csv: line 1: expected two comma-separated values \"y,c\", got 1"},
      {"mm.csv", "y,c\n0,0.2\n25,0.8\n",
       "mm.csv: y runs from 0 to 25 m, outside the bed 0 <= y <= flow.height = 0.025 m (y is "
       "in metres)"},
      {"part.csv", "y,c\n0,0.2\n0.001,0.3\n0.002,0.8\n",
       "part.csv: y runs from 0 to 0.002 m and leaves more than its largest row spacing (0.001 "
       "m) of the bed 0 <= y <= 0.025 m uncovered; give rows up to both walls"},
      {"nan.csv", "y,c\nnan,0.2\n0.025,0.8\n", "nan.csv: line 2: y = nan must be finite"},
      {"one.csv", "y,c\n0,0.5\n", "one.csv: needs at least two rows \"y,c\", has 1"},
  };
  for (const auto& b : bad) {
    if (!b.text.empty()) write_file(dir / b.name, b.text);
    const auto r = run_segmix(run + "--set initial.file=" + b.name, dir);
    expect_refused(r, dir, b.name);
    EXPECT_EQ(r.err, "segmix: error: " + (dir / b.name).string() + ": " +
                         b.message.substr(b.message.find(": ") + 2) + "\n")
        << b.name;
  }
  // A profile written by segmix steady --csv (cell centres, half a cell from the walls) is read.
  auto r = run_segmix("steady --csv steady.csv --set numerics.cells=40", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_segmix(run + "--set initial.file=steady.csv --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  // yR(0) is the steady profile's: 0.840783 at 200 cells, 0.840372 at the 40 written here.
  EXPECT_NEAR(nlohmann::json::parse(r.out)["yR"][0].get<double>(), 0.840372, 1e-6);
  std::filesystem::remove(dir / "out.h5");
  std::filesystem::remove(dir / "out.xmf");
  // steady used to ignore initial.file (and solve for c0 = 0.5).
  r = run_segmix("steady --set initial.kind=profile --set initial.file=steady.csv", dir);
  expect_refused(r, dir, "steady profile");
  EXPECT_EQ(r.err,
            "segmix: error: <built-in default case>: initial.kind: \"profile\" is a start for "
            "segmix run; the steady state depends only on the mean concentration: set "
            "initial.c0 (and initial.kind = \"mixed\") instead of initial.file\n");
  // A folder as the 2D velocity file.
  std::filesystem::create_directory(dir / "v.csv");
  r = run_segmix("run " + kCase2D + " --set velocity.kind=file --set velocity.file=" +
                     (dir / "v.csv").string() + " --set numerics.x_boundary=walled",
                 dir);
  expect_refused(r, dir, "velocity folder");
  EXPECT_EQ(r.err, "segmix: error: " + kCase2D + ": velocity.file: " + (dir / "v.csv").string() +
                       ": is a directory, not a file\n");
  // A 1 MB value comes back as 80 characters and its length (it came back whole).
  write_file(dir / "big.toml",
             "[mixture]\nkind = \"size\"\nd_S = 0.002\nd_L = 0.004\n"
             "rho = 2500.0\n[flow]\nshear_rate = 5.0\nheight = 0.025\n"
             "overburden_lithostatic = 1.0\n[model]\npressure = \"" +
                 std::string(1000000, 'y') + "\"\n");
  r = run_segmix("steady big.toml", dir);
  expect_refused(r, dir, "1 MB value");
  EXPECT_EQ(r.err, "segmix: error: big.toml: model.pressure: \"" + std::string(80, 'y') +
                       "... (1000000 characters)\" is not one of \"mean\" or \"local\"\n");
}
