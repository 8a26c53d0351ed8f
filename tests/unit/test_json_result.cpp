// What no output holds: a number that is not finite.
//
// io::first_non_finite: the check every --json result passes before it is printed
// (cli::print_json, docs/output.md). JSON has no NaN, and nlohmann::json would print one as
// null, which a reader takes for "not measured": the first non-finite number is named by its
// JSON pointer (RFC 6901: '~' as ~0, '/' as ~1), an explicit null and integers pass.
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <vector>

#include "segmix/io/hdf5_writer.hpp"
#include "segmix/io/json_summary.hpp"
#include "segmix/io/schema.hpp"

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

// io::write_field, through which every schema dataset is written, refuses a non-finite value
// (docs/output.md: no dataset holds a NaN), naming the dataset and the element.
TEST(OutputFields, NonFiniteValueIsRefusedNamingItsPathAndElement) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("segmix_unit_nonfinite_" + std::to_string(::getpid()) + ".h5");
  segmix::io::H5Writer h5(path);
  const std::vector<double> good{0.0, 0.5, 1.0}, bad{0.0, std::nan(""), 1.0};
  EXPECT_NO_THROW(segmix::io::write_field(h5, "/grid/y", good));
  try {
    segmix::io::write_field(h5, "/series/t", bad);
    ADD_FAILURE() << "a NaN was written";
  } catch (const std::logic_error& e) {
    EXPECT_EQ(std::string(e.what()), "/series/t: element 1 is not finite (nan); not written");
  }
  h5.close();
  std::filesystem::remove(path);
}
