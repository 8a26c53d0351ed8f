// io::first_non_finite: the check every --json result passes before it is printed
// (cli::print_json, docs/output.md). JSON has no NaN, and nlohmann::json would print one as
// null, which a reader takes for "not measured": the first non-finite number is named by its
// JSON pointer (RFC 6901: '~' as ~0, '/' as ~1), an explicit null and integers pass.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

#include "segmix/io/json_summary.hpp"

using segmix::io::first_non_finite;

TEST(JsonResult, FirstNonFiniteNumberIsNamedByItsJsonPointer) {
  nlohmann::json j = {{"a", 1.0},
                      {"b", {{"c", {0.5, std::numeric_limits<double>::quiet_NaN(), 2.0}}}},
                      {"n", nullptr},
                      {"k", 3}};
  EXPECT_EQ(first_non_finite(j), std::optional<std::string>("/b/c/1"));
  j["b"]["c"][1] = 0.25;
  EXPECT_EQ(first_non_finite(j), std::nullopt);  // the null and the integer pass
  j["x/y~"] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(first_non_finite(j), std::optional<std::string>("/x~1y~0"));
  EXPECT_EQ(first_non_finite(nlohmann::json(std::nan(""))), std::optional<std::string>(""));
}
