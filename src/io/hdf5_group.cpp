// Named, self-describing state in HDF5 (include/segmix/io/hdf5_group.hpp): the writing and the
// checked reading of unit-carrying datasets, and the header in the user block that lets the
// whole file be checked (size, FNV-1a checksum) before HDF5 reads it:
//
//   FNV-1a 64: h_0 = 14695981039346656037, h_(k+1) = (h_k xor byte_k) * 1099511628211 mod 2^64
#include "segmix/io/hdf5_group.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "segmix/config/input_error.hpp"
#include "segmix/io/atomic_output.hpp"

namespace segmix::io {

namespace {

// The user block: its size (HDF5 allows 512 bytes and powers of two above) and the header's
// first line.
constexpr hsize_t kUserBlock = 512;
constexpr std::string_view kHeaderTitle = "segmix state file\n";

constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;

/// FNV-1a 64 continued from `h` over the bytes of `in` from its position to its end.
std::uint64_t fnv1a(std::istream& in, std::uint64_t h) {
  std::array<char, 1 << 16> buf{};
  while (in) {
    in.read(buf.data(), buf.size());
    for (std::streamsize k = 0; k < in.gcount(); ++k) {
      h ^= static_cast<unsigned char>(buf[static_cast<std::size_t>(k)]);
      h *= 1099511628211ull;
    }
  }
  return h;
}

/// The three lines of the header of a file of `size` bytes whose bytes after them (the
/// user block's NUL padding, then HDF5's data) hash to `sum`.
std::string header_lines(std::uintmax_t size, std::uint64_t sum) {
  return fmt::format("{}size {}\nfnv1a64 {:016x}\n", kHeaderTitle, size, sum);
}

// Every call checked here writes (a state file is read through open(), which refuses what it
// cannot read as bad input): a failure is a write error, reported in one line (a full disk
// while checkpointing is "cannot write", exit status 3 or 4 as docs/output-safety.md says).
void check(herr_t status, const char* what, const std::string& object) {
  if (status < 0) throw WriteError(fmt::format("cannot write {} (HDF5's {} failed)", object, what));
}
hid_t check_id(hid_t id, const char* what, const std::string& object) {
  if (id < 0) throw WriteError(fmt::format("cannot write {} (HDF5's {} failed)", object, what));
  return id;
}

/// Silences HDF5's own error printing while it lives (segmix reports errors itself); messages()
/// reads the library's account of the last failure.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &old_func_, &old_data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, old_func_, old_data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;
  /// Every description on the current error stack, outermost first, joined by "; ".
  static std::string messages() {
    std::string out;
    H5Ewalk2(
        H5E_DEFAULT, H5E_WALK_DOWNWARD,
        [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
          auto& s = *static_cast<std::string*>(data);
          if (e->desc && *e->desc) s += (s.empty() ? "" : "; ") + std::string(e->desc);
          return 0;
        },
        &out);
    return out;
  }

 private:
  H5E_auto2_t old_func_ = nullptr;
  void* old_data_ = nullptr;
};

H5Handle string_type(std::size_t size) {
  H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  check(H5Tset_size(type.get(), std::max<std::size_t>(size, 1)), "H5Tset_size", "string");
  check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "H5Tset_strpad", "string");
  // UTF-8 (ASCII is a subset) so that h5py returns str, not bytes.
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset", "string");
  return type;
}

void string_attribute(hid_t object, const std::string& name, std::string_view value,
                      const std::string& where) {
  H5Handle type = string_type(value.size());
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attr(
      check_id(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
               "H5Acreate2", where),
      H5Aclose);
  const std::string padded = value.empty() ? std::string(1, '\0') : std::string(value);
  check(H5Awrite(attr.get(), type.get(), padded.data()), "H5Awrite", where);
}

/// The fixed-length string of an attribute or dataset of string type `type`, NUL-trimmed;
/// false if it is not a fixed-length string.
bool is_fixed_string(hid_t type) {
  return H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) == 0;
}

std::string trim_nul(std::string s) {
  const auto end = s.find('\0');
  if (end != std::string::npos) s.resize(end);
  return s;
}

}  // namespace

// ---- H5Group ---------------------------------------------------------------------------------

