#pragma once
// The output schema: one description of every dataset segmix writes (its HDF5 path, shape, unit
// and meaning), shared by every command and every writer, and the provenance every file carries.
// docs/output.md lists the same table (a unit test checks that every field is documented there).
//
// The layout is the same for every command (a file holds the groups its command produces):
//   /grid      cell centres and edges (m)
//   /series    scalars sampled in time, one value per /series/t
//   /profiles  fields on the grid at the output times /profiles/t
//   /sweep     one value per swept case-key value
// Root attributes: the provenance (provenance_attributes()), "kind", "case" and the summary
// numbers of the command (their units are listed in docs/output.md).

#include <nlohmann/json.hpp>

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "segmix/io/hdf5_writer.hpp"

namespace segmix::io {

/// Version of this layout; raise it when a name, shape or unit changes.
inline constexpr int kSchemaVersion = 1;

struct Field {
  std::string_view path;         // HDF5 dataset path, e.g. "/profiles/c"
  std::string_view shape;        // symbolic shape, e.g. "[n_t, n_y]" (docs/output.md names them)
  std::string_view unit;         // SI unit, "1" for dimensionless
  std::string_view description;  // one line, stored as the dataset's "description"
  /// The dataset's name without its group ("c" for "/profiles/c").
  std::string_view name() const { return path.substr(path.rfind('/') + 1); }
  /// Number of axes of `shape` (commas + 1; "[]" is 0).
  std::size_t rank() const;
};

/// A summary number, stored as a root attribute of the HDF5 file (and under the same name in
/// the --json summaries).
struct Scalar {
  std::string_view name;
  std::string_view unit;  // SI, "1" for dimensionless numbers and counts
  std::string_view description;
  bool count = false;  // an integer count (JSON writes it as an integer)
};

/// Every field of the schema, in the order docs/output.md lists them.
std::span<const Field> fields();
/// The field at `path`; throws std::logic_error for a path the schema does not describe (a
/// writer that invents a dataset is a programming error, caught by the tests).
const Field& field(std::string_view path);

/// Every summary number of the schema, in the order docs/output.md lists them.
std::span<const Scalar> scalars();
/// The summary number `name`; throws std::logic_error for a name the schema does not describe.
const Scalar& scalar(std::string_view name);

using Numbers = std::vector<std::pair<std::string, double>>;
/// Write each number as a root attribute, and their units as the root attribute "units" (a
/// JSON object name -> unit). Call once per file; every name must be a schema scalar.
void write_scalars(H5Writer& h5, const Numbers& numbers);
/// The same numbers as members of a JSON object.
void add_scalars(nlohmann::json& j, const Numbers& numbers);

/// Write the dataset of `path` with its "units" and "description" attributes.
void write_field(H5Writer& h5, std::string_view path, std::span<const double> data,
                 const std::vector<hsize_t>& shape);
inline void write_field(H5Writer& h5, std::string_view path, std::span<const double> data) {
  write_field(h5, path, data, {static_cast<hsize_t>(data.size())});
}
/// A dataset of `path` growing along its first axis (rows of `row_shape`), with its attributes.
H5GrowingDataset growing_field(H5Writer& h5, std::string_view path, std::vector<hsize_t> row_shape,
                               hsize_t chunk_rows = 64);

/// Root attributes of every HDF5 file: schema, schema_version, segmix_version, segmix_commit,
/// sundials_version, petsc_version, hdf5_version, kind (the command: steady, run, run2d,
/// sweep, dem) and case (the resolved case as TOML).
void write_provenance(H5Writer& h5, std::string_view kind, const std::string& case_toml);

/// The same provenance as a JSON object (for --json summaries and the JSON side files).
nlohmann::json provenance_json();

/// One line of provenance for text outputs (CSV comments, XML comments, --version):
/// "segmix 0.1.0 (commit abc1234), schema 1; SUNDIALS 6.4.1, PETSc 3.18.4, HDF5 1.10.8".
std::string provenance_line();

}  // namespace segmix::io
