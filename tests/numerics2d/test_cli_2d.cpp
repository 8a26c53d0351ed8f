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

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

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
  auto dir = fs::temp_directory_path() / (std::string("segmix_2d_cli_") + info->name());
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