H5Group::H5Group(H5Handle group, std::string file, std::string path)
    : group_(std::move(group)), file_(std::move(file)), path_(std::move(path)) {}

std::string H5Group::path_of(std::string_view name) const {
  std::string p = path_;  // built with += : GCC 12 warns falsely (-Wrestrict) on a + chain
  if (p != "/") p += '/';
  p += name;
  return p;
}

void H5Group::fail(std::string_view name, std::string_view reason) const {
  throw config::InputError(file_, path_of(name), std::string(reason));
}

H5Group H5Group::create_group(std::string_view name) const {
  const std::string n(name);
  H5Handle g(check_id(H5Gcreate2(group_.get(), n.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                      "H5Gcreate2", path_of(name)),
             H5Gclose);
  return H5Group(std::move(g), file_, path_of(name));
}

template <class T>
void H5Group::write_array(std::string_view name, std::span<const T> data, hid_t file_type,
                          hid_t memory_type, std::string_view unit,
                          std::vector<hsize_t> shape) const {
  const std::string where = path_of(name), n(name);
  if (shape.empty()) shape = {static_cast<hsize_t>(data.size())};
  const hsize_t values =
      std::accumulate(shape.begin(), shape.end(), hsize_t{1}, std::multiplies<>());
  if (values != data.size())
    throw std::logic_error(
        fmt::format("{}: {} values for a shape of {}", where, data.size(), values));
  H5Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose);
  H5Handle ds(check_id(H5Dcreate2(group_.get(), n.c_str(), file_type, space.get(), H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT),
                       "H5Dcreate2", where),
              H5Dclose);
  if (values > 0)
    check(H5Dwrite(ds.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "H5Dwrite",
          where);
  string_attribute(ds.get(), "units", unit, where);
}

void H5Group::write(std::string_view name, std::span<const double> data, std::string_view unit,
                    std::vector<hsize_t> shape) const {
  write_array(name, data, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, unit, std::move(shape));
}
void H5Group::write(std::string_view name, std::span<const std::int32_t> data,
                    std::string_view unit, std::vector<hsize_t> shape) const {
  write_array(name, data, H5T_STD_I32LE, H5T_NATIVE_INT32, unit, std::move(shape));
}
void H5Group::write(std::string_view name, std::span<const std::int64_t> data,
                    std::string_view unit, std::vector<hsize_t> shape) const {
  write_array(name, data, H5T_STD_I64LE, H5T_NATIVE_INT64, unit, std::move(shape));
}

namespace {
void write_scalar_dataset(hid_t group, const std::string& name, const std::string& where,
                          hid_t file_type, hid_t memory_type, const void* value,
                          std::string_view unit) {
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle ds(check_id(H5Dcreate2(group, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT),
                       "H5Dcreate2", where),
              H5Dclose);
  check(H5Dwrite(ds.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, value), "H5Dwrite", where);
  string_attribute(ds.get(), "units", unit, where);
}
}  // namespace

void H5Group::write_scalar(std::string_view name, double value, std::string_view unit) const {
  write_scalar_dataset(group_.get(), std::string(name), path_of(name), H5T_IEEE_F64LE,
                       H5T_NATIVE_DOUBLE, &value, unit);
}
void H5Group::write_scalar(std::string_view name, std::int64_t value, std::string_view unit) const {
  write_scalar_dataset(group_.get(), std::string(name), path_of(name), H5T_STD_I64LE,
                       H5T_NATIVE_INT64, &value, unit);
}
void H5Group::write_flag(std::string_view name, bool value) const {
  const std::int32_t v = value ? 1 : 0;
  write_scalar_dataset(group_.get(), std::string(name), path_of(name), H5T_STD_I32LE,
                       H5T_NATIVE_INT32, &v, "1");
}

void H5Group::write_text(std::string_view name, std::string_view text) const {
  string_attribute(group_.get(), std::string(name), text, path_of(name));
}

void H5Group::write_texts(std::string_view name, std::span<const std::string> texts) const {
  const std::string where = path_of(name), n(name);
  std::size_t width = 1;
  for (const auto& t : texts) width = std::max(width, t.size());
  std::string packed(width * texts.size(), '\0');
  for (std::size_t k = 0; k < texts.size(); ++k)
    packed.replace(k * width, texts[k].size(), texts[k]);
  H5Handle type = string_type(width);
  const hsize_t dims[1] = {static_cast<hsize_t>(texts.size())};
  H5Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
  H5Handle ds(check_id(H5Dcreate2(group_.get(), n.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT),
                       "H5Dcreate2", where),
              H5Dclose);
  if (!texts.empty())
    check(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()), "H5Dwrite",
          where);
}

