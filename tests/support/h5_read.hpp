#pragma once
// Reading back what segmix wrote, for the tests that check HDF5 outputs through the C API:
// one dataset as doubles, its number of rows, a string attribute. Each opens and closes what it
// reads; a missing file or object gives the empty answer documented at each function.

#include <hdf5.h>

#include <filesystem>
#include <string>
#include <vector>

namespace segmix::test_support {

/// The string attribute `name` of the open object `obj`; "<missing NAME>" when absent.
inline std::string h5_string_attribute(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) return "<missing " + std::string(name) + ">";
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(a);
  std::string value(H5Tget_size(type), '\0');
  H5Aread(a, type, value.data());
  H5Tclose(type);
  H5Aclose(a);
  return value.substr(0, value.find('\0'));
}

/// The root string attribute `name` of `file` ("<missing NAME>" when absent).
inline std::string h5_root_attribute(const std::filesystem::path& file, const char* name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const std::string value = h5_string_attribute(f, name);
  H5Fclose(f);
  return value;
}

/// Every value of `dataset` in `file`, as doubles in storage order.
inline std::vector<double> h5_doubles(const std::filesystem::path& file, const char* dataset) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, dataset, H5P_DEFAULT);
  const hid_t s = H5Dget_space(d);
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s);
  H5Dclose(d);
  H5Fclose(f);
  return v;
}

/// The first dimension of `dataset` in `file` (0 when the file or the dataset is missing).
inline hsize_t h5_rows(const std::filesystem::path& file, const char* dataset) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return 0;
  hsize_t dims[3] = {0, 0, 0};
  const hid_t d = H5Dopen2(f, dataset, H5P_DEFAULT);
  if (d >= 0) {
    const hid_t s = H5Dget_space(d);
    H5Sget_simple_extent_dims(s, dims, nullptr);
    H5Sclose(s);
    H5Dclose(d);
  }
  H5Fclose(f);
  return dims[0];
}

}  // namespace segmix::test_support
