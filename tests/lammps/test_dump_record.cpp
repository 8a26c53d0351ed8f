// LAMMPS / LIGGGHTS dumps into `segmix compare` (compare/source_record.hpp, docs/scale.md
// "Bringing the results back").
//
//  1. segmix's own shear-cell run written as dumps at every sample (the 219-particle cell,
//     0.2 s of shear, samples every 0.01 s, windows of 0.05 s): the record measured from the
//     frames is the record of the run's HDF5 file: t, yR(t), wall_y, MSD_z, the profiles c, u_x
//     and phi of every window, D_z, C_D, h, phi and rho_B, to 1e-12 (relative for MSD_z and
//     D_z: the sums run over the grains in another order). The same frames as one file per
//     frame (read in natural order of their names) give the same record bit for bit; without
//     image flags (crossings tracked from the jumps) MSD_z is unchanged; without the wall
//     series the height from the grains is the wall's to 2 % of d_S; frames only once per
//     window give the HDF5 run's windows.
//  2. An exported run of the same cell in LAMMPS (one frame every 0.01 s) through
//     `segmix compare --json -o`: yR(t), the first window's c(y), h, phi, rho_B, D_z and C_D are
//     those tests/lammps/dump_reference.py computes from the run's files alone (1e-10).
//  3. Bad dumps: exit 2, the exact message naming file and line, nothing written.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "../cli/cli_support.hpp"
#include "../support/h5_read.hpp"
#include "segmix/compare/source_record.hpp"
#include "segmix/config/case_reader.hpp"
#include "segmix/dem/export_lammps.hpp"
#include "segmix/dem/measurements.hpp"
#include "segmix/dem/output.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "segmix/io/dump_reader.hpp"
#include "small_cell.hpp"

using namespace segmix;
using namespace segmix::test_support;
namespace fs = std::filesystem;

namespace {

const std::string kLmp = SEGMIX_LMP;

// The LAMMPS tests' cell, its two types (1 small, 2 large) mapped for the dumps written here.
const std::string kCell = std::string(kSmallCell) + "type_map = \"1=0,2=1\"\n";

/// How the test writes a frame: with image flags or not, and in which column layout.
enum class Layout { LammpsWithImages, LiggghtsWithoutImages };

void write_frame(std::ostream& out, std::int64_t step, const dem::ShearCell& cell, Layout layout) {
  const dem::Particles& p = cell.engine().particles();
  const auto& e = cell.engine().params();
  out.precision(17);
  out << "ITEM: TIMESTEP\n"
      << step << "\nITEM: NUMBER OF ATOMS\n"
      << p.size() << "\nITEM: BOX BOUNDS pp ff pp\n0 " << e.length << "\n0 0.05\n0 " << e.width
      << "\n";
  if (layout == Layout::LammpsWithImages) {
    out << "ITEM: ATOMS id type radius x y z vx vy vz ix iy iz\n";
    for (std::size_t i = 0; i < p.size(); ++i)  // in the cell's (sorted) order, not by id
      out << p.id[i] + 1 << ' ' << p.species[i] + 1 << ' ' << p.radius[i] << ' ' << p.x[i] << ' '
          << p.y[i] << ' ' << p.z[i] << ' ' << p.vx[i] << ' ' << p.vy[i] << ' ' << p.vz[i] << ' '
          << p.image_x[i] << " 0 " << p.image_z[i] << '\n';
  } else {
    out << "ITEM: ATOMS id type x y z vx vy vz diameter\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      out << p.id[i] + 1 << ' ' << p.species[i] + 1 << ' ' << p.x[i] << ' ' << p.y[i] << ' '
          << p.z[i] << ' ' << p.vx[i] << ' ' << p.vy[i] << ' ' << p.vz[i] << ' '
          << 2.0 * p.radius[i] << '\n';
  }
}

void expect_rows_near(const std::vector<double>& a, const std::vector<double>& b, double tol,
                      const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::isnan(a[k]) || std::isnan(b[k])) {
      EXPECT_EQ(std::isnan(a[k]), std::isnan(b[k])) << what << " [" << k << "]";
      continue;
    }
    EXPECT_NEAR(a[k], b[k], tol) << what << " [" << k << "]";
  }
}

