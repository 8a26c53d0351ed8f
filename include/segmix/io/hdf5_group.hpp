#pragma once
// Named, self-describing state in HDF5 (the DEM checkpoints, docs/dem.md section 5): a file of
// groups, each holding datasets that carry a "units" attribute, written and read by the part
// of the program that owns the state (a group per owner).
//
// Integrity: the file starts with a 512-byte HDF5 user block (which HDF5 and h5py skip)
// holding a header of three text lines,
//
//   segmix state file
//   size <bytes of the whole file>
//   fnv1a64 <16 hex digits: FNV-1a of every byte after these lines>
//
// (the rest of the user block is NUL padding, under the checksum too) written when the file is
// closed. open() checks it before HDF5 reads anything, so a file cut
// short, grown, or damaged anywhere is refused with a message saying which (HDF5 1.10 itself
// can be left unable to close a file whose object headers fail their checksums).
//
// Reading errors are bad input: config::InputError with the file as source and the object's
// HDF5 path as key ("run.ckpt: /particles/vx: has 69 values, expected 70"). Writing errors
// (disk full, ...) are std::runtime_error.

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "segmix/io/hdf5_writer.hpp"

namespace segmix::io {

/// One group of an H5StateFile, for writing (H5StateFile::create) or reading (open).
class H5Group {
 public:
  /// Any number of values (H5Group::read with count = kAnyCount).
  static constexpr std::size_t kAnyCount = static_cast<std::size_t>(-1);

  // ---- writing ----
  /// Create the subgroup `name` ("particles").
  H5Group create_group(std::string_view name) const;
  /// Array dataset `name` with the shape `shape` (default: 1-D of data.size()), units `unit`
  /// (SI, "1" for dimensionless numbers and counts), float64 / int32 / int64 little-endian.
  void write(std::string_view name, std::span<const double> data, std::string_view unit,
             std::vector<hsize_t> shape = {}) const;
  void write(std::string_view name, std::span<const std::int32_t> data, std::string_view unit,
             std::vector<hsize_t> shape = {}) const;
  void write(std::string_view name, std::span<const std::int64_t> data, std::string_view unit,
             std::vector<hsize_t> shape = {}) const;
  /// Scalar datasets.
  void write_scalar(std::string_view name, double value, std::string_view unit) const;
  void write_scalar(std::string_view name, std::int64_t value, std::string_view unit) const;
  /// A yes/no value: an int32 scalar dataset of 0 or 1 (unit "1").
  void write_flag(std::string_view name, bool value) const;
  /// A text (UTF-8), as a string attribute `name` of this group.
  void write_text(std::string_view name, std::string_view text) const;
  /// A list of texts, as a 1-D dataset `name` of fixed-length UTF-8 strings (NUL-padded).
  void write_texts(std::string_view name, std::span<const std::string> texts) const;
  /// Attach a "description" attribute to the dataset `name` (for a reader of the file alone).
  void describe(std::string_view name, std::string_view description) const;

  // ---- reading (every failure is a config::InputError naming the file and the object) ----
  /// The subgroup `name`; refused if missing.
  H5Group group(std::string_view name) const;
  bool has(std::string_view name) const;
  /// The values of the dataset `name` (flattened in C order), checking its units and that it
  /// holds `count` values (kAnyCount: any number).
  std::vector<double> read_doubles(std::string_view name, std::string_view unit,
                                   std::size_t count = kAnyCount) const;
  std::vector<std::int32_t> read_int32(std::string_view name, std::string_view unit,
                                       std::size_t count = kAnyCount) const;
  std::vector<std::int64_t> read_int64(std::string_view name, std::string_view unit,
                                       std::size_t count = kAnyCount) const;
  double read_scalar_double(std::string_view name, std::string_view unit) const;
  std::int64_t read_scalar_int64(std::string_view name, std::string_view unit) const;
  bool read_flag(std::string_view name) const;
  std::string read_text(std::string_view name) const;
  std::vector<std::string> read_texts(std::string_view name) const;

  /// "/particles/x" for the object `name` of this group (for messages).
  std::string path_of(std::string_view name) const;
  /// The file (for messages).
  const std::string& file() const noexcept { return file_; }
  /// Throw the InputError "<file>: <path_of(name)>: <reason>".
  [[noreturn]] void fail(std::string_view name, std::string_view reason) const;

 private:
  friend class H5StateFile;
  H5Group(H5Handle group, std::string file, std::string path);
  template <class T>
  void write_array(std::string_view name, std::span<const T> data, hid_t file_type,
                   hid_t memory_type, std::string_view unit, std::vector<hsize_t> shape) const;
  template <class T>
  std::vector<T> read_array(std::string_view name, hid_t memory_type, H5T_class_t type_class,
                            std::string_view unit, std::size_t count) const;
  H5Handle open_dataset(std::string_view name, std::string_view unit) const;

  H5Handle group_;
  std::string file_;  // the file's path, for messages
  std::string path_;  // this group's HDF5 path, "/" for the root
};

/// An HDF5 file of named state: created (truncating) for writing, or opened read-only.
class H5StateFile {
 public:
  /// Create `path` for writing (std::runtime_error if that fails).
  static H5StateFile create(const std::filesystem::path& path);
  /// Open `path` for reading. Refused (InputError): a missing file, a directory, a file that
  /// is not HDF5 or has no segmix header, one that is truncated, has bytes after its end or
  /// fails its checksum.
  static H5StateFile open(const std::filesystem::path& path);

  H5Group& root() noexcept { return root_; }
  const H5Group& root() const noexcept { return root_; }
  /// Close the file; a file created for writing then gets its header (size and checksum).
  /// std::runtime_error if that fails. Without close() a created file is left without its
  /// header (and so refused by open()), e.g. when an exception interrupts the writing.
  void close();

 private:
  H5StateFile(H5Handle file, H5Group root, bool writing);
  H5Handle file_;
  H5Group root_;
  bool writing_ = false;
};

}  // namespace segmix::io
