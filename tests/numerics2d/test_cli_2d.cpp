// `segmix run` on 2D cases, end to end through the executable:
// * -o FILE.h5 writes /grid/x [nx], /grid/y [ny], /profiles/t [nt], /profiles/c [nt, ny, nx]
//   and FILE.xmf (layout in docs/output.md)
//   beside it (a temporal collection of 2DRectMesh grids whose hyperslabs read /c);
// * `mpirun -n 2 segmix run` writes the same fields as one rank, to solver tolerance;
// * PETSc options after CASE reach PETSc (-ksp_type, -pc_type); solver.precondition = false
//   runs unpreconditioned to the same yR; in a 1D run PETSc options are bad input (exit 2);
// * a CVODE failure exits with status 3 and publishes the rows so far (HDF5 and XDMF);
// * velocity.kind = "file": a CSV or HDF5 file with u = gdot y_j in every cell gives the same
//   run as the analytic simple shear; a file of the wrong shape is bad input naming the key.
//   The equation: dc/dt + div(u c) + d/dy[S gdot c (1 - c)] = div(D grad c), zero-flux walls.

#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "segmix/io/hdf5_writer.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

fs::path scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  // The pid: other checkouts may run the same test at once.
  auto dir = fs::temp_directory_path() /
             (std::string("segmix_2d_cli_") + info->name() + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Result run(const std::string& launcher, const std::string& args, const fs::path& dir) {
  const auto o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string cmd = "cd '" + dir.string() + "' && " + launcher + " '" SEGMIX_EXE "' " + args +
                          " >'" + o.string() + "' 2>'" + e.string() + "' </dev/null";
  const int raw = std::system(cmd.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(o), slurp(e)};
}
Result run(const std::string& args, const fs::path& dir) { return run("", args, dir); }

const std::string kMpi2 = "'" MPIEXEC "' -n 2 --oversubscribe --allow-run-as-root";

void write_case(const fs::path& p, const std::string& extra = "") {
  std::ofstream(p) << R"([mixture]
kind = "size"
d_S = 0.002
d_L = 0.004
rho = 2500.0
[flow]
shear_rate = 25.0
height = 0.025
length = 0.1
overburden_lithostatic = 1.0
[numerics]
dimension = 2
cells = 12
cells_x = 20
rtol = 1e-8
atol = 1e-10
[initial]
kind = "patch"
patch_width = 0.03
patch_height = 0.008
[run]
t_end = 0.5
output_interval = 0.25
)" << extra;
}

struct Field {
  std::vector<hsize_t> dims;
  std::vector<double> data;
};
Field read_dataset(const fs::path& file, const char* name) {
  Field f;
  segmix::io::H5Handle h(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  segmix::io::H5Handle d(H5Dopen2(h.get(), name, H5P_DEFAULT), H5Dclose);
  segmix::io::H5Handle s(H5Dget_space(d.get()), H5Sclose);
  f.dims.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s.get())));
  H5Sget_simple_extent_dims(s.get(), f.dims.data(), nullptr);
  hsize_t n = 1;
  for (auto k : f.dims) n *= k;
  f.data.resize(n);
  H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, f.data.data());
  return f;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::fabs(a[k] - b[k]));
  return m;
}

}  // namespace

