// Every 2D case in cases/2d/*.toml runs as its own CTest (one instantiation per file) through the
// segmix executable (`segmix run CASE --json`) and must
//  (1) reproduce the summary stored beside it in <name>.expected.json (regression data with its
//      provenance; cases/2d/regen_expected.py), within its tolerance_abs;
//  (2) satisfy what the case demonstrates, the "physics" bounds of the same file (segregates:
//      yR_final high; mixes: c uniform; lateral fill: no lateral contrast left), and for every
//      case: the integral of c conserved to 1e-12 relative, 0 <= c <= 1 at every output (to
//      1e-6, the integrator's tolerance), the run complete.
// The equations, boundary and initial conditions are at the top of each case file.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> cases_2d() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(SEGMIX_SOURCE_DIR) / "cases" / "2d")) {
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class Case2D : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(Case2D, ReproducesExpectedSummaryAndPhysics) {
  const fs::path dir = fs::path(SEGMIX_SOURCE_DIR) / "cases" / "2d";
  const std::string name = GetParam();
  const fs::path expected_file = dir / (name + ".expected.json");
  ASSERT_TRUE(fs::exists(expected_file)) << "no expected summary beside " << name << ".toml";
  const auto expected = nlohmann::json::parse(slurp(expected_file));
  const double tol = expected["tolerance_abs"];

  const fs::path out = fs::temp_directory_path() / ("segmix_2d_case_" + name + ".json");
  const std::string cmd = "'" SEGMIX_EXE "' run '" + (dir / (name + ".toml")).string() +
                          "' --json > '" + out.string() + "' 2>/dev/null </dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto got = nlohmann::json::parse(slurp(out));
  fs::remove(out);

  for (const auto& [key, value] : expected["summary"].items()) {
    EXPECT_NEAR(got[key].get<double>(), value.get<double>(), tol)
        << key << " (expected from " << expected["generated_by"] << " at " << expected["commit"]
        << ")";
  }
  for (const auto& [key, range] : expected["physics"].items()) {
    const double v = got[key].get<double>();
    EXPECT_GE(v, range[0].get<double>()) << key;
    EXPECT_LE(v, range[1].get<double>()) << key;
  }
  EXPECT_EQ(got["status"], "complete");
  EXPECT_LT(got["mass_drift"].get<double>(), 1e-12);
  EXPECT_GT(got["c_min"].get<double>(), -1e-6);
  EXPECT_LT(got["c_max"].get<double>(), 1.0 + 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Cases, Case2D, ::testing::ValuesIn(cases_2d()),
                         [](const auto& p) { return p.param; });
