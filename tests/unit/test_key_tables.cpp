// Key tables (config/key_table.hpp): the readers apply the table's defaults and bounds with the
// documented messages, the shared parser reads exactly the shared table's keys with its
// defaults, and the markdown of docs/cases.md is rendered from the table's fields.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../support/key_tables.hpp"
#include "segmix/config/case.hpp"
#include "segmix/config/key_table.hpp"
#include "support.hpp"

using namespace segmix;
using config::KeySpec;
using config::KeyType;
using config::Presence;

namespace {

std::string bounds_message(const KeySpec& spec, const std::string& value) {
  auto r = config::CaseReader::from_string("[s]\nk = " + value + "\n", "t.toml");
  try {
    config::read_real(r, spec);
  } catch (const config::InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(KeyTable, BoundsMessagesNameTheKeyAndQuoteTheValue) {
  KeySpec k{.name = "s.k", .bounds = config::kPositive};
  EXPECT_EQ(bounds_message(k, "0"), "t.toml: s.k: must be positive, got 0");
  EXPECT_EQ(bounds_message(k, "1e-300"), "no error");
  k.bounds = config::kNonNegative;
  EXPECT_EQ(bounds_message(k, "-1"), "t.toml: s.k: must be >= 0, got -1");
  EXPECT_EQ(bounds_message(k, "0"), "no error");
  k.bounds = config::interval(0.0, false, 1.0, false);
  EXPECT_EQ(bounds_message(k, "1.2"), "t.toml: s.k: must lie in (0, 1), got 1.2");
  EXPECT_EQ(bounds_message(k, "1"), "t.toml: s.k: must lie in (0, 1), got 1");
  k.bounds = config::interval(0.0, true, 0.5, false);
  EXPECT_EQ(bounds_message(k, "0"), "no error");
  EXPECT_EQ(bounds_message(k, "0.5"), "t.toml: s.k: must lie in [0, 0.5), got 0.5");
  k.bounds = config::at_least(10.0);
  k.bounds_note = "(dt = t_c / timestep_fraction)";
  EXPECT_EQ(bounds_message(k, "9.5"),
            "t.toml: s.k: must be at least 10, got 9.5 (dt = t_c / timestep_fraction)");
}

TEST(KeyTable, DefaultsApplyOnlyWhenAbsentAndRequiredKeysAreRequired) {
  const KeySpec with_default{.name = "s.x", .real_default = 0.25, .bounds = config::kPositive};
  const KeySpec required{.name = "s.y", .presence = Presence::Required};
  const KeySpec count{.name = "s.n", .type = KeyType::Integer, .int_default = 7};
  auto r = config::CaseReader::from_string("[s]\nk = 1\n", "t.toml");
  EXPECT_EQ(config::read_real(r, with_default), 0.25);
  EXPECT_EQ(config::read_int(r, count), 7);
  EXPECT_THROW(config::read_real(r, required), config::InputError);
  auto r2 = config::CaseReader::from_string("[s]\nx = 2.5\nn = 3\n", "t.toml");
  EXPECT_EQ(config::read_real(r2, with_default), 2.5);
  EXPECT_EQ(config::read_int(r2, count), 3);
  // The defaults are recorded in the resolved case.
  const auto j = nlohmann::json::parse(r.resolved_json());
  EXPECT_EQ(j["s"]["x"], 0.25);
  EXPECT_EQ(j["s"]["n"], 7);
}

TEST(KeyTable, SharedParserReadsTheSharedTableWithItsDefaults) {
  const auto c = test_support::make_case({});
  const auto resolved = nlohmann::json::parse(c.resolved_json);
  test_support::expect_table_matches_resolved(config::shared_keys(), resolved);
  test_support::expect_resolved_keys_declared(resolved, {&config::shared_keys()});
  // The parameter structs' initialisers are the defaults the table states.
  EXPECT_EQ(config::shared_keys()["mixture.phi"].real_default, 0.6);
  EXPECT_EQ(config::shared_keys()["numerics.cells"].int_default, 200);
  EXPECT_EQ(config::shared_keys()["model.pressure"].text_default, "mean");
}

TEST(KeyTable, MarkdownRowsComeFromTheFields) {
  static constexpr std::string_view kNames[] = {"a", "b"};
  const KeySpec keys[] = {{.name = "s.x",
                           .unit = "m",
                           .real_default = 0.5,
                           .bounds = config::interval(0.0, false, 1.0, true),
                           .bounds_note = "(why)",
                           .rule = "< `s.y`",
                           .help = "an x"},
                          {.name = "s.c",
                           .type = KeyType::Choice,
                           .text_default = "b",
                           .choices = kNames,
                           .when = "2D only",
                           .help = "a | choice"}};
  const config::KeyTable t{"test", "Test keys", "Intro.", keys};
  EXPECT_EQ(config::markdown(t),
            "## Test keys\n\nIntro.\n\n"
            "| key | type | unit | default | constraint | meaning |\n"
            "| --- | --- | --- | --- | --- | --- |\n"
            "| `s.x` | real | m | 0.5 | in (0, 1] (why); < `s.y` | an x |\n"
            "| `s.c` | choice | - | `\"b\"` | `\"a\"` or `\"b\"` | a \\| choice (2D only) |\n");
  EXPECT_THROW(t["s.none"], std::logic_error);
}

TEST(KeyTable, RejectKeysNamesTheFirstKeyPresent) {
  const KeySpec keys[] = {{.name = "s.x"}, {.name = "s.y"}};
  const config::KeyTable t{"test", "Test keys", "", keys};
  auto r = config::CaseReader::from_string("[s]\ny = 1\n", "t.toml");
  try {
    config::reject_keys(r, t, "is only used elsewhere");
    FAIL() << "no error";
  } catch (const config::InputError& e) {
    EXPECT_STREQ(e.what(), "t.toml: s.y: is only used elsewhere");
  }
}