void H5Group::describe(std::string_view name, std::string_view description) const {
  const std::string where = path_of(name), n(name);
  H5Handle obj(check_id(H5Oopen(group_.get(), n.c_str(), H5P_DEFAULT), "H5Oopen", where), H5Oclose);
  string_attribute(obj.get(), "description", description, where);
}

bool H5Group::has(std::string_view name) const {
  const QuietErrors quiet;
  const std::string n(name);
  return H5Lexists(group_.get(), n.c_str(), H5P_DEFAULT) > 0;
}

H5Group H5Group::group(std::string_view name) const {
  const QuietErrors quiet;
  const std::string n(name);
  if (H5Lexists(group_.get(), n.c_str(), H5P_DEFAULT) <= 0) fail(name, "no such group");
  H5Handle g(H5Gopen2(group_.get(), n.c_str(), H5P_DEFAULT), H5Gclose);
  if (g.get() < 0) fail(name, "cannot be opened as a group (" + QuietErrors::messages() + ")");
  return H5Group(std::move(g), file_, path_of(name));
}

H5Handle H5Group::open_dataset(std::string_view name, std::string_view unit) const {
  const std::string n(name);
  if (H5Lexists(group_.get(), n.c_str(), H5P_DEFAULT) <= 0) fail(name, "no such dataset");
  H5Handle ds(H5Dopen2(group_.get(), n.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds.get() < 0) fail(name, "cannot be opened as a dataset (" + QuietErrors::messages() + ")");
  if (H5Aexists(ds.get(), "units") <= 0) fail(name, "has no units attribute");
  H5Handle attr(H5Aopen(ds.get(), "units", H5P_DEFAULT), H5Aclose);
  H5Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (attr.get() < 0 || type.get() < 0 || !is_fixed_string(type.get()))
    fail(name, "its units attribute is not a fixed-length string");
  std::string u(H5Tget_size(type.get()), '\0');
  if (H5Aread(attr.get(), type.get(), u.data()) < 0) fail(name, "its units cannot be read");
  u = trim_nul(std::move(u));
  if (u != unit) fail(name, fmt::format("has units \"{}\", expected \"{}\"", u, unit));
  return ds;
}

template <class T>
std::vector<T> H5Group::read_array(std::string_view name, hid_t memory_type, H5T_class_t type_class,
                                   std::string_view unit, std::size_t count) const {
  const QuietErrors quiet;
  H5Handle ds = open_dataset(name, unit);
  H5Handle type(H5Dget_type(ds.get()), H5Tclose);
  if (type.get() < 0 || H5Tget_class(type.get()) != type_class ||
      H5Tget_size(type.get()) != sizeof(T))
    fail(name, fmt::format("is not of {} {}-byte values",
                           type_class == H5T_FLOAT ? "floating-point" : "integer", sizeof(T)));
  H5Handle space(H5Dget_space(ds.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) fail(name, "has no valid shape");
  if (count != kAnyCount && static_cast<std::size_t>(n) != count)
    fail(name, fmt::format("has {} values, expected {}", n, count));
  std::vector<T> v(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(ds.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    fail(name, "cannot be read (" + QuietErrors::messages() + ")");
  return v;
}

std::vector<double> H5Group::read_doubles(std::string_view name, std::string_view unit,
                                          std::size_t count) const {
  return read_array<double>(name, H5T_NATIVE_DOUBLE, H5T_FLOAT, unit, count);
}
std::vector<std::int32_t> H5Group::read_int32(std::string_view name, std::string_view unit,
                                              std::size_t count) const {
  return read_array<std::int32_t>(name, H5T_NATIVE_INT32, H5T_INTEGER, unit, count);
}
std::vector<std::int64_t> H5Group::read_int64(std::string_view name, std::string_view unit,
                                              std::size_t count) const {
  return read_array<std::int64_t>(name, H5T_NATIVE_INT64, H5T_INTEGER, unit, count);
}

namespace {
// A scalar is read as an array of one value, after checking that it has no axes.
bool is_scalar(hid_t group, const std::string& name) {
  H5Handle ds(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds.get() < 0) return true;  // reported by the array read
  H5Handle space(H5Dget_space(ds.get()), H5Sclose);
  return H5Sget_simple_extent_type(space.get()) == H5S_SCALAR;
}
}  // namespace

double H5Group::read_scalar_double(std::string_view name, std::string_view unit) const {
  const auto v = read_doubles(name, unit, 1);
  if (!is_scalar(group_.get(), std::string(name))) fail(name, "is not a scalar");
  return v[0];
}
std::int64_t H5Group::read_scalar_int64(std::string_view name, std::string_view unit) const {
  const auto v = read_int64(name, unit, 1);
  if (!is_scalar(group_.get(), std::string(name))) fail(name, "is not a scalar");
  return v[0];
}
bool H5Group::read_flag(std::string_view name) const {
  const auto v = read_int32(name, "1", 1);
  if (!is_scalar(group_.get(), std::string(name))) fail(name, "is not a scalar");
  if (v[0] != 0 && v[0] != 1) fail(name, fmt::format("is {}, expected 0 or 1", v[0]));
  return v[0] == 1;
}

std::string H5Group::read_text(std::string_view name) const {
  const QuietErrors quiet;
  const std::string n(name);
  if (H5Aexists(group_.get(), n.c_str()) <= 0) fail(name, "no such attribute");
  H5Handle attr(H5Aopen(group_.get(), n.c_str(), H5P_DEFAULT), H5Aclose);
  H5Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (attr.get() < 0 || type.get() < 0 || !is_fixed_string(type.get()))
    fail(name, "is not a fixed-length string attribute");
  std::string s(H5Tget_size(type.get()), '\0');
  if (H5Aread(attr.get(), type.get(), s.data()) < 0) fail(name, "cannot be read");
  return trim_nul(std::move(s));
}

std::vector<std::string> H5Group::read_texts(std::string_view name) const {
  const QuietErrors quiet;
  const std::string n(name);
  if (H5Lexists(group_.get(), n.c_str(), H5P_DEFAULT) <= 0) fail(name, "no such dataset");
  H5Handle ds(H5Dopen2(group_.get(), n.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds.get() < 0) fail(name, "cannot be opened as a dataset (" + QuietErrors::messages() + ")");
  H5Handle type(H5Dget_type(ds.get()), H5Tclose);
  if (type.get() < 0 || !is_fixed_string(type.get()))
    fail(name, "is not a dataset of fixed-length strings");
  H5Handle space(H5Dget_space(ds.get()), H5Sclose);
  if (H5Sget_simple_extent_ndims(space.get()) != 1) fail(name, "is not one-dimensional");
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  const std::size_t width = H5Tget_size(type.get());
  std::string packed(static_cast<std::size_t>(std::max<hssize_t>(count, 0)) * width, '\0');
  if (count > 0 && H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()) < 0)
    fail(name, "cannot be read (" + QuietErrors::messages() + ")");
  std::vector<std::string> out;
  for (hssize_t k = 0; k < count; ++k)
    out.push_back(trim_nul(packed.substr(static_cast<std::size_t>(k) * width, width)));
  return out;
}

// ---- H5StateFile -----------------------------------------------------------------------------

H5StateFile::H5StateFile(H5Handle file, H5Group root, bool writing)
    : file_(std::move(file)), root_(std::move(root)), writing_(writing) {}

H5StateFile H5StateFile::create(const std::filesystem::path& path) {
  const std::string p = path.string();
  H5Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  check(H5Pset_userblock(fcpl.get(), kUserBlock), "H5Pset_userblock", p);
  // The format of HDF5 1.10 and later (compact groups, checksummed metadata).
  H5Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST),
        "H5Pset_libver_bounds", p);
  H5Handle file(
      check_id(H5Fcreate(p.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), "H5Fcreate", p),
      H5Fclose);
  H5Handle root(check_id(H5Gopen2(file.get(), "/", H5P_DEFAULT), "H5Gopen2", p), H5Gclose);
  return H5StateFile(std::move(file), H5Group(std::move(root), p, "/"), true);
}

void H5StateFile::close() {
  const std::string p = root_.file();
  root_ = H5Group(H5Handle(), p, "/");
  if (file_.get() < 0) return;
  // HDF5 closes a file only when its last object is closed: a group still open would let it
  // write after the header below (its superblock's status flags, at the latest).
  if (H5Fget_obj_count(file_.get(), H5F_OBJ_ALL | H5F_OBJ_LOCAL) != 1)
    throw std::logic_error("H5StateFile::close: groups or datasets of " + p + " are still open");
  check(H5Fclose(file_.release()), "H5Fclose", p);
  if (!writing_) return;
  // The header: the file's size, and the checksum of every byte after the header's lines,
  // the user block's padding (NULs, after lines of a length known before the sum) included.
  std::error_code ec;
  const auto size = std::filesystem::file_size(p, ec);
  const std::size_t lines = header_lines(size, 0).size();
  std::uint64_t sum = kFnvOffset;
  for (std::size_t k = lines; k < kUserBlock; ++k) sum *= 1099511628211ull;  // h ^= 0, h *= p
  std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(kUserBlock));
  sum = fnv1a(f, sum);
  f.clear();
  std::string head = header_lines(size, sum);
  head.resize(kUserBlock, '\0');
  f.seekp(0);
  f.write(head.data(), static_cast<std::streamsize>(head.size()));
  f.close();
  if (ec || !f) throw WriteError("cannot write the header of " + p);
}

H5StateFile H5StateFile::open(const std::filesystem::path& path) {
  const std::string p = path.string();
  auto refuse = [&](const std::string& reason) { throw config::InputError(p, "", reason); };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) refuse("is a directory, not a checkpoint file");
  if (!std::filesystem::exists(path, ec)) refuse("no such file");
  if (!std::filesystem::is_regular_file(path, ec)) refuse("is not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  std::string head(kUserBlock, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (!head.starts_with(kHeaderTitle)) {
    const QuietErrors quiet;
    if (H5Fis_hdf5(p.c_str()) > 0) refuse("is an HDF5 file without a segmix header");
    refuse("is not an HDF5 file");
  }
  if (head.size() < kUserBlock)
    refuse(fmt::format("is truncated: it has {} bytes, fewer than its {}-byte header", size,
                       kUserBlock));
  // "size N\nfnv1a64 X\n" after the title, exactly as header_lines writes them
  std::istringstream fields(head.substr(kHeaderTitle.size()));
  std::string size_key, sum_key;
  std::uintmax_t written = 0;
  std::uint64_t sum = 0;
  fields >> size_key >> written >> sum_key >> std::hex >> sum;
  const std::size_t lines = header_lines(written, sum).size();
  if (!fields || head.compare(0, lines, header_lines(written, sum)) != 0)
    refuse("is damaged: its segmix header cannot be read");
  if (size < written)
    refuse(
        fmt::format("is truncated: it has {} bytes of the {} it was written with", size, written));
  if (size > written)
    refuse(
        fmt::format("has {} bytes after the end of the {} it was written with: the file was "
                    "changed after it was written",
                    size - written, written));
  in.clear();
  in.seekg(static_cast<std::streamoff>(lines));
  const std::uint64_t computed = fnv1a(in, kFnvOffset);
  if (computed != sum)
    refuse(
        fmt::format("is damaged: its contents do not match the checksum of its header "
                    "(fnv1a64 {:016x}, computed {:016x})",
                    sum, computed));
  const QuietErrors quiet;
  H5Handle file(H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file.get() < 0) refuse("cannot be opened by HDF5 (" + QuietErrors::messages() + ")");
  H5Handle root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose);
  if (root.get() < 0) refuse("its root group cannot be opened (" + QuietErrors::messages() + ")");
  return H5StateFile(std::move(file), H5Group(std::move(root), p, "/"), false);
}

}  // namespace segmix::io
