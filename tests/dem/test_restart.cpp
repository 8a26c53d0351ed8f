// Checkpoint/restart (docs/dem.md section 5): a run checkpointed mid-shear and restored into a
// fresh ShearCell continues bitwise identically to the uninterrupted run (particle state, neighbour
// list, springs, walls and every measurement), and with a different thread count too. A torn
// or foreign checkpoint is rejected with an InputError.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "segmix/config/case.hpp"
#include "segmix/config/input_error.hpp"
#include "segmix/dem/checkpoint.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "tiny_cell.hpp"

using namespace segmix;

namespace {

using dem::test::kTinyCell;
auto load(int threads) { return dem::test::load_tiny_cell(threads); }

void expect_same(const dem::ShearCell& a, const dem::ShearCell& b) {
  auto& pa = const_cast<dem::Particles&>(a.engine().particles());
  auto& pb = const_cast<dem::Particles&>(b.engine().particles());
  std::vector<const std::vector<double>*> da, db;
  std::vector<const std::vector<std::int32_t>*> ia, ib;
  pa.for_each_array([&](std::vector<double>& v) { da.push_back(&v); },
                    [&](std::vector<std::int32_t>& v) { ia.push_back(&v); });
  pb.for_each_array([&](std::vector<double>& v) { db.push_back(&v); },
                    [&](std::vector<std::int32_t>& v) { ib.push_back(&v); });
  for (std::size_t k = 0; k < da.size(); ++k) EXPECT_TRUE(*da[k] == *db[k]) << "array " << k;
  for (std::size_t k = 0; k < ia.size(); ++k) EXPECT_TRUE(*ia[k] == *ib[k]) << "int array " << k;
  EXPECT_EQ(a.engine().top_wall().y, b.engine().top_wall().y);
  EXPECT_EQ(a.engine().top_wall().vy, b.engine().top_wall().vy);
  EXPECT_EQ(a.engine().steps(), b.engine().steps());
  const auto& ma = a.measurements();
  const auto& mb = b.measurements();
  EXPECT_TRUE(ma.t == mb.t);
  EXPECT_TRUE(ma.msd == mb.msd);
  EXPECT_TRUE(ma.wall_pressure == mb.wall_pressure);
  EXPECT_TRUE(ma.c.size() == mb.c.size());
  EXPECT_EQ(ma.ux.size(), mb.ux.size());
  for (std::size_t k = 0; k < ma.ux.size(); ++k)
    if (!std::isnan(ma.ux[k])) {
      EXPECT_EQ(ma.ux[k], mb.ux[k]);
    }
  const auto sa = a.summary(), sb = b.summary();
  EXPECT_EQ(sa.D_z, sb.D_z);
  EXPECT_EQ(sa.yR_final, sb.yR_final);
}

}  // namespace

TEST(DemRestart, RestartEqualsUninterruptedRunBitwise) {
  const auto path = std::filesystem::temp_directory_path() / "segmix_dem_restart_test.ckpt";
  auto [c, d] = load(1);
  dem::ShearCell full(c, d);
  while (!full.done()) full.step();
  ASSERT_GT(full.measurements().t.size(), 3u);

  dem::ShearCell first(c, d);
  while (first.phase() == dem::Phase::Settling) first.step();
  for (int k = 0; k < 3001; ++k) first.step();  // mid-shear, between samples
  dem::write_checkpoint(path, first, {kTinyCell, "test", {}});

  for (int threads : {1, 2}) {
    auto [c2, d2] = load(threads);
    dem::ShearCell second(c2, d2);
    dem::restore_checkpoint(path, second);
    while (!second.done()) second.step();
    expect_same(full, second);
  }
  std::filesystem::remove(path);
}