TEST(Cli2D, WritesHdf5AndXdmfAndTwoRanksAgree) {
  const auto dir = scratch();
  write_case(dir / "case.toml");
  const auto one = run("run case.toml -o one.h5", dir);
  ASSERT_EQ(one.status, 0) << one.err;
  const auto c = read_dataset(dir / "one.h5", "/profiles/c");
  EXPECT_EQ(c.dims, (std::vector<hsize_t>{3, 12, 20}));
  EXPECT_EQ(read_dataset(dir / "one.h5", "/grid/x").dims, std::vector<hsize_t>{20});
  EXPECT_EQ(read_dataset(dir / "one.h5", "/grid/y").dims, std::vector<hsize_t>{12});
  EXPECT_EQ(read_dataset(dir / "one.h5", "/profiles/t").data,
            (std::vector<double>{0.0, 0.25, 0.5}));
  ASSERT_TRUE(fs::exists(dir / "one.xmf"));
  const auto xmf = slurp(dir / "one.xmf");
  EXPECT_NE(xmf.find("CollectionType=\"Temporal\""), std::string::npos);
  // Row 2 of the [3, 12, 20] dataset on a mesh of (12 + 1) x (20 + 1) nodes, one cell thick
  // (tests/paraview opens it in ParaView and checks the cells and their extent).
  EXPECT_NE(xmf.find("one.h5:/profiles/c|2 0 0:1 1 1:1 12 20:3 12 20"), std::string::npos) << xmf;
  EXPECT_NE(xmf.find("TopologyType=\"3DCoRectMesh\" Dimensions=\"2 13 21\""), std::string::npos);
  EXPECT_NE(xmf.find("<Time Value=\"0.5\"/>"), std::string::npos);

  const auto two = run(kMpi2, "run case.toml -o two.h5 --json", dir);
  ASSERT_EQ(two.status, 0) << two.err;
  EXPECT_EQ(nlohmann::json::parse(two.out)["ranks"], 2);
  EXPECT_LT(max_diff(c.data, read_dataset(dir / "two.h5", "/profiles/c").data), 1e-6);
}

TEST(Cli2D, PetscOptionsPassThrough) {
  const auto dir = scratch();
  write_case(dir / "case.toml");
  const auto a = run("run case.toml --json -ksp_type preonly -pc_type jacobi", dir);
  ASSERT_EQ(a.status, 0) << a.err;
  const auto b = run("run case.toml --json --set solver.precondition=false", dir);
  ASSERT_EQ(b.status, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_TRUE(ja["preconditioned"].get<bool>());
  EXPECT_FALSE(jb["preconditioned"].get<bool>());
  EXPECT_EQ(jb["cvode"]["prec_solves"], 0);
  EXPECT_NEAR(ja["yR_final"].get<double>(), jb["yR_final"].get<double>(), 1e-6);
  // 1D runs take no PETSc options.
  std::ofstream(dir / "one_d.toml") << "[mixture]\nkind = \"size\"\nd_S = 0.002\nd_L = 0.004\n"
                                       "rho = 2500.0\n[flow]\nshear_rate = 5.0\nheight = 0.025\n"
                                       "overburden = 100.0\n[run]\nt_end = 1.0\n";
  const auto c = run("run one_d.toml -ksp_type gmres", dir);
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("numerics.dimension = 2"), std::string::npos) << c.err;
}

