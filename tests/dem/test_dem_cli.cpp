// End-to-end tests of `segmix dem` (docs/dem.md sections 4-5) on a tiny cell (~100 particles):
//  - bad input: one clear message naming the key, exit status 2, no output file;
//  - a short run writes the HDF5 file and a --json summary with the required keys;
//  - a run stopped at t1 (its final checkpoint) and continued with --restart to t2 gives
//    exactly the summary of an uninterrupted run to t2;
//  - SIGTERM writes a checkpoint, exits with 128 + 15 and leaves the completed output windows;
//  - an unstable run (overlap limit exceeded) exits 3 with a clear message.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace {

const char* kTiny = R"(# tiny DEM cell for the CLI tests
[mixture]
kind = "density"
d = 0.003
rho_L = 1000.0
rho_H = 4000.0
[flow]
shear_rate = 5.0
height = 0.010
length = 0.013
width = 0.013
overburden_lithostatic = 2.0
[initial]
kind = "rising_top"
[run]
t_end = 0.03
output_interval = 0.01
[dem]
threads = 1
settle_tolerance = 1e3
sample_interval = 0.005
fit_start = 0.0
fit_end = 0.03
)";

struct Result {
  int status;
  std::string out, err;
};

fs::path dir() {
  static const fs::path d = [] {
    auto p = fs::temp_directory_path() / ("segmix_dem_cli_" + std::to_string(::getpid()));
    fs::create_directories(p);
    std::ofstream(p / "tiny.toml") << kTiny;
    return p;
  }();
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result run(const std::string& args) {
  const auto out = dir() / "stdout.txt", err = dir() / "stderr.txt";
  const std::string cmd =
      std::string(SEGMIX_EXE) + " dem " + args + " >" + out.string() + " 2>" + err.string();
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

std::string tiny() { return (dir() / "tiny.toml").string(); }

}  // namespace

TEST(DemCli, UnknownDemKeyIsRejected) {
  const auto h5 = dir() / "bad.h5";
  const Result r = run(tiny() + " --set dem.bogus=1 -o " + h5.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("dem.bogus"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(h5));
}

TEST(DemCli, BadValuesAreRejectedWithTheKey) {
  for (const std::string& set :
       {std::string("dem.gain=-1"), std::string("dem.restitution=1.5"),
        std::string("flow.overburden_lithostatic=0"), std::string("flow.length=0.005"),
        std::string("initial.kind=profile"), std::string("dem.fit_end=0.0")}) {
    const Result r = run(tiny() + " --set " + set);
    EXPECT_EQ(r.status, 2) << set << ": " << r.err;
    // (initial.kind = "profile" is refused by the case parser first: initial.file missing)
    const std::string key =
        set.starts_with("initial.") ? std::string("initial.") : set.substr(0, set.find('='));
    EXPECT_NE(r.err.find(key), std::string::npos) << set << ": " << r.err;
  }
}

TEST(DemCli, TwoDimensionalInitialStatesAreRejected) {
  // A 2D continuum case (sheared patch, lateral half fill) is not a DEM case: refused with the
  // key and the kind, not run as a layered bed.
  for (const char* name : {"patch_low_overburden.toml", "lateral_half.toml"}) {
    const auto h5 = dir() / "two_d.h5";
    const Result r =
        run(std::string(SEGMIX_SOURCE_DIR) + "/cases/2d/" + name + " -o " + h5.string());
    EXPECT_EQ(r.status, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find("initial.kind"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is not available in the DEM"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(h5));
  }
}

TEST(DemCli, RunWritesResultsAndJsonSummary) {
  const auto h5 = dir() / "run.h5";
  const Result r = run(tiny() + " --json --quiet -o " + h5.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"particles", "steps", "wall_s", "particle_steps_per_s", "threads", "D_z", "C_D", "yR_final",
        "phi", "velocity_profile_max_dev", "top_wall_pressure_mean", "contacts",
        "contact_overlap_mean", "contact_overlap_max"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GT(j["particles"].get<double>(), 50);
  EXPECT_GT(j["phi"].get<double>(), 0.4);
  // a settled, sheared bed: about one contact per particle or more, each overlap below the
  // instability limit (dem.max_overlap, 0.2) and the mean below the largest
  EXPECT_GE(j["contacts"].get<double>(), j["particles"].get<double>());
  EXPECT_GT(j["contact_overlap_mean"].get<double>(), 0.0);
  EXPECT_LT(j["contact_overlap_mean"].get<double>(), j["contact_overlap_max"].get<double>());
  EXPECT_LT(j["contact_overlap_max"].get<double>(), 0.2);
  EXPECT_TRUE(fs::exists(h5));
  EXPECT_TRUE(fs::exists(h5.string() + ".ckpt"));
  // The HDF5 layout of docs/output.md.
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  double particles = 0.0;
  const hid_t a = H5Aopen(f, "particles", H5P_DEFAULT);
  ASSERT_GE(a, 0);
  H5Aread(a, H5T_NATIVE_DOUBLE, &particles);
  H5Aclose(a);
  EXPECT_EQ(particles, j["particles"].get<double>());
  auto dims = [&](const char* path) {
    std::vector<hsize_t> d(2, 0);
    const hid_t ds = H5Dopen2(f, path, H5P_DEFAULT);
    if (ds < 0) return d;
    const hid_t sp = H5Dget_space(ds);
    d.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(sp)));
    H5Sget_simple_extent_dims(sp, d.data(), nullptr);
    H5Sclose(sp);
    H5Dclose(ds);
    return d;
  };
  // 3 output windows of 0.01 s; 8 bins of d_bar/2 = 1.5 mm over 1.15 h
  EXPECT_EQ(dims("/profiles/c"), (std::vector<hsize_t>{3, 8}));
  EXPECT_EQ(dims("/profiles/u_x"), (std::vector<hsize_t>{3, 8}));
  EXPECT_EQ(dims("/profiles/pressure"), (std::vector<hsize_t>{3, 8}));
  EXPECT_EQ(dims("/series/msd_z"), (std::vector<hsize_t>{7}));  // t = 0, 0.005, ..., 0.03
  EXPECT_EQ(dims("/series/yR"), (std::vector<hsize_t>{7}));
  H5Fclose(f);
}

namespace {

// The numbers of a dataset or attribute (none for strings), read as doubles.
std::vector<double> numbers_of(hid_t obj, bool attribute) {
  const hid_t type = attribute ? H5Aget_type(obj) : H5Dget_type(obj);
  const hid_t space = attribute ? H5Aget_space(obj) : H5Dget_space(obj);
  std::vector<double> v;
  const H5T_class_t cls = H5Tget_class(type);
  if (cls == H5T_FLOAT || cls == H5T_INTEGER) {
    v.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    if (!v.empty()) {
      if (attribute)
        H5Aread(obj, H5T_NATIVE_DOUBLE, v.data());
      else
        H5Dread(obj, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    }
  }
  H5Sclose(space);
  H5Tclose(type);
  return v;
}

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Every dataset and root attribute of the HDF5 file `f` scanned for values that are not finite.
struct Scan {
  std::size_t datasets = 0, values = 0;
  std::vector<std::string> not_finite;  // their names
};
Scan scan_numbers(hid_t f) {
  Scan scan;
  H5Lvisit(
      f, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t root, const char* name, const H5L_info_t*, void* data) -> herr_t {
        auto& s = *static_cast<Scan*>(data);
        const hid_t obj = H5Oopen(root, name, H5P_DEFAULT);
        if (H5Iget_type(obj) == H5I_DATASET) {
          ++s.datasets;
          const auto v = numbers_of(obj, false);
          s.values += v.size();
          if (!all_finite(v)) s.not_finite.push_back(name);
        }
        H5Oclose(obj);
        return 0;
      },
      &scan);
  H5Aiterate2(
      f, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t obj, const char* name, const H5A_info_t*, void* data) -> herr_t {
        const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
        if (!all_finite(numbers_of(a, true)))
          static_cast<Scan*>(data)->not_finite.push_back(std::string("attribute ") + name);
        H5Aclose(a);
        return 0;
      },
      &scan);
  return scan;
}

}  // namespace

// No NaN leaves segmix (docs/output.md): a bed lower than the profile bins reach (mixture.phi
// = 0.45: fewer particles for the same h) leaves its top bins empty; c and u_x there are 0, with
// phi and mass 0 beside them and the attributes fill_value, fill_where saying so, and no
// dataset, root attribute or --json number of the run is a NaN. A run too short for D_z (2
// samples in the fit window) leaves D_z and C_D out; one without a closed MSD_y window in it
// (2 strain units at gdot 5 1/s are 0.4 s) leaves D_y, D_y_error and C_D_y out, says
// D_y_windows = 0, and has the /msd_y datasets empty.
TEST(DemCli, NoNaNInAnyOutputDataset) {
  const auto h5 = dir() / "nonan.h5";
  const Result r = run(tiny() + " --quiet --json --set mixture.phi=0.45 -o " + h5.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("null"), std::string::npos) << r.out;  // nlohmann::json: NaN -> null
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const Scan scan = scan_numbers(f);
  EXPECT_EQ(scan.datasets, 27u);  // /grid 2, /series 8, /msd_y 5 + 4 of the bands, /profiles 8
  EXPECT_GT(scan.values, 100u);
  EXPECT_TRUE(scan.not_finite.empty()) << scan.not_finite.front();
  EXPECT_GT(H5Aexists(f, "D_z"), 0);
  for (const char* absent : {"D_y", "D_y_error", "C_D_y"})
    EXPECT_EQ(H5Aexists(f, absent), 0) << absent;
  EXPECT_EQ(r.out.find("\"D_y\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"D_y_windows\": 0"), std::string::npos) << r.out;

  auto dataset = [&](const char* path) {
    const hid_t ds = H5Dopen2(f, path, H5P_DEFAULT);
    auto v = numbers_of(ds, false);
    H5Dclose(ds);
    return v;
  };
  const auto phi = dataset("/profiles/phi"), c = dataset("/profiles/c");
  const auto mass = dataset("/profiles/mass"), ux = dataset("/profiles/u_x");
  ASSERT_EQ(phi.size(), 3u * 8u);  // 3 windows x 8 bins
  ASSERT_EQ(c.size(), phi.size());
  std::size_t empty = 0;
  for (std::size_t k = 0; k < phi.size(); ++k) {
    if (phi[k] == 0.0) {
      ++empty;
      EXPECT_EQ(c[k], 0.0) << k;
    }
    if (mass[k] == 0.0) {
      EXPECT_EQ(ux[k], 0.0) << k;
    } else {
      EXPECT_GT(phi[k], 0.0) << k;  // a centre in the bin: volume there
    }
  }
  EXPECT_GE(empty, 3u);  // at least the top bin of each window
  for (const char* path : {"/profiles/c", "/profiles/u_x"}) {
    const hid_t ds = H5Dopen2(f, path, H5P_DEFAULT);
    const hid_t a = H5Aopen(ds, "fill_value", H5P_DEFAULT);
    double fill = -1.0;
    EXPECT_GE(H5Aread(a, H5T_NATIVE_DOUBLE, &fill), 0) << path;
    EXPECT_EQ(fill, 0.0) << path;
    H5Aclose(a);
    H5Dclose(ds);
  }
  H5Fclose(f);

  const auto short_h5 = dir() / "nonan_short.h5";
  const Result s =
      run(tiny() + " --quiet --json --set run.t_end=0.005 --set run.output_interval=0.005 -o " +
          short_h5.string());
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(s.out.find("null"), std::string::npos) << s.out;
  const auto j = nlohmann::json::parse(s.out);
  EXPECT_FALSE(j.contains("D_z"));
  EXPECT_FALSE(j.contains("C_D"));
  EXPECT_TRUE(j.contains("yR_final"));
  const hid_t g = H5Fopen(short_h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(g, 0);
  const Scan short_scan = scan_numbers(g);
  EXPECT_TRUE(short_scan.not_finite.empty()) << short_scan.not_finite.front();
  EXPECT_EQ(H5Aexists(g, "D_z"), 0);
  H5Fclose(g);
}

TEST(DemCli, RestartContinuesExactlyAsAnUninterruptedRun) {
  const auto a = dir() / "a.h5", b = dir() / "b.h5", c = dir() / "c.h5";
  const Result full = run(tiny() + " --json --quiet -o " + a.string());
  ASSERT_EQ(full.status, 0) << full.err;
  const Result first = run(tiny() + " --json --quiet --set run.t_end=0.015 -o " + b.string());
  ASSERT_EQ(first.status, 0) << first.err;
  const Result second =
      run("--restart " + b.string() + ".ckpt --set run.t_end=0.03 --json --quiet -o " + c.string());
  ASSERT_EQ(second.status, 0) << second.err;
  const auto ja = nlohmann::json::parse(full.out), jc = nlohmann::json::parse(second.out);
  for (const char* key : {"steps", "D_z", "yR_final", "phi", "top_wall_pressure_mean",
                          "velocity_profile_max_dev", "bottom_pressure_mean"})
    EXPECT_EQ(ja[key], jc[key]) << key;
}

// A checkpoint of another format version is refused: exit status 2, a message naming the
// version and what to do, no results file, and the checkpoint left as it was (it is also the
// default --checkpoint of a restart). tests/dem/data/tiny_v5.ckpt is a version-5 checkpoint
// of the old binary format (README.md there); its u32 version, after the 8-byte magic, set to
// 4 makes a version-4 one.
TEST(DemCli, RestartFromAnotherCheckpointVersionExitsTwo) {
  const fs::path v5 = fs::path(SEGMIX_SOURCE_DIR) / "tests/dem/data/tiny_v5.ckpt";
  const auto b = dir() / "v.ckpt", c = dir() / "v2.h5";
  for (const std::uint32_t version : {5u, 4u}) {
    fs::copy_file(v5, b, fs::copy_options::overwrite_existing);
    {
      std::fstream f(b, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(8);
      f.write(reinterpret_cast<const char*>(&version), 4);
    }
    const std::string before = slurp(b);
    const Result r = run("--restart " + b.string() + " --json --quiet -o " + c.string());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.err, "segmix: error: " + b.string() + ": checkpoint version " +
                         std::to_string(version) +
                         " was written by another segmix (a binary checkpoint); this build reads "
                         "versions 6 to 8 only: finish the run with the segmix that wrote it, or "
                         "run the case again from its file (segmix dem CASE) with this one\n");
    EXPECT_FALSE(fs::exists(c));
    EXPECT_EQ(slurp(b), before);
  }
}

// A checkpoint damaged, cut short or grown, or a directory given for one: exit status 2, one
// message saying which, nothing written and the checkpoint untouched.
TEST(DemCli, RestartFromABadCheckpointExitsTwoAndWritesNothing) {
  const auto h5 = dir() / "bad_src.h5", ckpt = dir() / "bad_src.h5.ckpt", out = dir() / "bad.h5";
  const Result first = run(
      tiny() + " --quiet --set run.t_end=0.005 --set run.output_interval=0.005 -o " + h5.string());
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string good = slurp(ckpt);
  struct Damage {
    std::string bytes, message_start;
  };
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 1);
  const std::string src = "segmix: error: " + ckpt.string() + ": ";
  for (const Damage& damage :
       {Damage{flipped, src + "is damaged: its contents do not match the checksum of its header"},
        Damage{good.substr(0, good.size() - 1000),
               src + "is truncated: it has " + std::to_string(good.size() - 1000) +
                   " bytes of the " + std::to_string(good.size()) + " it was written with\n"},
        Damage{good + "extra", src + "has 5 bytes after the end of the " +
                                   std::to_string(good.size()) +
                                   " it was written with: the file was changed after it was "
                                   "written\n"}}) {
    std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << damage.bytes;
    const Result r = run("--restart " + ckpt.string() + " --quiet -o " + out.string());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.err.rfind(damage.message_start, 0), 0u) << r.err;
    EXPECT_EQ(r.err.find("truncated") != std::string::npos, damage.bytes.size() < good.size())
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(slurp(ckpt), damage.bytes);
    EXPECT_FALSE(fs::exists(out));
  }
  const Result r = run("--restart " + dir().string() + " --quiet -o " + out.string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err,
            "segmix: error: " + dir().string() + ": is a directory, not a checkpoint file\n");
  EXPECT_FALSE(fs::exists(out));
}

TEST(DemCli, SigtermWritesACheckpointAndExitsCleanly) {
  const auto h5 = dir() / "sig.h5";
  const auto err = dir() / "sig_err.txt";
  const std::string exe = SEGMIX_EXE, case_path = tiny(), out = h5.string();
  std::vector<std::string> args{exe,     "dem",           case_path, "--quiet",
                                "--set", "run.t_end=100", "-o",      out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(pid, SIGTERM);  // the child we started, by its pid
  int raw = 0;
  ::waitpid(pid, &raw, 0);
  EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 128 + SIGTERM) << slurp(err);
  EXPECT_TRUE(fs::exists(h5.string() + ".ckpt"));
  EXPECT_NE(slurp(err).find("checkpoint written"), std::string::npos) << slurp(err);
  // Live publication (docs/output.md): the results file holds the output windows completed
  // before the signal (0.01 s each; 1.5 s of wall time on the tiny cell is well past the first)
  // and says why it stopped.
  ASSERT_TRUE(fs::exists(h5));
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t a = H5Aopen(f, "status", H5P_DEFAULT);
  const hid_t type = H5Aget_type(a);
  std::string status(H5Tget_size(type), '\0');
  H5Aread(a, type, status.data());
  H5Tclose(type);
  H5Aclose(a);
  EXPECT_EQ(status.substr(0, status.find('\0')), "interrupted by signal 15");
  const hid_t ds = H5Dopen2(f, "/profiles/t", H5P_DEFAULT);
  const hid_t sp = H5Dget_space(ds);
  hsize_t windows = 0;
  H5Sget_simple_extent_dims(sp, &windows, nullptr);
  std::vector<double> t(windows);
  if (windows > 0) H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.data());
  H5Sclose(sp);
  H5Dclose(ds);
  H5Fclose(f);
  ASSERT_GE(windows, 1u);
  for (hsize_t k = 0; k < windows; ++k) EXPECT_NEAR(t[k], 0.01 * static_cast<double>(k + 1), 1e-9);
}

