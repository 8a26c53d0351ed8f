// Checkpoint/restart (docs/dem.md section 5): a run checkpointed mid-shear and restored into a
// fresh ShearCell continues bitwise identically to the uninterrupted run (particle state, neighbour
// list, springs, walls and every measurement), and with a different thread count too (1 -> 2 and
// 2 -> 1). A damaged, truncated, extended or misplaced checkpoint is rejected with an InputError
// that says which; one of another version (the binary version 5 of tests/dem/data, an HDF5 one
// of version 7) with a message naming both versions and what to do. The file is one group per
// owner of the state, with units on every dataset.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>

#include "segmix/config/case.hpp"
#include "segmix/config/input_error.hpp"
#include "segmix/dem/checkpoint.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "segmix/io/hdf5_group.hpp"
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
  EXPECT_EQ(ma.gradient.position, mb.gradient.position);
  EXPECT_TRUE(ma.gradient.t_origin == mb.gradient.t_origin);
  EXPECT_TRUE(ma.gradient.msd_lag == mb.gradient.msd_lag);
  EXPECT_TRUE(ma.gradient.msd_end == mb.gradient.msd_end);
  EXPECT_EQ(ma.gradient.open_msd_lag, mb.gradient.open_msd_lag);
  EXPECT_TRUE(ma.gradient.band_t_origin == mb.gradient.band_t_origin);
  EXPECT_TRUE(ma.gradient.band_lag == mb.gradient.band_lag);
  EXPECT_TRUE(ma.gradient.band_end == mb.gradient.band_end);
  EXPECT_TRUE(ma.gradient.open_band_lag == mb.gradient.open_band_lag);
  const auto sa = a.summary(), sb = b.summary();
  EXPECT_EQ(sa.D_z, sb.D_z);
  EXPECT_TRUE(sa.D_y == sb.D_y || (std::isnan(sa.D_y) && std::isnan(sb.D_y)));
  EXPECT_EQ(sa.yR_final, sb.yR_final);
}

