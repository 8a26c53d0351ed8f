#pragma once
// Minimal RAII layer over the HDF5 C API: every hid_t is owned by an H5Handle, so every error
// path closes what it opened. Only what segmix writes is covered: double datasets (fixed or
// growing along the first axis), and string / number attributes.

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace segmix::io {

/// Owns one HDF5 identifier and closes it with the matching H5*close.
class H5Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Handle() = default;
  H5Handle(hid_t id, Closer closer);
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  H5Handle(H5Handle&& o) noexcept;
  H5Handle& operator=(H5Handle&& o) noexcept;
  ~H5Handle();
  hid_t get() const noexcept { return id_; }
  void reset();
  /// Give up ownership (the caller closes the identifier) and return it.
  hid_t release() noexcept;

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

/// A dataset that grows along its first axis: shape [n, row_shape...], one row per append.
class H5GrowingDataset {
 public:
  H5GrowingDataset() = default;
  H5GrowingDataset(H5Handle dataset, std::vector<hsize_t> row_shape);
  /// Append one row (row.size() must equal the product of row_shape).
  void append(std::span<const double> row);
  hsize_t rows() const noexcept { return rows_; }

 private:
  H5Handle dataset_;
  std::vector<hsize_t> row_shape_;
  hsize_t rows_ = 0;
};

/// An HDF5 file opened for writing (truncating). Paths like "/grid/y" create their groups.
class H5Writer {
 public:
  explicit H5Writer(const std::filesystem::path& path);

  void write(const std::string& path, std::span<const double> data,
             const std::vector<hsize_t>& shape);
  void write(const std::string& path, std::span<const double> data) {
    write(path, data, {static_cast<hsize_t>(data.size())});
  }
  void write(const std::string& path, std::span<const std::int32_t> data,
             const std::vector<hsize_t>& shape);
  H5GrowingDataset growing(const std::string& path, std::vector<hsize_t> row_shape,
                           hsize_t chunk_rows = 64);

  /// Attributes on an existing object ("/" for the file root).
  void attribute(const std::string& object, const std::string& name, const std::string& value);
  void attribute(const std::string& object, const std::string& name, double value);

  /// Flush to disk so that a crash later leaves a readable file with the rows so far.
  void flush();
  /// Close the file (also done by the destructor).
  void close();

 private:
  void ensure_parent_groups(const std::string& path);
  H5Handle file_;
};

}  // namespace segmix::io
