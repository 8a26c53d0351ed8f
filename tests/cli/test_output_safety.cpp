// No lost data (docs/output-safety.md): end-to-end tests of the segmix executable, one suite per
// class of failure.
//  - FullDisk: writers on a full file system (a tmpfs of 64 or 256 KiB mounted in the scratch
//    directory; skipped with the reason when mounting is not allowed): exit 4 and nothing left
//    when nothing valid could be written, exit 3 and a valid file of the rows published before
//    when a run fills the disk midway; one line on stderr either way (no HDF5 error stack).
//  - OutputPaths: an output that is an input (directly, by hard link or symlink), another output
//    of the same command, or a device or FIFO is refused with exit 2 and one exact message, and
//    the file is left alone; -o F.xmf writes the HDF5 as F.h5 beside it.
//  - OutputLocks: a second run on an output another run holds stops with exit 2 naming the
//    holder's process id; a lock file left by a killed run does not block.
//  - RestartOverrides: a restart that changes a key defining the particles or physics, or asks
//    for a run.t_end shorter than the time already sheared, stops with exit 2 naming the key and
//    both values; the output and the keys restart.hpp allows still run.
//  - StopSignals: SIGTERM/SIGINT stop run (1D and 2D), sweep and dem at a safe point: a valid
//    file with status "interrupted by signal N", no temporaries or lock files, exit 128 + N.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "../support/h5_read.hpp"
#include "cli_support.hpp"

extern char** environ;

namespace fs = std::filesystem;
using segmix::test_support::h5_string_attribute;
using segmix::test_support::run_segmix;
using segmix::test_support::scratch_dir;
using segmix::test_support::slurp;
using segmix::test_support::write_file;

namespace {

const std::string kSource = SEGMIX_SOURCE_DIR;
const std::string kCase = kSource + "/cases/segregated_size_rising_top_P20.toml";
const std::string kPatch = kSource + "/cases/2d/patch_low_overburden.toml";
// About 100 particles; settles in a few thousand steps (tests/paraview/tiny_dem.toml).
const std::string kTinyDem = kSource + "/tests/paraview/tiny_dem.toml";

std::size_t lines(const std::string& s) {
  std::size_t n = 0;
  for (char ch : s) n += ch == '\n' ? 1 : 0;
  return n;
}

// Files in `dir` whose name contains `part` (".partial-", ".lock").
std::vector<std::string> names_with(const fs::path& dir, const std::string& part) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(part) != std::string::npos)
      out.push_back(e.path().filename().string());
  return out;
}

// The rows of a dataset and the root attribute "status" of an HDF5 file ("" and 0 if absent).
struct H5Summary {
  bool opened = false;
  hsize_t rows = 0;
  std::string status;
};
H5Summary h5_summary(const fs::path& file, const char* dataset) {
  H5Summary s;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return s;
  s.opened = true;
  const hid_t ds = H5Dopen2(f, dataset, H5P_DEFAULT);
  if (ds >= 0) {
    const hid_t sp = H5Dget_space(ds);
    hsize_t dims[3] = {0, 0, 0};
    H5Sget_simple_extent_dims(sp, dims, nullptr);
    s.rows = dims[0];
    H5Sclose(sp);
    H5Dclose(ds);
  }
  if (H5Aexists(f, "status") > 0) s.status = h5_string_attribute(f, "status");
  H5Fclose(f);
  return s;
}

// Start `segmix args...` in `dir` with stderr to `err`; returns its pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& dir, const fs::path& err) {
  std::vector<std::string> all{SEGMIX_EXE};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const std::string old = fs::current_path().string();
  fs::current_path(dir);  // posix_spawn has no working-directory action in glibc 2.36's API
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, SEGMIX_EXE, &fa, nullptr, argv.data(), environ);
  fs::current_path(old);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Wait (at most a minute, so a broken build fails instead of hanging) until `path` exists.