TEST(DemCli, UnstableRunStopsWithAClearMessage) {
  const Result r = run(tiny() + " --quiet --set dem.max_overlap=1e-4");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("overlap"), std::string::npos) << r.err;
}

// Every shipped DEM case validates and fills to its recorded particle count (the full runs take
// minutes to hours: they are the validation issue's job, documented in docs/dem.md).
TEST(DemCli, ShippedCasesFillToTheirExpectedSummary) {
  const fs::path cases = fs::path(SEGMIX_SOURCE_DIR) / "cases" / "dem";
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(cases)) {
    if (entry.path().extension() != ".toml") continue;
    const fs::path expected = fs::path(entry.path()).replace_extension(".expected.json");
    ASSERT_TRUE(fs::exists(expected)) << expected;
    std::string args = "'";  // built with += : GCC 12 warns falsely (-Wrestrict) on a + chain
    args += entry.path().string();
    args += "' --dry-run";
    const Result r = run(args);
    ASSERT_EQ(r.status, 0) << entry.path() << ": " << r.err;
    const auto got = nlohmann::json::parse(r.out);
    const auto want = nlohmann::json::parse(slurp(expected));
    for (const char* key : {"particles", "rising_particles", "shear_steps", "dt"})
      EXPECT_EQ(got[key], want[key]) << entry.path() << " " << key;
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

// Snapshots (item 6): VTK XML PolyData files ParaView opens, with radius, species, velocity;
// progress (item 8): plain lines on stderr when it is not a terminal.
TEST(DemCli, SnapshotsAndPlainProgressLines) {
  const auto h5 = dir() / "snap.h5";
  const Result r = run(tiny() + " --set dem.snapshot_interval=0.01 -o " + h5.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("segmix dem: settled after"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);  // no terminal control codes in a file
  int snaps = 0;
  for (const auto& e : fs::directory_iterator(dir())) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with("snap_snap_") || e.path().extension() != ".vtp") continue;
    const std::string text = slurp(e.path());
    EXPECT_NE(text.find("<VTKFile type=\"PolyData\""), std::string::npos);
    EXPECT_NE(text.find("Name=\"radius\""), std::string::npos);
    EXPECT_NE(text.find("Name=\"species\""), std::string::npos);
    EXPECT_NE(text.find("Name=\"velocity\""), std::string::npos);
    EXPECT_NE(text.find("</VTKFile>"), std::string::npos);
    ++snaps;
  }
  EXPECT_EQ(snaps, 4);  // t = 0, 0.01, 0.02, 0.03
  const std::string pvd = slurp(dir() / "snap_snap.pvd");
  EXPECT_NE(pvd.find("file=\"snap_snap_000003.vtp\""), std::string::npos) << pvd;
}
