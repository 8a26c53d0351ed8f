#pragma once
// Minimal RAII layer over the HDF5 C API: every hid_t is owned by an H5Handle, so every error
// path closes what it opened. Only what segmix writes is covered: double datasets (fixed or
// growing along the first axis), and string / number attributes. Every call is checked: a
// failure (a full disk, an I/O error) throws io::WriteError with one line naming the file, the
// HDF5 call and the system's reason; HDF5's own error stack is not printed.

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
  /// Give up ownership (the caller closes it and checks the result).
  hid_t release() noexcept;

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

/// A dataset that grows along its first axis: shape [n, row_shape...], one row per append.
class H5GrowingDataset {
 public:
  H5GrowingDataset() = default;
  /// `name`: the dataset's path in the file, for messages.
  H5GrowingDataset(H5Handle dataset, std::string name, std::vector<hsize_t> row_shape);
  /// Append one row (row.size() must equal the product of row_shape).
  void append(std::span<const double> row);
  hsize_t rows() const noexcept { return rows_; }
  /// Close the dataset, checking that its cached rows were written (WriteError otherwise). Call
  /// it before H5Writer::close(): a file closes only once its datasets have.
  void close();

 private:
  H5Handle dataset_;
  std::string name_;
  std::vector<hsize_t> row_shape_;
  hsize_t rows_ = 0;
};

/// Called first thing in main(), before any other HDF5 call: HDF5 must not close files itself at
/// exit. After a write failed on a full disk, libhdf5 1.10 cannot close that file (the close
/// fails again) and its exit-time cleanup then crashes (SIGSEGV in H5F__close_cb) instead of
/// letting segmix exit with its status. segmix closes every file it opens (RAII), so nothing is
/// lost; the temporary of the failed file is removed by AtomicOutput.
void prepare_hdf5();

/// Turn off HDF5's automatic printing of its error stack (tens of lines per failure); segmix
/// reports each failure itself. Called by H5Writer and by the readers.
void silence_hdf5_errors();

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
  /// Close the file, checking that its cached data reached the disk (WriteError otherwise). The
  /// destructor closes an unclosed file without the check (error paths).
  void close();

 private:
  void ensure_parent_groups(const std::string& path);
  H5Handle file_;
};

}  // namespace segmix::io