// Two cells restored from checkpoints hold the same state, bit for bit (nothing stepped yet:
// the forces of the last evaluation, which a checkpoint does not carry, are not compared).
void expect_same_state(const dem::ShearCell& a, const dem::ShearCell& b) {
  const dem::Particles &pa = a.engine().particles(), &pb = b.engine().particles();
  std::vector<const std::vector<double>*> da, db;
  std::vector<const std::vector<std::int32_t>*> ia, ib;
  pa.for_each_array([&](const std::vector<double>& v) { da.push_back(&v); },
                    [&](const std::vector<std::int32_t>& v) { ia.push_back(&v); });
  pb.for_each_array([&](const std::vector<double>& v) { db.push_back(&v); },
                    [&](const std::vector<std::int32_t>& v) { ib.push_back(&v); });
  for (std::size_t k = 0; k < da.size(); ++k) {
    if (da[k] != &pa.top_force && da[k] != &pa.bottom_force) {
      EXPECT_TRUE(*da[k] == *db[k]) << "array " << k;
    }
  }
  for (std::size_t k = 0; k < ia.size(); ++k) EXPECT_TRUE(*ia[k] == *ib[k]) << "int array " << k;
  const dem::NeighbourList &la = a.engine().neighbours(), &lb = b.engine().neighbours();
  EXPECT_TRUE(la.offset == lb.offset && la.neighbour == lb.neighbour);
  ASSERT_EQ(la.spring.size(), lb.spring.size());
  for (std::size_t k = 0; k < la.spring.size(); ++k)
    EXPECT_TRUE(la.spring[k].x == lb.spring[k].x && la.spring[k].y == lb.spring[k].y &&
                la.spring[k].z == lb.spring[k].z);
  EXPECT_EQ(a.engine().top_wall().y, b.engine().top_wall().y);
  EXPECT_EQ(a.engine().time(), b.engine().time());
  EXPECT_EQ(a.engine().steps(), b.engine().steps());
  EXPECT_EQ(a.phase(), b.phase());
  const dem::Measurements &ma = a.measurements(), &mb = b.measurements();
  EXPECT_TRUE(ma.t == mb.t && ma.msd == mb.msd && ma.c == mb.c && ma.ux == mb.ux &&
              ma.profile_mass == mb.profile_mass && ma.w_mass == mb.w_mass &&
              ma.dev_mass_y == mb.dev_mass_y);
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

// The same with rough walls (the wall grains' rows and counts are part of the state): the run
// restored into 1 and 2 threads equals the uninterrupted 1-thread run bitwise.
TEST(DemRestart, RoughWallsRestartAndThreadCountAreBitwise) {
  const auto path = std::filesystem::temp_directory_path() / "segmix_dem_restart_rough.ckpt";
  auto rough = [](int threads) {
    std::vector<std::string> ov{"dem.threads=" + std::to_string(threads),
                                "dem.wall_roughness=grains"};
    auto r1 = config::CaseReader::from_string(kTinyCell, "test", ov);
    dem::test::LoadedCell out{config::parse_case(r1), {}};
    auto r2 = config::CaseReader::from_string(kTinyCell, "test", ov);
    out.d = dem::parse_dem_params(r2);
    return out;
  };
  auto [c, d] = rough(1);
  dem::ShearCell full(c, d);
  ASSERT_GT(full.engine().wall_grains().bottom, 0u);
  while (!full.done()) full.step();

  dem::ShearCell first(c, d);
  while (first.phase() == dem::Phase::Settling) first.step();
  for (int k = 0; k < 3001; ++k) first.step();
  dem::write_checkpoint(path, first, {kTinyCell, "test", {"dem.wall_roughness=grains"}});
  for (int threads : {1, 2}) {
    auto [c2, d2] = rough(threads);
    dem::ShearCell second(c2, d2);
    dem::restore_checkpoint(path, second);
    EXPECT_EQ(second.engine().wall_grains().bottom, full.engine().wall_grains().bottom);
    EXPECT_EQ(second.engine().wall_grains().top, full.engine().wall_grains().top);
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
  {
    // the /run group of a checkpoint of a later version (the version is /run/version)
    io::H5StateFile f = io::H5StateFile::create(path);
    {
      const io::H5Group run = f.root().create_group("run");
      run.write_text("format", "segmix DEM checkpoint");
      run.write_scalar("version", std::int64_t{dem::kCheckpointVersion + 1}, "1");
    }
    f.close();
  }
  try {
    (void)dem::read_checkpoint_origin(path);
    FAIL() << "a checkpoint of another version was accepted";
  } catch (const config::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("checkpoint version " + std::to_string(dem::kCheckpointVersion + 1) +
                     " was written by another segmix"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("reads versions " + std::to_string(dem::kOldestReadableVersion) + " to " +
                     std::to_string(dem::kCheckpointVersion) + " only"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("run the case again from its file (segmix dem CASE)"), std::string::npos) << m;
  }
  std::filesystem::remove(path);
}

TEST(DemRestart, TwoThreadCheckpointRestoresIntoOneThreadBitwise) {
  // the reverse of the tests above: a checkpoint of a 2-thread run continued on 1 thread
  const auto path = std::filesystem::temp_directory_path() / "segmix_dem_two_to_one_test.ckpt";
  auto [c, d] = load(1);
  dem::ShearCell full(c, d);
  while (!full.done()) full.step();

  auto [c2, d2] = load(2);
  dem::ShearCell first(c2, d2);
  while (first.phase() == dem::Phase::Settling) first.step();
  for (int k = 0; k < 3001; ++k) first.step();
  dem::write_checkpoint(path, first, {kTinyCell, "test", {}});

  dem::ShearCell second = dem::restore_shear_cell(path, c, d);
  EXPECT_EQ(second.engine().params().threads, 1);
  while (!second.done()) second.step();
  expect_same(full, second);
  std::filesystem::remove(path);
}

namespace {

// A checkpoint of the tiny cell 10 steps into settling, and its bytes.
struct SmallCheckpoint {
  std::filesystem::path path;
  std::string bytes;
};
SmallCheckpoint small_checkpoint(const char* name) {
  const auto path = std::filesystem::temp_directory_path() / name;
  auto [c, d] = load(1);
  dem::ShearCell cell(c, d);
  for (int k = 0; k < 10; ++k) cell.step();
  dem::write_checkpoint(path, cell, {kTinyCell, "test", {}});
  std::ifstream in(path, std::ios::binary);
  return {path, std::string(std::istreambuf_iterator<char>(in), {})};
}

void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::string refusal(const std::filesystem::path& path) {
  try {
    (void)dem::read_checkpoint_origin(path);
  } catch (const config::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST(DemRestart, EveryDamagedByteIsRefused) {
  // Every byte after the three lines of the header is under its checksum, and the header's
  // own bytes are its size and checksum: a byte changed anywhere is refused (never restored
  // into a state that differs from the intact file's).
  const auto [path, bytes] = small_checkpoint("segmix_dem_flip_test.ckpt");
  auto [c, d] = load(1);
  const dem::ShearCell intact = dem::restore_shear_cell(path, c, d);
  std::size_t refused = 0, flips = 0;
  for (std::size_t at = 0; at < bytes.size(); at += 37, ++flips) {
    std::string damaged = bytes;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x5a);
    write_bytes(path, damaged);
    try {
      const dem::ShearCell cell = dem::restore_shear_cell(path, c, d);
      expect_same_state(intact, cell);
      EXPECT_EQ(dem::read_checkpoint_origin(path).text, kTinyCell) << "byte " << at;
    } catch (const config::InputError& e) {
      ++refused;
      if (at >= 64) {  // after the header's lines
        EXPECT_NE(std::string(e.what()).find(": is damaged: its contents do not match the "
                                             "checksum of its header (fnv1a64 "),
                  std::string::npos)
            << e.what();
      }
    }
  }
  EXPECT_EQ(refused, flips);
  std::filesystem::remove(path);
}

TEST(DemRestart, TruncatedExtendedAndMisplacedCheckpointsAreRefusedByName) {
  const auto [path, bytes] = small_checkpoint("segmix_dem_size_test.ckpt");
  const std::string src = path.string();
  write_bytes(path, bytes.substr(0, bytes.size() / 2));
  EXPECT_EQ(refusal(path), src + ": is truncated: it has " + std::to_string(bytes.size() / 2) +
                               " bytes of the " + std::to_string(bytes.size()) +
                               " it was written with");
  write_bytes(path, bytes.substr(0, 50));
  EXPECT_EQ(refusal(path), src + ": is truncated: it has 50 bytes, fewer than its 512-byte header");
  write_bytes(path, bytes + std::string(100, '\0'));
  EXPECT_EQ(refusal(path), src + ": has 100 bytes after the end of the " +
                               std::to_string(bytes.size()) +
                               " it was written with: the file was changed after it was written");
  const auto folder = std::filesystem::temp_directory_path() / "segmix_dem_folder_test";
  std::filesystem::create_directories(folder);
  EXPECT_EQ(refusal(folder), folder.string() + ": is a directory, not a checkpoint file");
  std::filesystem::remove(folder);
  EXPECT_EQ(refusal(folder), folder.string() + ": no such file");
  write_bytes(path, "[mixture]\nkind = \"size\"\n");
  EXPECT_EQ(refusal(path), src + ": is not an HDF5 file");
  // a results file given for a checkpoint
  {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(f);
  }
  EXPECT_EQ(refusal(path), src + ": is an HDF5 file without a segmix header");
  std::filesystem::remove(path);
}

TEST(DemRestart, BinaryVersion5IsRefusedSayingWhatToDo) {
  // tests/dem/data/tiny_v5.ckpt: written by segmix 62600ed, the last binary format (README.md
  // there)
  const std::filesystem::path v5 =
      std::filesystem::path(SEGMIX_SOURCE_DIR) / "tests/dem/data/tiny_v5.ckpt";
  ASSERT_TRUE(std::filesystem::exists(v5));
  EXPECT_EQ(refusal(v5), v5.string() +
                             ": checkpoint version 5 was written by another segmix (a binary "
                             "checkpoint); this build reads versions 6 to 8 only: finish the run "
                             "with the segmix that wrote it, or run the case again from its "
                             "file (segmix dem CASE) with this one");
  auto [c, d] = load(1);
  dem::ShearCell cell(c, d);
  EXPECT_THROW(dem::restore_checkpoint(v5, cell), config::InputError);
}

// tests/dem/data/tiny_v6.ckpt (README.md there): a checkpoint of version 6, before the MSD_y
// windows, of the tiny cell sheared 0.005 s. It is read: y_origin = y, no window open or closed,
// the samples per lag the cell's own; continuing it, the first window opens at the first sample
// after the restart, and the state it continues from is one a version-7 checkpoint carries
// exactly (written and read back, the two cells step on bit for bit).
TEST(DemRestart, Version6CheckpointContinuesWithFreshMsdYWindows) {
  const std::filesystem::path v6 =
      std::filesystem::path(SEGMIX_SOURCE_DIR) / "tests/dem/data/tiny_v6.ckpt";
  const dem::CaseOrigin origin = dem::read_checkpoint_origin(v6);
  auto loaded = dem::load_dem_case(origin.text, origin.source, {{"run.t_end=0.05"}});
  loaded.dem.msd_y_lag_strain = 0.05;  // 2 samples of 0.005 s at gdot 5 1/s
  dem::ShearCell cell = dem::restore_shear_cell(v6, loaded.shared, loaded.dem);
  const auto& p = cell.engine().particles();
  const auto& w = cell.measurements().gradient;
  ASSERT_EQ(p.size(), 74u);
  EXPECT_TRUE(p.y_origin == p.y);
  EXPECT_EQ(w.position, 0);
  EXPECT_EQ(w.lag_samples, 2);
  EXPECT_TRUE(w.t_origin.empty());
  const double t_restart = cell.sheared_time();
  EXPECT_NEAR(t_restart, 0.005, 1e-12);

  const auto copy = std::filesystem::temp_directory_path() / "segmix_dem_v6_to_v7.ckpt";
  dem::write_checkpoint(copy, cell, origin);
  dem::ShearCell again = dem::restore_shear_cell(copy, loaded.shared, loaded.dem);
  while (!cell.done()) cell.advance(1 << 20);
  while (!again.done()) again.advance(1 << 20);
  expect_same(cell, again);
  ASSERT_GE(w.t_origin.size(), 2u);  // samples at 0.01 .. 0.05: windows from 0.01 and 0.03
  EXPECT_NEAR(w.t_origin[0], t_restart + 0.005, 1e-12);
  EXPECT_NEAR(w.t_end[0], t_restart + 0.025, 1e-12);
  EXPECT_EQ(cell.summary().D_y_windows, 1u);  // the fit window ends at dem.fit_end = 0.03 s
  std::filesystem::remove(copy);
}

TEST(DemRestart, CheckpointIsOneGroupPerOwnerWithUnitsOnEveryDataset) {
  const auto [path, bytes] = small_checkpoint("segmix_dem_layout_test.ckpt");
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  struct Seen {
    std::vector<std::string> groups, without_units;
    std::size_t datasets = 0;
  } seen;
  H5Lvisit(
      f, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t root, const char* name, const H5L_info_t*, void* data) -> herr_t {
        auto& s = *static_cast<Seen*>(data);
        const std::string n = name;
        const hid_t obj = H5Oopen(root, name, H5P_DEFAULT);
        if (H5Iget_type(obj) == H5I_GROUP) s.groups.push_back(n);
        if (H5Iget_type(obj) == H5I_DATASET) {
          ++s.datasets;
          const hid_t type = H5Dget_type(obj);
          if (H5Tget_class(type) != H5T_STRING && H5Aexists(obj, "units") <= 0)
            s.without_units.push_back(n);
          H5Tclose(type);
        }
        H5Oclose(obj);
        return 0;
      },
      &seen);
  H5Fclose(f);
  EXPECT_EQ(seen.groups,
            (std::vector<std::string>{"engine", "measurements", "neighbours", "particles", "run",
                                      "shear_cell", "stabiliser", "top_wall"}));
  EXPECT_GT(seen.datasets, 60u);
  EXPECT_TRUE(seen.without_units.empty()) << seen.without_units.front();
  std::filesystem::remove(path);
}
