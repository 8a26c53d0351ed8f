#include "segmix/io/hdf5_writer.hpp"

#include <fmt/format.h>

#include <numeric>
#include <stdexcept>

#include "segmix/io/atomic_output.hpp"

namespace segmix::io {

namespace {

// The system's reason behind the failure on HDF5's error stack: the innermost entry, whose
// text carries "error message = '...'" when a write() or open() failed (e.g. "No space left on
// device"), else its description as it is.
herr_t innermost(unsigned n, const H5E_error2_t* e, void* out) {
  if (n == 0 && e->desc) *static_cast<std::string*>(out) = e->desc;
  return 0;
}
std::string error_reason() {
  std::string desc;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &desc);
  H5Eclear2(H5E_DEFAULT);
  const std::string key = "error message = '";
  if (const auto at = desc.find(key); at != std::string::npos) {
    const auto end = desc.find('\'', at + key.size());
    return desc.substr(at + key.size(), end == std::string::npos ? end : end - at - key.size());
  }
  return desc.empty() ? std::string("unknown HDF5 error") : desc;
}

// The file an identifier belongs to, for the message.
std::string file_of(hid_t id) {
  const ssize_t n = H5Fget_name(id, nullptr, 0);
  if (n <= 0) return "an HDF5 file";
  std::string name(static_cast<std::size_t>(n) + 1, '\0');
  H5Fget_name(id, name.data(), name.size());
  name.resize(static_cast<std::size_t>(n));
  return name;
}

// One line: "cannot write F (HDF5 H5Dwrite of /profiles/c): No space left on device", F the
// file of `where` (or `file` when there is no identifier yet). The reason is read first: every
// other HDF5 call clears the error stack.
[[noreturn]] void fail(hid_t where, std::string file, const char* what, const std::string& object) {
  const std::string reason = error_reason();
  if (where >= 0) file = file_of(where);
  throw WriteError(fmt::format("cannot write {} (HDF5 {} of {}): {}", file, what, object, reason));
}
void check(herr_t status, hid_t where, const char* what, const std::string& object) {
  if (status < 0) fail(where, "", what, object);
}
// Close a dataset at once, checked: its data may wait in HDF5's sieve buffer until the close
// (a full disk shows only here; H5Handle's destructor could not report it).
void close_checked(H5Handle& dataset, hid_t where, const std::string& object) {
  check(H5Dclose(dataset.release()), where, "H5Dclose", object);
}
hid_t check_id(hid_t id, hid_t where, const char* what, const std::string& object) {
  if (id < 0) fail(where, "", what, object);
  return id;
}
}  // namespace

void prepare_hdf5() {
  H5dont_atexit();
  silence_hdf5_errors();
}

void silence_hdf5_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

H5Handle::H5Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
H5Handle::H5Handle(H5Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) {
  o.id_ = H5I_INVALID_HID;
}
H5Handle& H5Handle::operator=(H5Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    closer_ = o.closer_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}
H5Handle::~H5Handle() { reset(); }
void H5Handle::reset() {
  if (id_ >= 0 && closer_) closer_(id_);
  id_ = H5I_INVALID_HID;
}
hid_t H5Handle::release() noexcept {
  const hid_t id = id_;
  id_ = H5I_INVALID_HID;
  return id;
}

H5GrowingDataset::H5GrowingDataset(H5Handle dataset, std::string name,
                                   std::vector<hsize_t> row_shape)
    : dataset_(std::move(dataset)), name_(std::move(name)), row_shape_(std::move(row_shape)) {}

void H5GrowingDataset::append(std::span<const double> row) {
  const hsize_t row_size =
      std::accumulate(row_shape_.begin(), row_shape_.end(), hsize_t{1}, std::multiplies<>());
  if (row.size() != row_size) {
    throw std::logic_error(
        fmt::format("HDF5 append: row of {} values, expected {}", row.size(), row_size));
  }
  std::vector<hsize_t> dims{rows_ + 1};
  dims.insert(dims.end(), row_shape_.begin(), row_shape_.end());
  const hid_t ds = dataset_.get();
  check(H5Dset_extent(ds, dims.data()), ds, "H5Dset_extent", name_);
  H5Handle file_space(H5Dget_space(dataset_.get()), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = rows_;
  count[0] = 1;
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                            nullptr),
        ds, "H5Sselect_hyperslab", name_);
  H5Handle mem_space(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                     H5Sclose);
  check(H5Dwrite(dataset_.get(), H5T_NATIVE_DOUBLE, mem_space.get(), file_space.get(), H5P_DEFAULT,
                 row.data()),
        ds, "H5Dwrite", name_);
  ++rows_;
}

void H5GrowingDataset::close() {
  if (dataset_.get() < 0) return;
  const hid_t ds = dataset_.get();
  const std::string file = file_of(ds);
  if (H5Dclose(dataset_.release()) < 0) fail(H5I_INVALID_HID, file, "H5Dclose", name_);
}