// PETSc's own options reach PETSc untouched and PETSc acts on them: -options_left prints its
// report, -log_view its log, -options_file F applies F's options (here -log_view), -help its
// option list; all of that goes to stderr, so --json stays one JSON object, and nothing lands in
// the working folder (segmix's parser once read -options_left as "-o ptions_left"). A PETSc
// error from a bad option is one line naming it, exit 2.
TEST(Cli2D, PetscOwnOptionsActAndPrintToStderr) {
  const auto dir = scratch();
  write_case(dir / "case.toml");
  std::ofstream(dir / "petsc.opts") << "-log_view\n";
  const std::set<std::string> before = {"case.toml", "petsc.opts"};
  auto files_now = [&] {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    names.erase("stdout.txt");
    names.erase("stderr.txt");
    return names;
  };
  const std::pair<std::string, std::string> runs[] = {
      {"-options_left", "There are no unused options."},
      {"-log_view", "PETSc Performance Summary"},
      {"-options_file petsc.opts", "PETSc Performance Summary"},
      {"-help", "-ksp_type <now preonly"}};
  double yR = 0.0;
  for (const auto& [option, report] : runs) {
    const auto r = run("run case.toml --json " + option, dir);
    ASSERT_EQ(r.status, 0) << option << ": " << r.err;
    EXPECT_NE(r.err.find(report), std::string::npos) << option << ": " << r.err;
    EXPECT_EQ(r.out.find("PETSc"), std::string::npos) << option;
    const auto j = nlohmann::json::parse(r.out);  // throws unless stdout is one JSON object
    if (yR == 0.0) yR = j["yR_final"].get<double>();
    EXPECT_EQ(j["yR_final"].get<double>(), yR) << option;  // reports only: the same run
    EXPECT_EQ(files_now(), before) << option;
  }

  const auto bad = run("run case.toml --json -ksp_type bogus", dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err,
            "segmix: error: command line: -ksp_type bogus: PETSc: Unable to find requested KSP "
            "type bogus\n");
  EXPECT_EQ(bad.out, "");
  const auto missing = run("run case.toml -options_file nowhere.opts", dir);
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err,
            "segmix: error: command line: -options_file nowhere.opts: PETSc: Unable to open "
            "options file nowhere.opts\n");

  const auto resized = run("run case.toml -da_grid_x 10", dir);  // the grid is the case's
  EXPECT_EQ(resized.status, 2);
  EXPECT_EQ(resized.err,
            "segmix: error: command line: PETSc options: resized the grid to 10 x 12; the case "
            "sets numerics.cells_x = 20, numerics.cells = 12\n");

  // Other subcommands take no PETSc options, and never read them as their own short options.
  const auto steady = run("steady -options_left", dir);
  EXPECT_EQ(steady.status, 2);
  EXPECT_EQ(steady.err,
            "segmix: error: command line: -options_left: unknown option (PETSc options are only "
            "accepted by segmix run with numerics.dimension = 2)\n");
  EXPECT_EQ(files_now(), before);
}

// The 2D solver's switches are case keys ([solver]): validated, stored in the resolved case,
// and acting (solver.max_order = 1 keeps CVODE at BDF1); in 1D they are errors naming the key.
TEST(Cli2D, SolverKeysAreValidatedStoredAndAct) {
  const auto dir = scratch();
  write_case(dir / "case.toml");
  const auto def = run("run case.toml --json", dir);
  ASSERT_EQ(def.status, 0) << def.err;
  const auto jd = nlohmann::json::parse(def.out);
  EXPECT_EQ(jd["case"]["solver"]["krylov_dim"], 30);
  EXPECT_EQ(jd["case"]["solver"]["max_order"], 2);
  EXPECT_EQ(jd["case"]["solver"]["gram_schmidt"], "modified");
  EXPECT_EQ(jd["case"]["solver"]["precondition"], true);
  EXPECT_EQ(jd["cvode"]["last_order"], 2);

  const auto bdf1 = run("run case.toml --json --set solver.max_order=1", dir);
  ASSERT_EQ(bdf1.status, 0) << bdf1.err;
  const auto j1 = nlohmann::json::parse(bdf1.out);
  EXPECT_EQ(j1["cvode"]["last_order"], 1);
  EXPECT_EQ(j1["case"]["solver"]["max_order"], 1);
  EXPECT_GT(j1["cvode"]["steps"].get<long>(), jd["cvode"]["steps"].get<long>());

  const auto cgs = run("run case.toml --json --set solver.gram_schmidt=classical", dir);
  ASSERT_EQ(cgs.status, 0) << cgs.err;
  EXPECT_NEAR(nlohmann::json::parse(cgs.out)["yR_final"].get<double>(),
              jd["yR_final"].get<double>(), 1e-6);

  const std::pair<std::string, std::string> bad[] = {
      {"solver.max_order=6", "solver.max_order (from --set): must lie in [1, 5], got 6"},
      {"solver.krylov_dim=0", "solver.krylov_dim (from --set): must be at least 1, got 0"},
      {"solver.gram_schmidt=fused",
       "solver.gram_schmidt (from --set): \"fused\" is not one of \"modified\" or \"classical\""},
      {"solver.precondition=1",
       "solver.precondition (from --set): expected a boolean (true or false), got an integer 1"},
      {"solver.eps_lin=0", "solver.eps_lin (from --set): must be positive, got 0"}};
  for (const auto& [set, message] : bad) {
    const auto r = run("run case.toml --set " + set + " -o bad.h5", dir);
    EXPECT_EQ(r.status, 2) << set;
    EXPECT_EQ(r.err, "segmix: error: case.toml: " + message + "\n") << set;
    EXPECT_FALSE(fs::exists(dir / "bad.h5"));
  }
  std::ofstream(dir / "one_d.toml") << "[mixture]\nkind = \"size\"\nd_S = 0.002\nd_L = 0.004\n"
                                       "rho = 2500.0\n[flow]\nshear_rate = 5.0\nheight = 0.025\n"
                                       "overburden = 100.0\n[solver]\nkrylov_dim = 10\n";
  const auto one_d = run("run one_d.toml", dir);
  EXPECT_EQ(one_d.status, 2);
  EXPECT_EQ(one_d.err,
            "segmix: error: one_d.toml: solver.krylov_dim: is only used with numerics.dimension "
            "= 2\n");
}

