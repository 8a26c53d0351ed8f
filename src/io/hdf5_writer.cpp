#include "segmix/io/hdf5_writer.hpp"

#include <fmt/format.h>

#include <numeric>
#include <stdexcept>

namespace segmix::io {

namespace {
void check(herr_t status, const char* what, const std::string& path) {
  if (status < 0) throw std::runtime_error(fmt::format("HDF5: {} failed for {}", what, path));
}
hid_t check_id(hid_t id, const char* what, const std::string& path) {
  if (id < 0) throw std::runtime_error(fmt::format("HDF5: {} failed for {}", what, path));
  return id;
}
}  // namespace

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

H5GrowingDataset::H5GrowingDataset(H5Handle dataset, std::vector<hsize_t> row_shape)
    : dataset_(std::move(dataset)), row_shape_(std::move(row_shape)) {}

void H5GrowingDataset::append(std::span<const double> row) {
  const hsize_t row_size =
      std::accumulate(row_shape_.begin(), row_shape_.end(), hsize_t{1}, std::multiplies<>());
  if (row.size() != row_size) {
    throw std::logic_error(
        fmt::format("HDF5 append: row of {} values, expected {}", row.size(), row_size));
  }
  std::vector<hsize_t> dims{rows_ + 1};
  dims.insert(dims.end(), row_shape_.begin(), row_shape_.end());
  check(H5Dset_extent(dataset_.get(), dims.data()), "H5Dset_extent", "growing dataset");
  H5Handle file_space(H5Dget_space(dataset_.get()), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = rows_;
  count[0] = 1;
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                            nullptr),
        "H5Sselect_hyperslab", "growing dataset");
  H5Handle mem_space(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                     H5Sclose);
  check(H5Dwrite(dataset_.get(), H5T_NATIVE_DOUBLE, mem_space.get(), file_space.get(), H5P_DEFAULT,
                 row.data()),
        "H5Dwrite", "growing dataset");
  ++rows_;
}

H5Writer::H5Writer(const std::filesystem::path& path) {
  file_ = H5Handle(check_id(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                            "H5Fcreate", path.string()),
                   H5Fclose);
}

void H5Writer::ensure_parent_groups(const std::string& path) {
  for (std::size_t pos = path.find('/', 1); pos != std::string::npos;
       pos = path.find('/', pos + 1)) {
    const std::string group = path.substr(0, pos);
    if (H5Lexists(file_.get(), group.c_str(), H5P_DEFAULT) > 0) continue;
    H5Handle g(
        check_id(H5Gcreate2(file_.get(), group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                 "H5Gcreate2", group),
        H5Gclose);
  }
}

void H5Writer::write(const std::string& path, std::span<const double> data,
                     const std::vector<hsize_t>& shape) {
  ensure_parent_groups(path);
  H5Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose);
  H5Handle ds(check_id(H5Dcreate2(file_.get(), path.c_str(), H5T_IEEE_F64LE, space.get(),
                                  H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       "H5Dcreate2", path),
              H5Dclose);
  check(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
        "H5Dwrite", path);
}

void H5Writer::write(const std::string& path, std::span<const std::int32_t> data,
                     const std::vector<hsize_t>& shape) {
  ensure_parent_groups(path);
  H5Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose);
  H5Handle ds(check_id(H5Dcreate2(file_.get(), path.c_str(), H5T_STD_I32LE, space.get(),
                                  H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       "H5Dcreate2", path),
              H5Dclose);
  check(H5Dwrite(ds.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
        "H5Dwrite", path);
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
  check(H5Pset_chunk(plist.get(), static_cast<int>(chunk.size()), chunk.data()), "H5Pset_chunk",
        path);
  H5Handle ds(check_id(H5Dcreate2(file_.get(), path.c_str(), H5T_IEEE_F64LE, space.get(),
                                  H5P_DEFAULT, plist.get(), H5P_DEFAULT),
                       "H5Dcreate2", path),
              H5Dclose);
  return H5GrowingDataset(std::move(ds), std::move(row_shape));
}

void H5Writer::attribute(const std::string& object, const std::string& name,
                         const std::string& value) {
  H5Handle obj(check_id(H5Oopen(file_.get(), object.c_str(), H5P_DEFAULT), "H5Oopen", object),
               H5Oclose);
  H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  check(H5Tset_size(type.get(), value.empty() ? 1 : value.size()), "H5Tset_size", name);
  check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "H5Tset_strpad", name);
  // UTF-8 (ASCII is a subset) so that h5py returns str, not bytes.
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset", name);
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attr(check_id(H5Acreate2(obj.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                    H5P_DEFAULT),
                         "H5Acreate2", name),
                H5Aclose);
  const char empty = '\0';
  check(H5Awrite(attr.get(), type.get(), value.empty() ? &empty : value.data()), "H5Awrite", name);
}

void H5Writer::attribute(const std::string& object, const std::string& name, double value) {
  H5Handle obj(check_id(H5Oopen(file_.get(), object.c_str(), H5P_DEFAULT), "H5Oopen", object),
               H5Oclose);
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attr(check_id(H5Acreate2(obj.get(), name.c_str(), H5T_IEEE_F64LE, space.get(),
                                    H5P_DEFAULT, H5P_DEFAULT),
                         "H5Acreate2", name),
                H5Aclose);
  check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), "H5Awrite", name);
}

void H5Writer::flush() { check(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "H5Fflush", "file"); }
void H5Writer::close() { file_.reset(); }

}  // namespace segmix::io