H5Writer::H5Writer(const std::filesystem::path& path) {
  silence_hdf5_errors();  // segmix reports a failure in one line (fail() above)
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) fail(H5I_INVALID_HID, path.string(), "H5Fcreate", "/");
  file_ = H5Handle(id, H5Fclose);
}

void H5Writer::ensure_parent_groups(const std::string& path) {
  for (std::size_t pos = path.find('/', 1); pos != std::string::npos;
       pos = path.find('/', pos + 1)) {
    const std::string group = path.substr(0, pos);
    if (H5Lexists(file_.get(), group.c_str(), H5P_DEFAULT) > 0) continue;
    H5Handle g(
        check_id(H5Gcreate2(file_.get(), group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                 file_.get(), "H5Gcreate2", group),
        H5Gclose);
  }
}

void H5Writer::write(const std::string& path, std::span<const double> data,
                     const std::vector<hsize_t>& shape) {
  ensure_parent_groups(path);
  H5Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose);
  H5Handle ds(check_id(H5Dcreate2(file_.get(), path.c_str(), H5T_IEEE_F64LE, space.get(),
                                  H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       file_.get(), "H5Dcreate2", path),
              H5Dclose);
  check(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
        file_.get(), "H5Dwrite", path);
  close_checked(ds, file_.get(), path);
}

void H5Writer::write(const std::string& path, std::span<const std::int32_t> data,
                     const std::vector<hsize_t>& shape) {
  ensure_parent_groups(path);
  H5Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose);
  H5Handle ds(check_id(H5Dcreate2(file_.get(), path.c_str(), H5T_STD_I32LE, space.get(),
                                  H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       file_.get(), "H5Dcreate2", path),
              H5Dclose);
  check(H5Dwrite(ds.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
        file_.get(), "H5Dwrite", path);
  close_checked(ds, file_.get(), path);
}

H5GrowingDataset H5Writer::growing(const std::string& path, std::vector<hsize_t> row_shape,
                                   hsize_t chunk_rows) {
  ensure_parent_groups(path);
  std::vector<hsize_t> dims{0}, max_dims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (hsize_t n : row_shape) {
    dims.push_back(n);
    max_dims.push_back(n);
    chunk.push_back(n);
  }
  H5Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max_dims.data()),
                 H5Sclose);
  H5Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  check(H5Pset_chunk(plist.get(), static_cast<int>(chunk.size()), chunk.data()), file_.get(),
        "H5Pset_chunk", path);
  H5Handle ds(check_id(H5Dcreate2(file_.get(), path.c_str(), H5T_IEEE_F64LE, space.get(),
                                  H5P_DEFAULT, plist.get(), H5P_DEFAULT),
                       file_.get(), "H5Dcreate2", path),
              H5Dclose);
  return H5GrowingDataset(std::move(ds), path, std::move(row_shape));
}

void H5Writer::attribute(const std::string& object, const std::string& name,
                         const std::string& value) {
  H5Handle obj(
      check_id(H5Oopen(file_.get(), object.c_str(), H5P_DEFAULT), file_.get(), "H5Oopen", object),
      H5Oclose);
  H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  const hid_t f = file_.get();
  check(H5Tset_size(type.get(), value.empty() ? 1 : value.size()), f, "H5Tset_size", name);
  check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), f, "H5Tset_strpad", name);
  // UTF-8 (ASCII is a subset) so that h5py returns str, not bytes.
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), f, "H5Tset_cset", name);
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attr(check_id(H5Acreate2(obj.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                    H5P_DEFAULT),
                         file_.get(), "H5Acreate2", name),
                H5Aclose);
  const char empty = '\0';
  check(H5Awrite(attr.get(), type.get(), value.empty() ? &empty : value.data()), f, "H5Awrite",
        name);
}

void H5Writer::attribute(const std::string& object, const std::string& name, double value) {
  H5Handle obj(
      check_id(H5Oopen(file_.get(), object.c_str(), H5P_DEFAULT), file_.get(), "H5Oopen", object),
      H5Oclose);
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attr(check_id(H5Acreate2(obj.get(), name.c_str(), H5T_IEEE_F64LE, space.get(),
                                    H5P_DEFAULT, H5P_DEFAULT),
                         file_.get(), "H5Acreate2", name),
                H5Aclose);
  check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), file_.get(), "H5Awrite", name);
}

void H5Writer::flush() {
  check(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), file_.get(), "H5Fflush", "/");
}
void H5Writer::close() {
  if (file_.get() < 0) return;
  // H5Fclose writes the cached metadata: a full disk may show only here. The name is taken first
  // (the identifier is gone after the call).
  const std::string name = file_of(file_.get());
  if (H5Fclose(file_.release()) < 0) fail(H5I_INVALID_HID, name, "H5Fclose", "/");
}

}  // namespace segmix::io
