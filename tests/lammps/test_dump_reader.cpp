// The LAMMPS / LIGGGHTS text readers (include/segmix/io/dump_reader.hpp) on samples written
// here: a LIGGGHTS-layout dump (its usual column order, radius last, forces and spins that the
// reader ignores), series in the `fix print` and `fix ave/time` forms, the type map's text
// form and the dem.type_map case key, and every malformed input with its exact message
// (file:line: reason).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>
#include <functional>

#include "segmix/config/case_reader.hpp"
#include "segmix/config/input_error.hpp"
#include "segmix/dem/params.hpp"
#include "segmix/io/dump_reader.hpp"

using namespace segmix;
namespace fs = std::filesystem;

namespace {

fs::path write_sample(const std::string& name, const std::string& text) {
  const fs::path p =
      fs::temp_directory_path() / ("segmix_dump_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

const char* kLiggghtsDump =
    "ITEM: TIMESTEP\n"
    "1000\n"
    "ITEM: NUMBER OF ATOMS\n"
    "3\n"
    "ITEM: BOX BOUNDS pp ff pp\n"
    "0 0.035\n"
    "-0.003 0.04\n"
    "0 0.035\n"
    "ITEM: ATOMS id type x y z ix iy iz vx vy vz fx fy fz omegax omegay omegaz radius \n"
    "1 1 0.001 0.002 0.003 0 0 -1 0.1 0.2 0.3 0 0 0 1 2 3 0.0010 \n"
    "2 2 0.011 0.012 0.013 1 0 0 -0.1 -0.2 -0.3 0 0 0 1 2 3 0.0020 \n"
    "3 1 0.021 0.022 0.023 0 0 2 1e-3 2e-3 3e-3 0 0 0 1 2 3 0.0011 \n"
    "ITEM: TIMESTEP\n"
    "2000\n"
    "ITEM: NUMBER OF ATOMS\n"
    "1\n"
    "ITEM: BOX BOUNDS pp ff pp\n"
    "0 0.035\n"
    "-0.003 0.04\n"
    "0 0.035\n"
    "ITEM: ATOMS id type x y z ix iy iz vx vy vz fx fy fz omegax omegay omegaz radius \n"
    "2 2 0.5e-2 0.012 0.013 1 0 0 -0.1 -0.2 -0.3 0 0 0 1 2 3 0.0020 \n";

io::TypeMap two_species() { return io::TypeMap::parse("1=0,2=1", "test"); }

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const config::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string read_all(const fs::path& p, const io::TypeMap& m = two_species()) {
  return message_of([&] {
    io::DumpReader r(p, m);
    io::DemFrame f;
    while (r.next(f)) {
    }
  });
}

const char* kLammpsHead =
    "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp ff pp\n0 1\n0 1\n0 1\n";

}  // namespace

TEST(DumpReader, ReadsALiggghtsLayoutDumpWithImageFlagsAndTypeMap) {
  const fs::path p = write_sample("liggghts.dump", kLiggghtsDump);
  io::DumpReader r(p, two_species());
  io::DemFrame f;
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(f.step, 1000);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_DOUBLE_EQ(f.box[2], -0.003);
  EXPECT_DOUBLE_EQ(f.box[3], 0.04);
  EXPECT_EQ(f.id[1], 2);
  EXPECT_EQ(f.species[0], 0);
  EXPECT_EQ(f.species[1], 1);
  EXPECT_DOUBLE_EQ(f.radius[1], 0.002);
  EXPECT_DOUBLE_EQ(f.x[1], 0.011);
  EXPECT_DOUBLE_EQ(f.y[1], 0.012);
  EXPECT_DOUBLE_EQ(f.z[1], 0.013);
  EXPECT_DOUBLE_EQ(f.vx[1], -0.1);
  EXPECT_DOUBLE_EQ(f.vz[2], 3e-3);
  ASSERT_TRUE(f.has_images());
  EXPECT_EQ(f.iz[0], -1);
  EXPECT_EQ(f.ix[1], 1);
  EXPECT_EQ(f.iz[2], 2);
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(f.step, 2000);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_DOUBLE_EQ(f.x[0], 0.005);
  EXPECT_FALSE(r.next(f));
}

TEST(DumpReader, DiameterColumnAndNoImageFlagsAsLammpsMayWrite) {
  const fs::path p =
      write_sample("lammps_diameter.dump",
                   std::string(kLammpsHead) +
                       "ITEM: ATOMS id type diameter xu yu zu vx vy vz\n7 2 0.004 1 2 3 4 5 6\n"
                       "8 1 0.002 0.1 0.2 0.3 0 0 0\n");
  io::DumpSource src({p}, two_species(), std::nullopt, std::nullopt, 1e-5);
  io::DemFrame f;
  ASSERT_TRUE(src.next(f));
  EXPECT_DOUBLE_EQ(f.radius[0], 0.002);
  EXPECT_DOUBLE_EQ(f.x[0], 1.0);
  EXPECT_FALSE(f.has_images());
  EXPECT_EQ(f.species[0], 1);
  EXPECT_DOUBLE_EQ(f.time, 0.0);
  EXPECT_FALSE(src.next(f));
  EXPECT_TRUE(src.series().empty());
}

TEST(DumpReader, MalformedDumpsGiveTheFileLineAndReason) {
  const std::string atoms = "ITEM: ATOMS id type radius x y z vx vy vz\n";
  const fs::path truncated =
      write_sample("truncated.dump", std::string(kLammpsHead) + atoms + "1 1 0.001 0 0 0 0 0 0\n");
  EXPECT_EQ(read_all(truncated),
            truncated.string() +
                ":11: truncated frame: 2 atoms announced at step 0, the file ends after 1");

  const fs::path layout = write_sample(
      "layout.dump", std::string(kLammpsHead) + "ITEM: ATOMS id type x y z fx fy fz\n");
  EXPECT_EQ(read_all(layout),
            layout.string() +
                ":9: unknown column layout \"id type x y z fx fy fz\": missing vx, vy, vz, radius "
                "or diameter (needs id, type, radius or diameter, x y z or xu yu zu, vx vy vz; "
                "ix iy iz optional)");

  const fs::path unmapped =
      write_sample("unmapped.dump", std::string(kLammpsHead) + atoms +
                                        "1 1 0.001 0 0 0 0 0 0\n2 5 0.001 0 0 0 0 0 0\n");
  EXPECT_EQ(read_all(unmapped),
            unmapped.string() + ":11: atom type 5 is not in the type map (1=0,2=1)");

  const fs::path number =
      write_sample("number.dump", std::string(kLammpsHead) + atoms +
                                      "1 1 0.001 0 0 0 0 0 0\n2 1 0.001 0 0.5x 0 0 0 0\n");
  EXPECT_EQ(read_all(number), number.string() + ":11: column y: \"0.5x\" is not a finite number");

  const fs::path columns =
      write_sample("columns.dump", std::string(kLammpsHead) + atoms +
                                       "1 1 0.001 0 0 0 0 0 0\n2 1 0.001 0 0 0 0 0\n");
  EXPECT_EQ(read_all(columns),
            columns.string() + ":11: expected 9 columns (id type radius x y z vx vy vz), found 8");

  const fs::path item = write_sample("item.dump", "ITEM: TIMESTEP\n0\nITEM: ATOMS id\n");
  EXPECT_EQ(read_all(item),
            item.string() + ":3: expected \"ITEM: NUMBER OF ATOMS\", found \"ITEM: ATOMS id\"");

  const fs::path cut = write_sample("cut.dump", "ITEM: TIMESTEP\n0\n");
  EXPECT_EQ(read_all(cut),
            cut.string() + ":3: truncated frame: the file ends before ITEM: NUMBER OF ATOMS");

  const fs::path empty = write_sample("empty.dump", "");
  EXPECT_EQ(read_all(empty), empty.string() + ": no frame (empty file)");

  EXPECT_EQ(read_all(fs::temp_directory_path() / "segmix_dump_absent.dump"),
            (fs::temp_directory_path() / "segmix_dump_absent.dump").string() +
                ": cannot open the dump file");
}

TEST(DumpReader, SeriesInFixPrintAndFixAveTimeForms) {
  const fs::path print =
      write_sample("print.txt",
                   "# step t wall_y wall_pressure bottom_pressure\n0 0 0.012 360.5 720\n"
                   "800 0.01 0.0121 370.25 730\n");
  const io::DemSeries s = io::read_series(print);
  ASSERT_EQ(s.names.size(), 5u);
  EXPECT_DOUBLE_EQ(s.find("wall_pressure")->at(1), 370.25);
  EXPECT_DOUBLE_EQ(s.find("step")->at(1), 800.0);
  const fs::path ave =
      write_sample("avetime.txt",
                   "# Time-averaged data for fix walls\n# TimeStep v_wall_y c_ptop\n"
                   "100 0.02 5.5\n200 0.021 6.5\n");
  const io::DemSeries a = io::read_series(ave);
  EXPECT_DOUBLE_EQ(a.find("wall_y")->at(1), 0.021);
  EXPECT_DOUBLE_EQ(a.find("ptop")->at(0), 5.5);
  EXPECT_DOUBLE_EQ(a.find("step")->at(0), 100.0);
  const fs::path bad = write_sample("badseries.txt", "# step t\n0 0\n1 0.1 7\n");
  EXPECT_EQ(message_of([&] { io::read_series(bad); }),
            bad.string() + ":3: expected 2 columns, found 3");
}

TEST(DumpReader, ChunkProfilesGiveConcentrationAndVelocity) {
  const fs::path p = write_sample(
      "chunks.txt",
      "# Chunk-averaged data for fix profiles and group grains\n"
      "# Timestep Number-of-chunks Total-count\n"
      "# Chunk Coord1 Ncount v_volume_rising v_volume mass v_momentum_x\n"
      "4000 2 3\n  1 0.0005 2 1e-9 4e-9 1e-5 2e-7\n  2 0.0015 0 0 0 0 0\n"
      "8000 2 3\n  1 0.0005 2 2e-9 4e-9 1e-5 3e-7\n  2 0.0015 1 1e-9 1e-9 1e-5 1e-6\n");
  const io::DemProfiles prof = io::read_chunk_profiles(p);
  ASSERT_EQ(prof.step.size(), 2u);
  EXPECT_EQ(prof.step[1], 8000);
  EXPECT_DOUBLE_EQ(prof.bin_y[1], 0.0015);
  EXPECT_DOUBLE_EQ(prof.c[0], 0.25);
  EXPECT_DOUBLE_EQ(prof.ux[0], 0.02);
  EXPECT_TRUE(std::isnan(prof.c[1]));  // an empty bin is NaN, never 0
  EXPECT_DOUBLE_EQ(prof.c[3], 1.0);
  EXPECT_DOUBLE_EQ(prof.ux[3], 0.1);
  const fs::path cut =
      write_sample("chunks_cut.txt",
                   "# Chunk Coord1 Ncount v_volume_rising v_volume mass v_momentum_x\n4000 2 3\n"
                   "  1 0.0005 2 1e-9 4e-9 1e-5 2e-7\n");
  EXPECT_EQ(
      message_of([&] { io::read_chunk_profiles(cut); }),
      cut.string() + ":4: truncated block: 2 chunks announced at step 4000, the file ends after 1");
}

TEST(DumpReader, TypeMapTextForm) {
  const io::TypeMap m = io::TypeMap::parse("1-3=0,4=1,5-6=1", "--type-map");
  EXPECT_EQ(m.species(2), 0);
  EXPECT_EQ(m.species(6), 1);
  EXPECT_EQ(m.species(7), -1);
  EXPECT_EQ(m.to_string(), "1-3=0,4-6=1");
  EXPECT_EQ(io::TypeMap::parse("2=1,1=0,3=1", "x").to_string(), "1=0,2-3=1");
  EXPECT_EQ(message_of([] { io::TypeMap::parse("1=0,1=1", "--type-map"); }),
            "--type-map: \"1=1\": type 1 given twice (expected TYPE=SPECIES or "
            "FIRST-LAST=SPECIES, SPECIES 0 or 1, comma-separated)");
  EXPECT_EQ(message_of([] { io::TypeMap::parse("1=2", "--type-map"); }),
            "--type-map: \"1=2\": bad species (expected TYPE=SPECIES or FIRST-LAST=SPECIES, "
            "SPECIES 0 or 1, comma-separated)");
}

TEST(DumpReader, TypeMapAsACaseKey) {
  const std::string dem = "[dem]\ntype_map = \"1-18=0,19-36=1\"\n";
  auto r = config::CaseReader::from_string(dem, "case.toml", {});
  const dem::DemParams d = dem::parse_dem_params(r);
  EXPECT_EQ(io::TypeMap::parse(d.type_map, "dem.type_map").species(20), 1);
  auto bad =
      config::CaseReader::from_string("[dem]\ntype_map = \"1-18=0,19-36=2\"\n", "case.toml", {});
  EXPECT_EQ(message_of([&] { dem::parse_dem_params(bad); }),
            "case.toml: dem.type_map: \"19-36=2\": bad species (expected TYPE=SPECIES or "
            "FIRST-LAST=SPECIES, SPECIES 0 or 1, comma-separated)");
}
