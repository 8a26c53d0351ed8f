// The output schema (docs/output.md) as the files carry it:
//  * every field of io::fields() is a row of the dataset table in docs/output.md, verbatim;
//  * every dataset the commands write (steady, run 1D and 2D are covered by tests/paraview;
//    here steady, run and sweep) is a field of the schema and carries its unit as "units";
//  * every summary number is documented, and a file's root attribute "units" gives their units;
//  * every file carries the provenance (schema_version 1, the segmix commit, library versions)
//    and `segmix --version` prints the same line.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "../support/h5_read.hpp"
#include "cli_support.hpp"
#include "segmix/io/schema.hpp"

using namespace segmix::test_support;

namespace {

// Every dataset of `file` with its "units" attribute.
std::vector<std::pair<std::string, std::string>> datasets_and_units(const std::string& file) {
  std::vector<std::pair<std::string, std::string>> out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  struct Visit {
    hid_t file;
    std::vector<std::pair<std::string, std::string>>* out;
  } v{f, &out};
  H5Ovisit(
      f, H5_INDEX_NAME, H5_ITER_NATIVE,
      [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
        auto* visit = static_cast<Visit*>(data);
        if (info->type != H5O_TYPE_DATASET) return 0;
        const hid_t ds = H5Dopen2(visit->file, name, H5P_DEFAULT);
        visit->out->emplace_back("/" + std::string(name), h5_string_attribute(ds, "units"));
        H5Dclose(ds);
        return 0;
      },
      &v);
  H5Fclose(f);
  return out;
}

}  // namespace

TEST(OutputSchema, EveryFieldIsDocumented) {
  const std::string doc = slurp(std::filesystem::path(SEGMIX_SOURCE_DIR) / "docs/output.md");
  for (const auto& f : segmix::io::fields()) {
    const std::string row = "| `" + std::string(f.path) + "` | " + std::string(f.shape) + " | " +
                            std::string(f.unit) + " | " + std::string(f.description) + " |";
    EXPECT_NE(doc.find(row), std::string::npos) << "docs/output.md lacks the row\n" << row;
  }
}

TEST(OutputSchema, EverySummaryNumberIsDocumented) {
  const std::string doc = slurp(std::filesystem::path(SEGMIX_SOURCE_DIR) / "docs/output.md");
  for (const auto& s : segmix::io::scalars()) {
    const std::string row = "| `" + std::string(s.name) + "` | " + std::string(s.unit) + " | " +
                            std::string(s.description) + " |";
    EXPECT_NE(doc.find(row), std::string::npos) << "docs/output.md lacks the row\n" << row;
  }
}

TEST(OutputSchema, FieldLookupAndRank) {
  const auto& c = segmix::io::field("/profiles/c");
  EXPECT_EQ(c.unit, "1");
  EXPECT_EQ(c.name(), "c");
  EXPECT_EQ(c.rank(), 2u);
  EXPECT_EQ(segmix::io::field("/grid/y_edges").rank(), 1u);
  EXPECT_THROW(segmix::io::field("/time"), std::logic_error);  // the old name is gone
}

TEST(OutputSchema, VersionFlagNamesCommitAndLibraries) {
  const auto r = run_segmix("--version", scratch_dir());
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, segmix::io::provenance_line() + "\n");
  for (const char* part :
       {"segmix 0.", "(commit ", "output schema 1", "SUNDIALS 6.", "PETSc 3.", "HDF5 1."})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << " in " << r.out;
  EXPECT_EQ(r.out.find("commit )"), std::string::npos);
}

TEST(OutputSchema, EveryDatasetHasItsSchemaUnitAndEveryFileItsProvenance) {
  const auto dir = scratch_dir();
  struct Job {
    std::string args, file, kind;
  };
  const std::vector<Job> jobs{
      {"steady --set numerics.cells=20 -o s.h5", "s.h5", "steady"},
      {"run --set numerics.cells=20 --set run.t_end=1 -o r.h5", "r.h5", "run"},
      {"sweep --key flow.overburden_lithostatic --values 1,2 --set numerics.cells=20 -o w.h5",
       "w.h5", "sweep"}};
  for (const auto& job : jobs) {
    const auto r = run_segmix(job.args, dir);
    ASSERT_EQ(r.status, 0) << job.args << ": " << r.err;
    const auto file = (dir / job.file).string();
    const auto all = datasets_and_units(file);
    EXPECT_GE(all.size(), 2u) << file;
    for (const auto& [path, units] : all) {
      ASSERT_NO_THROW((void)segmix::io::field(path)) << file << ": " << path << " not in schema";
      EXPECT_EQ(units, segmix::io::field(path).unit) << file << ": " << path;
    }
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_EQ(h5_string_attribute(f, "kind"), job.kind);
    EXPECT_EQ(h5_string_attribute(f, "schema"), "segmix-output");
    double version = 0.0;
    const hid_t a = H5Aopen(f, "schema_version", H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_DOUBLE, &version);
    H5Aclose(a);
    EXPECT_EQ(version, segmix::io::kSchemaVersion);
    // Every number attribute is a schema scalar, with its unit in the root attribute "units".
    const auto units = nlohmann::json::parse(h5_string_attribute(f, "units"));
    EXPECT_EQ(units.contains("yR_final"), job.kind != "sweep") << file;
    for (const auto& [name, unit] : units.items())
      EXPECT_EQ(unit.get<std::string>(), segmix::io::scalar(name).unit) << file << " " << name;
    const auto j = segmix::io::provenance_json();
    for (const char* key :
         {"segmix_version", "segmix_commit", "sundials_version", "petsc_version", "hdf5_version"})
      EXPECT_EQ(h5_string_attribute(f, key), j[key].get<std::string>()) << file << " " << key;
    H5Fclose(f);
  }
}