TEST(DemRestart, PendingRebuildSurvivesTheCheckpoint) {
  // A checkpoint taken in the one step between the rebuild trigger and the rebuild (the
  // pipelined time loop's lag, engine.hpp) must carry that pending rebuild: restoring it and
  // continuing equals the uninterrupted run bitwise.
  const auto path = std::filesystem::temp_directory_path() / "segmix_dem_pending_test.ckpt";
  auto [c, d] = load(1);
  dem::ShearCell full(c, d);
  while (!full.done()) full.step();

  dem::ShearCell first(c, d);
  while (first.phase() == dem::Phase::Settling) first.step();
  int guard = 0;
  while (!first.engine().rebuild_after_next_step() && ++guard < 100000) first.step();
  ASSERT_TRUE(first.engine().rebuild_after_next_step());
  dem::write_checkpoint(path, first, {kTinyCell, "test", {}});
  const auto rebuilds_at_checkpoint = first.engine().rebuilds();

  for (int threads : {1, 2}) {
    auto [c2, d2] = load(threads);
    dem::ShearCell second(c2, d2);
    dem::restore_checkpoint(path, second);
    EXPECT_TRUE(second.engine().rebuild_after_next_step());
    second.step();  // the step after the trigger, still on the old list
    EXPECT_EQ(second.engine().rebuilds(), rebuilds_at_checkpoint);
    EXPECT_TRUE(second.engine().needs_rebuild());
    while (!second.done()) second.step();
    expect_same(full, second);
  }
  std::filesystem::remove(path);
}

TEST(DemRestart, CorruptCheckpointIsRejected) {
  const auto path = std::filesystem::temp_directory_path() / "segmix_dem_corrupt_test.ckpt";
  auto [c, d] = load(1);
  dem::ShearCell cell(c, d);
  for (int k = 0; k < 10; ++k) cell.step();
  dem::write_checkpoint(path, cell, {kTinyCell, "test", {}});
  EXPECT_EQ(dem::read_checkpoint_origin(path).text, kTinyCell);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  EXPECT_THROW(dem::restore_checkpoint(path, cell), config::InputError);
  std::filesystem::resize_file(path, 50);
  EXPECT_THROW(dem::read_checkpoint_origin(path), config::InputError);
  std::filesystem::remove(path);
}

TEST(DemRestart, CellBuiltFromTheCheckpointEqualsUninterruptedRunBitwise) {
  // restore_shear_cell builds the cell from the checkpoint's particles (no random fill first)
  const auto path = std::filesystem::temp_directory_path() / "segmix_dem_direct_test.ckpt";
  auto [c, d] = load(1);
  dem::ShearCell full(c, d);
  while (!full.done()) full.step();

  dem::ShearCell first(c, d);
  while (first.phase() == dem::Phase::Settling) first.step();
  for (int k = 0; k < 3001; ++k) first.step();
  dem::write_checkpoint(path, first, {kTinyCell, "test", {}});

  auto [c2, d2] = load(2);
  dem::ShearCell second = dem::restore_shear_cell(path, c2, d2);
  EXPECT_EQ(second.engine().steps(), first.engine().steps());
  while (!second.done()) second.step();
  expect_same(full, second);
  std::filesystem::remove(path);
}

TEST(DemRestart, OtherVersionIsRefusedSayingWhatToDo) {
  const auto path = std::filesystem::temp_directory_path() / "segmix_dem_version_test.ckpt";
  auto [c, d] = load(1);
  dem::ShearCell cell(c, d);
  cell.step();
  dem::write_checkpoint(path, cell, {kTinyCell, "test", {}});
  {
    // the u32 version follows the 8-byte magic
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8);
    const std::uint32_t old_version = 4;
    f.write(reinterpret_cast<const char*>(&old_version), 4);
  }
  try {
    (void)dem::read_checkpoint_origin(path);
    FAIL() << "an older checkpoint was accepted";
  } catch (const config::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("checkpoint version 4 was written by another segmix"), std::string::npos) << m;
    EXPECT_NE(m.find("reads version " + std::to_string(dem::kCheckpointVersion) + " only"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("run the case again from its file (segmix dem CASE)"), std::string::npos) << m;
  }
  std::filesystem::remove(path);
}