#define REQUIRE_LMP()                                                                 \
  if (kLmp.empty())                                                                   \
  GTEST_SKIP() << "lmp (Debian package lammps) is not installed: the LAMMPS runs of " \
                  "this test cannot be made"

}  // namespace

TEST(DumpRecord, SegmixRunWrittenAsDumpsGivesTheRecordOfItsHdf5File) {
  const fs::path dir = scratch_dir();
  for (const char* sub : {"one", "frames", "plain", "sparse"}) fs::create_directories(dir / sub);
  const dem::DemCase dc = dem::load_dem_case(kCell, "cell.toml", {});
  const std::string& toml = dc.shared.resolved_toml;

  // segmix's run, a frame written at every sample
  dem::ShearCell cell(dc.shared, dc.dem);
  std::ofstream one(dir / "one/dump.shear"), plain(dir / "plain/dump.shear"),
      sparse(dir / "sparse/dump.shear"), series(dir / "one/series.txt");
  series.precision(17);
  series << "# step t wall_y wall_pressure\n";
  std::size_t written = 0;
  const std::int64_t per_window = dem::schedule_of(dc.shared, dc.dem).output_every;
  while (!cell.done()) {
    cell.advance(1 << 20);
    const auto& m = cell.measurements();
    if (m.t.size() == written) continue;
    ASSERT_EQ(m.t.size(), written + 1);  // advance() stops at every sample
    const std::int64_t step = cell.engine().steps() - cell.shear_start_step();
    write_frame(one, step, cell, Layout::LammpsWithImages);
    write_frame(plain, step, cell, Layout::LiggghtsWithoutImages);
    if (step % per_window == 0) write_frame(sparse, step, cell, Layout::LammpsWithImages);
    std::ofstream frame(dir / "frames" / ("dump." + std::to_string(step)));
    write_frame(frame, step, cell, Layout::LammpsWithImages);
    series << step << ' ' << m.t.back() << ' ' << m.wall_y.back() << ' ' << m.wall_pressure.back()
           << '\n';
    ++written;
  }
  for (auto* f : {&one, &plain, &sparse, &series}) f->close();
  fs::copy_file(dir / "one/series.txt", dir / "frames/series.txt");
  fs::copy_file(dir / "one/series.txt", dir / "sparse/series.txt");
  dem::RunInfo info;
  info.resolved_case = toml;
  dem::write_results_h5(dir / "run.h5", cell, cell.summary(), info);

  const auto h5 = compare::read_dem_runs(std::vector<std::string>{(dir / "run.h5").string()}, toml,
                                         "cell.toml");
  const auto dumps = compare::read_dem_runs(
      std::vector<std::string>{(dir / "one/dump.shear").string()}, toml, "cell.toml");
  ASSERT_EQ(h5.size(), 1u);
  ASSERT_EQ(dumps.size(), 1u);
  const compare::DemRecord &a = h5[0], &b = dumps[0];
  ASSERT_EQ(b.t.size(), 21u);  // every 0.01 s of 0.2 s, and t = 0
  expect_rows_near(b.t, a.t, 1e-12, "t");
  expect_rows_near(b.yR, a.yR, 1e-12, "yR");
  expect_rows_near(b.wall_y, a.wall_y, 0.0, "wall_y");
  for (std::size_t k = 1; k < a.t.size(); ++k)
    EXPECT_NEAR(b.msd_z[k] / a.msd_z[k], 1.0, 1e-12) << "msd_z [" << k << "]";
  ASSERT_EQ(b.rows(), 4u);
  expect_rows_near(b.profile_t, a.profile_t, 1e-12, "profile_t");
  expect_rows_near(b.profile_y, a.profile_y, 1e-15, "profile_y");
  expect_rows_near(b.c, a.c, 1e-12, "c");
  expect_rows_near(b.ux, a.ux, 1e-12, "u_x");
  expect_rows_near(b.phi_y, a.phi_y, 1e-12, "phi_y");
  EXPECT_EQ(b.bin_width, a.bin_width);
  EXPECT_NEAR(b.D_z / a.D_z, 1.0, 1e-12);
  EXPECT_NEAR(b.C_D / a.C_D, 1.0, 1e-12);
  EXPECT_NEAR(b.height / a.height, 1.0, 1e-12);
  EXPECT_NEAR(b.phi / a.phi, 1.0, 1e-12);
  EXPECT_NEAR(b.rho_B / a.rho_B, 1.0, 1e-12);
  EXPECT_NEAR(b.wall_pressure / a.wall_pressure, 1.0, 1e-12);

  // one file per frame, given as a pattern: the same record, bit for bit
  const auto frames = compare::read_dem_runs(
      std::vector<std::string>{(dir / "frames/dump.*").string()}, toml, "cell.toml");
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].t, b.t);
  EXPECT_EQ(frames[0].yR, b.yR);
  EXPECT_EQ(frames[0].msd_z, b.msd_z);
  EXPECT_EQ(frames[0].D_z, b.D_z);
  EXPECT_EQ(frames[0].source, (dir / "frames/dump.0").string() + " .. " +
                                  (dir / "frames/dump.16000").string() + " (21 files)");

  // no image flags, diameters, another column order, no wall series
  const auto plain_runs = compare::read_dem_runs(
      std::vector<std::string>{(dir / "plain/dump.shear").string()}, toml, "cell.toml");
  const compare::DemRecord& p = plain_runs[0];
  for (std::size_t k = 1; k < a.t.size(); ++k)
    EXPECT_NEAR(p.msd_z[k] / a.msd_z[k], 1.0, 1e-12) << "msd_z [" << k << "]";
  EXPECT_NEAR(p.D_z / a.D_z, 1.0, 1e-12);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.t.size(); ++k)
    worst = std::max(worst, std::fabs(p.wall_y[k] - a.wall_y[k]));
  std::printf("height from the grains - wall height: at most %.3g d_S; means %.4g m, %.4g m\n",
              worst / 0.002, p.height, a.height);
  EXPECT_LT(worst, 0.02 * 0.002);
  EXPECT_NEAR(p.height, a.height, 0.02 * 0.002);
  expect_rows_near(p.c, a.c, 1e-12, "c (no images)");

  // a frame per window only: the windows of the HDF5 run, the last frame of each in it
  const auto sparse_runs = compare::read_dem_runs(
      std::vector<std::string>{(dir / "sparse/dump.shear").string()}, toml, "cell.toml");
  const compare::DemRecord& s = sparse_runs[0];
  ASSERT_EQ(s.t.size(), 5u);
  expect_rows_near(s.profile_t, a.profile_t, 1e-12, "profile_t (sparse)");
  for (std::size_t k = 0; k < s.t.size(); ++k)
    EXPECT_NEAR(s.yR[k], a.yR[5 * k], 1e-12) << "yR (sparse) [" << k << "]";
}