bool wait_for(const fs::path& path, pid_t pid) {
  for (int k = 0; k < 600; ++k) {
    if (fs::exists(path)) return true;
    int raw = 0;
    if (::waitpid(pid, &raw, WNOHANG) == pid) return false;  // it ended before
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

int wait_status(pid_t pid) {
  int raw = 0;
  ::waitpid(pid, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// A tmpfs of `kib` KiB mounted at dir/full for the test's lifetime (needs root).
class SmallDisk {
 public:
  SmallDisk(const fs::path& dir, int kib) : path_(dir / "full") {
    fs::create_directories(path_);
    const std::string options = "size=" + std::to_string(kib) + "k";
    if (::mount("tmpfs", path_.c_str(), "tmpfs", 0, options.c_str()) == 0)
      mounted_ = true;
    else
      error_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (mounted_) ::umount(path_.c_str());
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  bool mounted_ = false;
  std::string error_;
};

#define MOUNT_OR_SKIP(disk)                                                          \
  if (!(disk).mounted())                                                             \
  GTEST_SKIP() << "cannot mount a small tmpfs to fill (needs root, CAP_SYS_ADMIN): " \
               << (disk).error()

}  // namespace

// ---------------------------------------------------------------------------------- FullDisk

TEST(FullDisk, SweepCsvThatDoesNotFitExitsFourAndLeavesNothing) {
  const auto dir = scratch_dir();
  SmallDisk disk(dir, 64);
  MOUNT_OR_SKIP(disk);
  // 2000 rows of four 17-digit numbers: about 150 KB for a 64 KiB disk.
  const auto r = run_segmix("sweep '" + kCase +
                                "' --key flow.overburden_lithostatic --range 0.1:10:2000 "
                                "--csv full/s.csv",
                            dir);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_TRUE(std::regex_search(
      r.err, std::regex("^segmix: error: cannot write full/s\\.csv\\.partial-[0-9]+: No space "
                        "left on device\n$")))
      << r.err;
  EXPECT_TRUE(fs::is_empty(disk.path()));  // no cut file, no temporary
}

TEST(FullDisk, SweepHdf5ThatDoesNotFitReportsOneLine) {
  const auto dir = scratch_dir();
  SmallDisk disk(dir, 64);
  MOUNT_OR_SKIP(disk);
  // 4 datasets of 5000 doubles: 160 KB. HDF5 would print its error stack (tens of lines).
  const auto r = run_segmix("sweep '" + kCase +
                                "' --key flow.overburden_lithostatic --range 0.1:10:5000 "
                                "-o full/s.h5",
                            dir);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("cannot write full/s.h5.partial-"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(disk.path()));
}

TEST(FullDisk, SteadyCsvThatDoesNotFitExitsFour) {
  const auto dir = scratch_dir();
  SmallDisk disk(dir, 64);
  MOUNT_OR_SKIP(disk);
  const auto r =
      run_segmix("steady '" + kCase + "' --set numerics.cells=5000 --csv full/p.csv", dir);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(disk.path()));
}

// A DEM checkpoint that does not fit (16 KiB disk): one line naming the checkpoint, exit 3
// with the run's output kept (its windows so far), nothing left on the full disk.
TEST(FullDisk, DemCheckpointThatDoesNotFitIsOneLineAndKeepsTheOutput) {
  const auto dir = scratch_dir();
  SmallDisk disk(dir, 16);
  MOUNT_OR_SKIP(disk);
  const auto r = run_segmix("dem '" + kTinyDem + "' --quiet -o d.h5 --checkpoint full/c.ckpt", dir);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_TRUE(std::regex_search(
      r.err, std::regex("^segmix: error: cannot write full/c\\.ckpt\\.partial-[0-9]+ \\(HDF5's "
                        "H5[A-Za-z]+ failed\\); d\\.h5 keeps the [0-9]+ output windows? "
                        "published before\n$")))
      << r.err;
  EXPECT_TRUE(fs::is_empty(disk.path()));
  EXPECT_TRUE(fs::exists(dir / "d.h5"));
}

TEST(FullDisk, RunThatFillsTheDiskKeepsTheRowsPublishedBefore) {
  const auto dir = scratch_dir();
  SmallDisk disk(dir, 16 * 1024);
  MOUNT_OR_SKIP(disk);
  // 5001 output times of 200 cells (8 MB) fit the 16 MiB disk when the run starts (a run whose
  // file cannot fit is refused up front, CliResourceLimits). Once its first row is published
  // the run is paused, another file takes the rest of the disk, and the run goes on: it stops
  // at the first row that no longer fits, keeping the rows published before.
  const pid_t pid = spawn({"run", kCase, "--set", "run.t_end=50", "--set",
                           "run.output_interval=0.01", "-o", "full/r.h5"},
                          dir, dir / "err.txt");
  ASSERT_GT(pid, 0);
  bool published = false;
  for (int k = 0; k < 60000 && !published; ++k) {  // at most a minute
    published = fs::exists(disk.path() / "r.h5");
    if (!published) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::kill(pid, SIGSTOP);  // the child we started, by its pid
  ASSERT_TRUE(published) << slurp(dir / "err.txt");
  {
    const int fd = ::open((disk.path() / "filler").c_str(), O_WRONLY | O_CREAT, 0644);
    const std::vector<char> block(64 * 1024, 'x');
    while (::write(fd, block.data(), block.size()) > 0) {
    }
    ::close(fd);
  }
  ::kill(pid, SIGCONT);
  const int status = wait_status(pid);
  const std::string err = slurp(dir / "err.txt");
  EXPECT_EQ(status, 3) << err;
  EXPECT_EQ(lines(err), 1u) << err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      err, m,
      std::regex("^segmix: error: cannot (write|publish) .*No space left on device; full/r\\.h5 "
                 "keeps the ([0-9]+) output times? published before\n$")))
      << err;
  const auto kept = std::stoul(m[2].str());
  const H5Summary h5 = h5_summary(disk.path() / "r.h5", "/series/t");
  ASSERT_TRUE(h5.opened);
  EXPECT_GE(kept, 1u);
  EXPECT_LT(kept, 5001u);
  EXPECT_EQ(h5.rows, kept);
  EXPECT_EQ(h5_summary(disk.path() / "r.h5", "/profiles/c").rows, kept);
  EXPECT_TRUE(names_with(disk.path(), ".partial-").empty());
  EXPECT_TRUE(names_with(disk.path(), ".lock").empty());
}

TEST(FullDisk, RunThatCannotWriteItsFirstRowExitsFourWithoutACrash) {
  const auto dir = scratch_dir();
  SmallDisk disk(dir, 512);
  MOUNT_OR_SKIP(disk);
  // 2 output times of 20000 cells (320 kB) pass the up-front check of a 512 KiB disk, but the
  // first row allocates a chunk of 64 rows (10 MB): the file of the first output time does not
  // fit. libhdf5 would crash at exit on the file it failed to flush (hdf5_writer.hpp
  // prepare_hdf5).
  const auto r = run_segmix("run '" + kCase +
                                "' --set numerics.cells=20000 --set run.t_end=0.01 "
                                "--set run.output_interval=0.01 -o full/r.h5",
                            dir);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_TRUE(std::regex_search(
      r.err, std::regex("^segmix: error: cannot write full/r\\.h5\\.partial-[0-9]+ \\(HDF5 "
                        "[A-Za-z0-9]+ of [^)]+\\): No space left on device\n$")))
      << r.err;
  EXPECT_TRUE(fs::is_empty(disk.path()));
}

// ------------------------------------------------------------------------------- OutputPaths

TEST(OutputPaths, OutputThatIsTheCaseFileIsRefused) {
  const auto dir = scratch_dir();
  fs::copy_file(kCase, dir / "c.toml");
  const std::string before = slurp(dir / "c.toml");
  fs::create_hard_link(dir / "c.toml", dir / "hard.h5");
  fs::create_symlink("c.toml", dir / "sym.h5");
  for (const std::string o : {"c.toml", "hard.h5", "sym.h5", "./c.toml"}) {
    const auto r = run_segmix("steady c.toml -o " + o, dir);
    EXPECT_EQ(r.status, 2) << o << ": " << r.err;
    EXPECT_EQ(r.err, "segmix: error: -o: " + o +
                         ": is the case file (c.toml), an input of this command; give the output "
                         "another name\n");
  }
  EXPECT_EQ(slurp(dir / "c.toml"), before);
  EXPECT_FALSE(fs::exists(dir / "c.xmf"));
}

TEST(OutputPaths, TwoOutputsOfOneCommandMustDiffer) {
  const auto dir = scratch_dir();
  fs::copy_file(kCase, dir / "c.toml");
  const auto a = run_segmix("steady c.toml -o x --csv x", dir);
  EXPECT_EQ(a.status, 2);
  EXPECT_EQ(a.err,
            "segmix: error: --csv: x: is also the output of -o; give each output its own file\n");
  const auto b = run_segmix("steady c.toml -o x.h5 --csv x.xmf", dir);
  EXPECT_EQ(b.status, 2);
  EXPECT_EQ(b.err,
            "segmix: error: --csv: x.xmf: is also the XDMF file beside -o x.h5; give each output "
            "its own file\n");
  const auto c =
      run_segmix("sweep c.toml --key flow.shear_rate --values 1,2 -o t.h5 --csv t.h5", dir);
  EXPECT_EQ(c.status, 2);
  EXPECT_EQ(c.err,
            "segmix: error: --csv: t.h5: is also the output of -o; give each output its own "
            "file\n");
  const auto d = run_segmix("dem '" + kTinyDem + "' -o d.h5 --checkpoint d.xmf", dir);
  EXPECT_EQ(d.status, 2);
  EXPECT_EQ(d.err,
            "segmix: error: --checkpoint: d.xmf: is also the XDMF file beside -o d.h5; give each "
            "output its own file\n");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "c.toml") << "written: " << e.path();
}

TEST(OutputPaths, XdmfNameGivesTheHdf5FileBesideIt) {
  const auto dir = scratch_dir();
  const auto r = run_segmix("run '" + kPatch + "' --set run.t_end=0.5 -o p.xmf", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(h5_summary(dir / "p.h5", "/series/t").rows, 2u);  // t = 0 and 0.5
  const std::string xmf = slurp(dir / "p.xmf");
  EXPECT_TRUE(xmf.starts_with("<?xml")) << xmf.substr(0, 40);
  EXPECT_NE(xmf.find(">p.h5:/profiles/c|"), std::string::npos);
  // The HDF5 sibling of an XDMF name may not be an input either.
  write_file(dir / "q.h5", slurp(kCase));
  const auto q = run_segmix("steady q.h5 -o q.xmf", dir);
  EXPECT_EQ(q.status, 2);
  EXPECT_EQ(q.err,
            "segmix: error: -o: q.h5: the HDF5 file of -o q.xmf is the case file (q.h5), an input "
            "of this command; give the output another name\n");
  // sweep writes no XDMF: an .xmf name is a mistake.
  const auto s = run_segmix("sweep '" + kCase + "' --key flow.shear_rate --values 1 -o s.xmf", dir);
  EXPECT_EQ(s.status, 2);
  EXPECT_EQ(s.err,
            "segmix: error: -o: s.xmf: names an XDMF file, but this command writes HDF5 only (no "
            "XDMF); give the HDF5 file's name (e.g. F.h5)\n");
}

TEST(OutputPaths, DevicesAndFifosAreNotReplaced) {
  const auto dir = scratch_dir();
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0644), 0);
  const auto f = run_segmix("steady '" + kCase + "' --csv fifo", dir);
  EXPECT_EQ(f.status, 2);
  EXPECT_EQ(f.err,
            "segmix: error: --csv: fifo: is a FIFO, not a regular file (segmix replaces an output "
            "by renaming a new file onto it); give a file name\n");
  struct stat st {};
  ASSERT_EQ(::stat((dir / "fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  // A copy of /dev/null (char device 1:3): only root may create one.
  if (::mknod((dir / "null").c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0)
    GTEST_SKIP() << "mknod of a character device needs root: " << std::strerror(errno);
  for (const std::string& args :
       {std::string("steady '") + kCase + "' -o null",
        std::string("dem '") + kTinyDem + "' --checkpoint null --dry-run"}) {
    const auto r = run_segmix(args, dir);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_NE(r.err.find(": null: is a character device, not a regular file"), std::string::npos)
        << r.err;
    ASSERT_EQ(::stat((dir / "null").c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
  }
}

TEST(OutputPaths, SnapshotFolderIsCheckedBeforeAnyWork) {
  const auto dir = scratch_dir();
  const auto r = run_segmix("dem '" + kTinyDem +
                                "' --quiet --set dem.snapshot_interval=0.01 "
                                "--set dem.snapshot_prefix=nowhere/snap -o d.h5",
                            dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "segmix: error: dem.snapshot_prefix: nowhere/snap.pvd: directory nowhere does not "
            "exist\n");
  EXPECT_FALSE(fs::exists(dir / "d.h5"));
}

TEST(OutputPaths, CompareOutputMayNotBeADemRun) {
  const auto dir = scratch_dir();
  fs::copy_file(kSource + "/dem_reference/standard_size_P1_60s_2691dd9.h5", dir / "run.h5");
  const auto r = run_segmix("compare '" + kCase + "' --dem run.h5 -o run.h5", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "segmix: error: -o: run.h5: is a --dem run (run.h5), an input of this command; give "
            "the output another name\n");
}

// ------------------------------------------------------------------------------- OutputLocks

TEST(OutputLocks, SecondRunOnTheSameOutputIsRefused) {
  const auto dir = scratch_dir();
  const pid_t first = spawn({"dem", kTinyDem, "--quiet", "--set", "run.t_end=100", "-o", "d.h5"},
                            dir, dir / "first.txt");
  ASSERT_GT(first, 0);
  ASSERT_TRUE(wait_for(dir / "d.h5.ckpt.lock", first)) << slurp(dir / "first.txt");
  const std::string holder = std::to_string(first);
  const auto a = run_segmix("dem '" + kTinyDem + "' --quiet -o d.h5", dir);
  EXPECT_EQ(a.status, 2);
  EXPECT_EQ(a.err, "segmix: error: -o: d.h5: output d.h5 is in use by process " + holder + "\n");
  // Another -o, but the first run's checkpoint.
  const auto b = run_segmix("dem '" + kTinyDem + "' --quiet -o e.h5 --checkpoint d.h5.ckpt", dir);
  EXPECT_EQ(b.status, 2);
  EXPECT_EQ(b.err,
            "segmix: error: --checkpoint: d.h5.ckpt: output d.h5.ckpt is in use by process " +
                holder + "\n");
  EXPECT_FALSE(fs::exists(dir / "e.h5"));
  // Another command on the same file.
  const auto c = run_segmix("run '" + kCase + "' -o d.h5", dir);
  EXPECT_EQ(c.status, 2);
  EXPECT_EQ(c.err, "segmix: error: -o: d.h5: output d.h5 is in use by process " + holder + "\n");
  ::kill(first, SIGTERM);  // the child we started, by its pid
  EXPECT_EQ(wait_status(first), 128 + SIGTERM) << slurp(dir / "first.txt");
  EXPECT_TRUE(names_with(dir, ".lock").empty());
}

TEST(OutputLocks, LockFileOfAKilledRunDoesNotBlock) {
  const auto dir = scratch_dir();
  write_file(dir / "x.h5.lock", "999999\n");  // no process holds it: its owner was killed
  const auto r = run_segmix("steady '" + kCase + "' -o x.h5", dir);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(h5_summary(dir / "x.h5", "/profiles/c").opened);
  EXPECT_TRUE(names_with(dir, ".lock").empty());
}

// -------------------------------------------------------------------------- RestartOverrides

class RestartOverrides : public ::testing::Test {
 protected:
  static fs::path dir_;
  static void SetUpTestSuite() {
    dir_ =
        fs::temp_directory_path() / ("segmix_test_RestartOverrides_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // 0.02 s sheared; the checkpoint is a.h5.ckpt.
    const auto r = run_segmix("dem '" + kTinyDem + "' --quiet --set run.t_end=0.02 -o a.h5", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
};
fs::path RestartOverrides::dir_;

TEST_F(RestartOverrides, KeysOfTheParticlesAndPhysicsCannotChange) {
  const std::string allowed =
      "; a restart continues its particles, so only run.t_end, run.output_interval, "
      "dem.checkpoint, dem.checkpoint_interval, dem.threads and dem.type_map may change\n";
  const std::pair<std::string, std::string> cases[] = {
      {"dem.seed=7", "dem.seed: = 7 differs from the checkpoint's 1"},
      {"initial.c0=0.3", "initial.c0: = 0.3 differs from the checkpoint's 0.5"},
      {"flow.height=0.011", "flow.height: = 0.011 differs from the checkpoint's 0.01"},
      {"dem.bin_width=0.002", "dem.bin_width: = 0.002 differs from the checkpoint's 0"},
      {"mixture.d=0.0031", "mixture.d: = 0.0031 differs from the checkpoint's 0.003"},
      {"flow.length=0.02", "flow.length: = 0.02 differs from the checkpoint's 0.013"},
  };
  for (const auto& [set, message] : cases) {
    const auto r = run_segmix("dem --restart a.h5.ckpt --quiet --set " + set + " -o b.h5", dir_);
    EXPECT_EQ(r.status, 2) << set;
    EXPECT_EQ(r.err, "segmix: error: --restart: " + message + allowed) << set;
    EXPECT_FALSE(fs::exists(dir_ / "b.h5")) << set;
  }
}

TEST_F(RestartOverrides, ShorterEndTimeThanShearedIsRefused) {
  const auto r = run_segmix(
      "dem --restart a.h5.ckpt --quiet --set run.t_end=0.01 --set run.output_interval=0.005 "
      "-o b.h5",
      dir_);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "segmix: error: --restart: run.t_end: = 0.01 s is shorter than the 0.02 s the "
            "checkpoint has already sheared; give at least that\n");
  EXPECT_FALSE(fs::exists(dir_ / "b.h5"));
}

TEST_F(RestartOverrides, EndTimeOutputAndThreadsMayChange) {
  const auto r = run_segmix(
      "dem --restart a.h5.ckpt --quiet --set run.t_end=0.03 --set run.output_interval=0.015 "
      "--set dem.threads=2 --checkpoint c.ckpt -o c.h5",
      dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const H5Summary h5 = h5_summary(dir_ / "c.h5", "/profiles/t");
  EXPECT_EQ(h5.status, "complete");
  // windows at 0.01, 0.02 (before the restart), then 0.03 with the new interval
  EXPECT_EQ(h5.rows, 3u);
}

// ------------------------------------------------------------------------------- StopSignals

namespace {

struct Stopped {
  int status = -1;
  std::string err;
};

// Start `args` in `dir`, wait for `ready` to exist (the run has published or locked), send
// `sig`, wait for the end.
Stopped stop_after(const std::vector<std::string>& args, const fs::path& dir, const fs::path& ready,
                   int sig) {
  const pid_t pid = spawn(args, dir, dir / "err.txt");
  if (pid <= 0) return {};
  if (!wait_for(ready, pid)) {
    ::kill(pid, SIGKILL);  // the child we started, by its pid
    wait_status(pid);
    return {-2, slurp(dir / "err.txt")};
  }
  ::kill(pid, sig);  // the child we started, by its pid
  const int status = wait_status(pid);
  return {status, slurp(dir / "err.txt")};
}

void expect_no_temporaries(const fs::path& dir) {
  EXPECT_TRUE(names_with(dir, ".partial-").empty());
  EXPECT_TRUE(names_with(dir, ".lock").empty());
}

// "... N output rows kept ..." of a run's stop message.
hsize_t rows_in_message(const std::string& err) {
  std::smatch m;
  if (!std::regex_search(err, m, std::regex("; ([0-9]+) output rows kept in "))) return 0;
  return std::stoul(m[1].str());
}

}  // namespace

TEST(StopSignals, RunOneDimensionalPublishesItsRowsOnSigterm) {
  const auto dir = scratch_dir();
  const auto s = stop_after(
      {"run", kCase, "--set", "run.t_end=1e3", "--set", "run.output_interval=0.01", "-o", "r.h5"},
      dir, dir / "r.h5", SIGTERM);
  EXPECT_EQ(s.status, 128 + SIGTERM) << s.err;
  EXPECT_TRUE(std::regex_match(
      s.err, std::regex("segmix run: signal 15: stopped at t = [0-9.e+]+ s; [0-9]+ output rows "
                        "kept in r\\.h5\n")))
      << s.err;
  const H5Summary h5 = h5_summary(dir / "r.h5", "/series/t");
  EXPECT_EQ(h5.status, "interrupted by signal 15");
  EXPECT_GE(h5.rows, 1u);  // t = 0 at least: the signal may come right after it
  EXPECT_EQ(h5.rows, rows_in_message(s.err));
  EXPECT_TRUE(fs::exists(dir / "r.xmf"));
  expect_no_temporaries(dir);
}

TEST(StopSignals, RunOneDimensionalStopsOnSigint) {
  const auto dir = scratch_dir();
  const auto s =
      stop_after({"run", kCase, "--set", "run.t_end=1e6", "-o", "r.h5"}, dir, dir / "r.h5", SIGINT);
  EXPECT_EQ(s.status, 128 + SIGINT) << s.err;
  EXPECT_EQ(h5_summary(dir / "r.h5", "/series/t").status, "interrupted by signal 2");
  expect_no_temporaries(dir);
}

TEST(StopSignals, RunTwoDimensionalPublishesItsRowsOnSigterm) {
  const auto dir = scratch_dir();
  const auto s = stop_after({"run", kPatch, "--set", "run.t_end=1e5", "-o", "p.h5"}, dir,
                            dir / "p.h5", SIGTERM);
  EXPECT_EQ(s.status, 128 + SIGTERM) << s.err;
  const H5Summary h5 = h5_summary(dir / "p.h5", "/profiles/c");
  EXPECT_EQ(h5.status, "interrupted by signal 15");
  EXPECT_GE(h5.rows, 1u);
  EXPECT_EQ(h5.rows, rows_in_message(s.err));
  expect_no_temporaries(dir);
}

TEST(StopSignals, SweepWritesTheValuesSolvedOnSigterm) {
  const auto dir = scratch_dir();
  // 2000 values of 20000 cells: tens of seconds; the signal comes once the outputs are locked.
  const auto s =
      stop_after({"sweep", kCase, "--key", "flow.overburden_lithostatic", "--range", "0.1:10:2000",
                  "--set", "numerics.cells=20000", "-o", "s.h5", "--csv", "s.csv"},
                 dir, dir / "s.csv.lock", SIGTERM);
  EXPECT_EQ(s.status, 128 + SIGTERM) << s.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_match(
      s.err, m,
      std::regex("segmix sweep: signal 15: stopped after ([0-9]+) of 2000 values; their rows "
                 "are written\n")))
      << s.err;
  const auto solved = std::stoul(m[1].str());
  const H5Summary h5 = h5_summary(dir / "s.h5", "/sweep/values");
  EXPECT_EQ(h5.status, "interrupted by signal 15");
  EXPECT_EQ(h5.rows, solved);
  const std::string csv = slurp(dir / "s.csv");
  EXPECT_NE(
      csv.find("# status: interrupted by signal 15 after " + m[1].str() + " of 2000 values\n"),
      std::string::npos);
  EXPECT_EQ(lines(csv), 4 + solved);  // three # lines, the header, the rows
  expect_no_temporaries(dir);
}

TEST(StopSignals, DemLeavesNoTemporariesOnSigterm) {
  const auto dir = scratch_dir();
  const auto s = stop_after({"dem", kTinyDem, "--quiet", "--set", "run.t_end=100", "-o", "d.h5"},
                            dir, dir / "d.h5", SIGTERM);
  EXPECT_EQ(s.status, 128 + SIGTERM) << s.err;
  EXPECT_EQ(h5_summary(dir / "d.h5", "/profiles/t").status, "interrupted by signal 15");
  EXPECT_TRUE(fs::exists(dir / "d.h5.ckpt"));
  expect_no_temporaries(dir);
}
