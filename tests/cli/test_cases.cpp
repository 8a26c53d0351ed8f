// Every shipped case in cases/*.toml runs as its own CTest (one instantiation per file) and must
//  (1) reproduce the summary stored beside it in <name>.expected.json (regression data with its
//      provenance: command, commit, date, tolerance; scripts/regen_case_expectations.py), and
//  (2) pass physics checks that do not depend on stored numbers:
//      steady (Table I):   0 = d/dy[S gdot c(1-c) - D c_y], zero flux: yR_f agrees with E1 at the
//                          mid-height pressure to the discretisation error (mean mode);
//      run (segregated):   the integral of c is conserved to 1e-12, and the end state is the same
//                          whichever order the bed started in (the steady solve's yR_f).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"

using namespace segmix::test_support;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> shipped_cases() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(SEGMIX_SOURCE_DIR) / "cases")) {
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class ShippedCase : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(ShippedCase, ReproducesExpectedSummaryAndPhysics) {
  const fs::path cases = fs::path(SEGMIX_SOURCE_DIR) / "cases";
  const std::string name = GetParam();
  const fs::path expected_file = cases / (name + ".expected.json");
  ASSERT_TRUE(fs::exists(expected_file)) << "no expected summary beside " << name << ".toml";
  const auto expected = nlohmann::json::parse(slurp(expected_file));
  const std::string command = expected["command"];
  const double tol = expected["tolerance_abs"];

  const auto r =
      run_segmix(command + " '" + (cases / (name + ".toml")).string() + "' --json", scratch_dir());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto got = nlohmann::json::parse(r.out);
  for (const auto& [key, value] : expected["summary"].items()) {
    EXPECT_NEAR(got[key].get<double>(), value.get<double>(), tol)
        << key << " (expected from " << expected["generated_by"] << " at " << expected["commit"]
        << ")";
  }

  if (command == "steady") {
    EXPECT_NEAR(got["yR_final"].get<double>(), got["yR_final_analytic"].get<double>(), 1e-4);
  } else {
    EXPECT_LT(got["mass_drift"].get<double>(), 1e-12);
    const auto steady =
        run_segmix("steady '" + (cases / (name + ".toml")).string() + "' --json", scratch_dir());
    ASSERT_EQ(steady.status, 0) << steady.err;
    const double yR_f = nlohmann::json::parse(steady.out)["yR_final"];
    // Approach to the common steady state: within 1e-3 after 50 s (slowest mode e-folds in
    // ~6.7 s at gdot = 25, docs/model.md E4; the end state does not remember the start).
    EXPECT_NEAR(got["yR_final"].get<double>(), yR_f, 1e-3);
    EXPECT_LT(std::fabs(got["yR_final"].get<double>()), 0.5);  // high overburden: mixed-ish
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, ShippedCase, ::testing::ValuesIn(shipped_cases()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           std::string s = param_info.param;
                           for (char& ch : s) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return s;
                         });