TEST(DumpRecord, LammpsRunThroughCompareMatchesAReferenceComputedFromItsFiles) {
  REQUIRE_LMP();
  const fs::path dir = scratch_dir();
  write_file(dir / "cell.toml", kCell);
  // a frame every sample, so that D_z's three sub-windows hold frames
  auto r =
      run_segmix("dem export --engine lammps cell.toml run --set run.output_interval=0.01", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string lmp = "cd '" + (dir / "run").string() + "' && OMP_NUM_THREADS=1 '" + kLmp +
                          "' -in " + dem::kLammpsInputName + " -log log.lammps > lmp.out 2>&1";
  ASSERT_EQ(std::system(lmp.c_str()), 0) << slurp(dir / "run/lmp.out");
  // the plateau window is given: 0.2 s of a mixed bed does not relax to one
  r = run_segmix("compare cell.toml --dem run/dump.shear --window 0:0.2 --json -o cmp.h5", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const std::string ref_cmd = "/usr/bin/python3 '" SEGMIX_SOURCE_DIR
                              "/tests/lammps/dump_reference.py' '" +
                              (dir / "run").string() + "' > '" + (dir / "ref.json").string() + "'";
  ASSERT_EQ(std::system(ref_cmd.c_str()), 0);
  const auto ref = nlohmann::json::parse(slurp(dir / "ref.json"));

  EXPECT_EQ(j["dem_runs"][0].get<std::string>(), "run/dump.shear");
  const auto& dem = j["dem"];
  std::printf("LAMMPS run: h = %.6g m, phi = %.5f, D_z = %.4g m^2/s, C_D = %.4f\n",
              dem["height"].get<double>(), dem["phi"].get<double>(), dem["D_z"].get<double>(),
              dem["C_D"].get<double>());
  for (const char* key : {"height", "phi", "rho_B", "D_z", "C_D"})
    EXPECT_NEAR(dem[key].get<double>() / ref[key].get<double>(), 1.0, 1e-10) << key;
  const auto t = h5_doubles(dir / "cmp.h5", "/series/t");
  const auto yR = h5_doubles(dir / "cmp.h5", "/series/yR");
  ASSERT_EQ(t.size(), 21u);
  ASSERT_EQ(ref["t"].size(), t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_NEAR(t[k], ref["t"][k].get<double>(), 1e-12) << k;
    EXPECT_NEAR(yR[k], ref["yR"][k].get<double>(), 1e-10) << k;
  }
  const auto c0 = h5_doubles(dir / "cmp.h5", "/compare/dem_c_initial");
  ASSERT_EQ(ref["c"][0].size(), c0.size());
  for (std::size_t b = 0; b < c0.size(); ++b) {
    if (ref["c"][0][b].is_null()) {
      // a bin no grain reached: c holds the empty-bin value (docs/output.md), not a NaN
      EXPECT_EQ(c0[b], segmix::dem::kEmptyBin) << b;
      continue;
    }
    EXPECT_NEAR(c0[b], ref["c"][0][b].get<double>(), 1e-10) << b;
  }
}

TEST(DumpRecord, BadDumpsAreExitTwoWithFileAndLineAndNothingWritten) {
  const fs::path dir = scratch_dir();
  write_file(dir / "cell.toml", kCell);
  const std::string head =
      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS pp ff pp\n0 0.015\n0 0.05\n"
      "0 0.015\n";
  const std::string atoms = "ITEM: ATOMS id type radius x y z vx vy vz\n";
  const std::string a1 = "1 1 0.001 0.001 0.001 0.001 0 0 0\n", a2 = "2 2 0.002 0.005 0.003 "
                                                                     "0.005 0 0 0\n";
  write_file(dir / "truncated.dump", head + atoms + a1 + a2);
  write_file(dir / "columns.dump", head + "ITEM: ATOMS id type x y z vx vy vz\n");
  write_file(dir / "unmapped.dump", head + atoms + a1 + "3 3 0.001 0.004 0.004 0.004 0 0 0\n");
  const std::string frame2 =
      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp ff pp\n0 0.015\n0 0.05\n"
      "0 0.015\n" +
      atoms + a1 + a2;
  write_file(dir / "order.dump", frame2 + frame2);
  struct Bad {
    std::string args, message;
  };
  const std::vector<Bad> bad{
      {"--dem truncated.dump",
       "truncated.dump:12: truncated frame: 3 atoms announced at step 0, the file ends after 2"},
      {"--dem columns.dump",
       "columns.dump:9: unknown column layout \"id type x y z vx vy vz\": missing radius or "
       "diameter (needs id, type, radius or diameter, x y z or xu yu zu, vx vy vz; ix iy iz "
       "optional)"},
      {"--dem unmapped.dump", "unmapped.dump:11: atom type 3 is not in the type map (1=0,2=1)"},
      {"--dem order.dump",
       "order.dump:12: step 0 does not follow step 0 of the frame before: the frames of a run "
       "must be in time order (several files are read in natural order of their names)"},
      {"--dem cell.toml",
       "cell.toml:2: --dem: neither a segmix DEM run (HDF5) nor a LAMMPS/LIGGGHTS dump (text "
       "whose first line is \"ITEM: TIMESTEP\")"},
      {"--dem 'nothing.*'", "nothing.*: --dem: the pattern matches no file"},
      {"--set dem.type_map='\"\"' --dem truncated.dump",
       "cell.toml: dem.type_map: is empty: reading dumps needs the species of their atom types "
       "(TYPE=SPECIES,...; the export's segmix_export.json lists it as type_map)"},
  };
  for (const auto& b : bad) {
    const auto r = run_segmix("compare cell.toml " + b.args + " -o out.h5", dir);
    EXPECT_EQ(r.status, 2) << b.args;
    EXPECT_EQ(r.err, "segmix: error: " + b.message + "\n") << b.args;
    EXPECT_FALSE(fs::exists(dir / "out.h5")) << b.args;
  }
}