TEST(Cli2D, VelocityFromCsvAndHdf5FilesMatchesAnalyticShear) {
  const auto dir = scratch();
  const double gdot = 25.0, dy = 0.025 / 12;
  {
    std::ofstream csv(dir / "u.csv");
    csv.precision(17);
    csv << "# u = gdot y_j at cell centres, bottom row first\n";
    for (int j = 0; j < 12; ++j) {
      for (int i = 0; i < 20; ++i) csv << (i ? "," : "") << gdot * (j + 0.5) * dy;
      csv << "\n";
    }
    std::vector<double> u;
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 20; ++i) u.push_back(gdot * (j + 0.5) * dy);
    segmix::io::H5Writer h5(dir / "u.h5");
    h5.write("/u", u, {12, 20});
    segmix::io::H5Writer bad(dir / "bad.h5");
    bad.write("/u", u, {20, 12});
  }
  write_case(dir / "analytic.toml");
  write_case(dir / "csv.toml", "[velocity]\nkind = \"file\"\nfile = \"u.csv\"\n");
  write_case(dir / "h5.toml", "[velocity]\nkind = \"file\"\nfile = \"u.h5\"\n");
  write_case(dir / "bad.toml", "[velocity]\nkind = \"file\"\nfile = \"bad.h5\"\n");
  const auto a = run("run analytic.toml --json", dir);
  ASSERT_EQ(a.status, 0) << a.err;
  const double yR = nlohmann::json::parse(a.out)["yR_final"];
  for (const char* name : {"csv.toml", "h5.toml"}) {
    const auto r = run(std::string("run ") + name + " --json", dir);
    ASSERT_EQ(r.status, 0) << r.err;
    // Same run up to round-off in the face velocities, amplified by the adaptive integrator
    // to its tolerance (rtol = 1e-8).
    EXPECT_NEAR(nlohmann::json::parse(r.out)["yR_final"].get<double>(), yR, 1e-8) << name;
  }
  const auto bad = run("run bad.toml", dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("velocity.file"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("[20, 12]"), std::string::npos) << bad.err;
}

TEST(Cli2D, CvodeFailureKeepsTheRowsSoFarAndExits3) {
  // numerics.max_steps = 5 cannot reach the first output time: CVODE stops with too much work.
  const auto dir = scratch();
  write_case(dir / "case.toml");
  const auto r = run("run case.toml --set numerics.max_steps=5 -o part.h5", dir);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("CVODE failed"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(dir / "part.h5"));
  ASSERT_TRUE(fs::exists(dir / "part.xmf"));
  EXPECT_EQ(read_dataset(dir / "part.h5", "/profiles/c").dims, (std::vector<hsize_t>{1, 12, 20}));
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().string().find(".partial-"), std::string::npos) << e.path();
  }
}
