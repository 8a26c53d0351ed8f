// The DEM case (dem/params.hpp): read once, shared sections and [dem] from one reader, with the
// DEM table's defaults; the resolved case holds both parts, resolved_dem the [dem] part alone;
// a key that is neither shared nor the DEM's is an error.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../support/key_tables.hpp"
#include "segmix/config/case.hpp"
#include "segmix/dem/params.hpp"

using namespace segmix;

TEST(DemParams, OneReaderResolvesTheSharedAndTheDemTable) {
  const auto loaded = dem::load_dem_case(config::default_case_toml(), "test",
                                         std::vector<std::string>{"dem.seed=5"});
  const auto resolved = nlohmann::json::parse(loaded.shared.resolved_json);
  test_support::expect_resolved_keys_declared(resolved, {&config::shared_keys(), &dem::dem_keys()});
  auto without_seed = resolved;
  without_seed["dem"]["seed"] = dem::dem_keys()["dem.seed"].int_default;
  test_support::expect_table_matches_resolved(dem::dem_keys(), without_seed);
  EXPECT_EQ(resolved["dem"]["seed"], 5);
  EXPECT_EQ(loaded.dem.seed, 5u);
  EXPECT_EQ(loaded.dem.law.restitution, dem::DemParams{}.law.restitution);
  EXPECT_NE(loaded.resolved_dem.find("[dem]"), std::string::npos);
  EXPECT_NE(loaded.resolved_dem.find("seed = 5"), std::string::npos);
  EXPECT_EQ(loaded.resolved_dem.find("[mixture]"), std::string::npos);
}

TEST(DemParams, UnknownKeysAndBadValuesNameTheKey) {
  auto message = [](std::string set) {
    try {
      dem::load_dem_case(config::default_case_toml(), "test", std::vector<std::string>{set});
    } catch (const config::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("dem.bogus=1"), "test: dem.bogus (from --set): unknown key");
  EXPECT_EQ(message("velocity.kind=none"), "test: velocity.kind (from --set): unknown key");
  EXPECT_EQ(message("dem.skin=2"),
            "test: dem.skin (from --set): must lie in (0, 1], got 2 (units of d_bar)");
  EXPECT_EQ(message("dem.threads=-1"),
            "test: dem.threads (from --set): must lie in [0, 1024], got -1 (0 = all cores)");
  EXPECT_EQ(message("dem.fit_end=0.05"),
            "test: dem.fit_end (from --set): must exceed dem.fit_start");
  EXPECT_EQ(message("dem.wall_roughness=sandpaper"),
            "test: dem.wall_roughness (from --set): \"sandpaper\" is not one of \"flat\" or "
            "\"grains\"");
  EXPECT_EQ(message("dem.wall_grain_coverage=0.6"),
            "test: dem.wall_grain_coverage (from --set): must lie in (0, 0.5], got 0.6 (random "
            "sequential placement jams at 0.547)");
}

// Wall grains share the neighbour grid: grains too large for the box are refused as such.
TEST(DemParams, WallGrainsTooLargeForTheBoxNameTheirDiameter) {
  try {
    dem::load_dem_case(
        config::default_case_toml(), "test",
        std::vector<std::string>{"dem.wall_roughness=grains", "dem.wall_grain_diameter=0.02"});
    FAIL() << "no error";
  } catch (const config::InputError& e) {
    // 3 (0.02 + 0.1 d_bar) with the default case's d_bar = 3 mm
    EXPECT_EQ(std::string(e.what()),
              "test: flow.length: must be at least 3 (d_max + skin) = 0.06090000000000001 m for "
              "the DEM (d_max: the wall grains' diameter)");
  }
}
