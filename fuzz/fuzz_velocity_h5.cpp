// Fuzz target: the 2D velocity-file reader, HDF5 form (numerics2d::velocity_of: datasets /u and
// optional /v of shape [ny, nx] = [3, 4] on the grid of fuzz_velocity.hpp).
//
// What is fuzzed is segmix's reader, not libhdf5's byte parser. libhdf5 1.10 (Debian 12 ships
// 1.10.8) is not robust against corrupted files: on some it reads through a null pointer inside
// H5Lexists (H5F__accum_read), on others it mallocs sizes read from the file. segmix cannot fix
// that: it opens the file with H5Fopen and can only check what the library hands back. Feeding
// raw bytes as the file fuzzes libhdf5 and stops at its first crash. Here the bytes describe a
// VALID file instead, which the target writes with the HDF5 C API before running the reader, so
// the reader's own checks meet every object kind, type, byte order, shape, storage layout and
// value a valid file can hold.
//
// Contract, checked against the description:
//   accepted exactly when /u, and /v unless it is absent (then v = 0), is after soft links a
//   numeric dataset of rank 2 and shape [3, 4] whose every value, as a double, is finite and at
//   most DBL_MAX / 2 in magnitude (a face takes the mean of two cells); the face velocities are
//   then the means of the cells written (walled x: a wall face takes its one cell; v = 0 on the
//   y walls), exactly for float64, float32 and int32, to one rounding for int64 (libhdf5 rounds
//   big integers itself); otherwise a config::InputError naming the file.
//
// Encoding: the bytes are read in order and a byte past the end reads as 0, so every input is a
// description (scripts/fuzz.sh writes seeds in it).
//   format % 2: the earliest file format, or the latest (other object headers and groups).
//   Then for each object of /u, /v, /w, /grid/u (the last in the group /grid), in turn:
//     kind % 4: absent, dataset, group, soft link to (next % 5) /u, /v, /w, /grid/u or /grid.
//     A dataset:
//       type % 10: float64, float32, int32, int64 (each little- then big-endian in the file),
//                  an 8-byte string, a variable-length string;
//       shape % 8: [3, 4] (the grid), [4, 3], [12], scalar, null (no element), or (5-7) a rank
//                  next % 4 with each dimension next % 6;
//       layout % 4: contiguous, compact, chunked (each chunk dimension next % (dim + 1) + 1,
//                   at most dim), or chunked with unlimited maximum dimensions (the chunk may
//                   exceed dim), shuffle and deflate (a scalar is contiguous or compact, a null
//                   dataset contiguous);
//       fill % 2 (numbers only): the values are written, or they are not and every element
//                 reads as the fill value (one value follows);
//       each value: a tag byte; tag < 0x80 picks from the special values (0, +-1, NaN, +-inf,
//                 DBL_MAX / 2 and the next double up, the largest and a subnormal, ...), else
//                 the element's raw bytes follow (any bit pattern); strings: a text by tag.
//     A dataset or group: attributes count % 3, each a name (next % 3, repeats skipped) and a
//     double (next even, a value as above) or string value.

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "fuzz_velocity.hpp"
#include "segmix/io/hdf5_writer.hpp"

namespace {

using segmix::fuzz::require;
using segmix::io::H5Handle;

// The fuzz input, read in order; past its end every byte is 0.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  unsigned next() { return pos_ < size_ ? data_[pos_++] : 0U; }
  unsigned pick(unsigned n) { return next() % n; }
  template <class T>
  T raw() {
    std::array<unsigned char, sizeof(T)> b{};
    for (auto& x : b) x = static_cast<unsigned char>(next());
    T v;
    std::memcpy(&v, b.data(), sizeof v);
    return v;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

constexpr double kDMax = std::numeric_limits<double>::max();
constexpr double kDInf = std::numeric_limits<double>::infinity();
constexpr float kFInf = std::numeric_limits<float>::infinity();

// Values at the reader's boundaries: its limit DBL_MAX / 2 (numerics2d/continuum_2d.cpp) and the
// next double above it, the ends of each type, NaN, infinities, subnormals.
template <class T>
constexpr auto specials() {
  if constexpr (std::is_same_v<T, double>) {
    return std::array<double, 14>{0.0,    1.0,      -1.0,        0.1,
                                  -2.5e3, 1e300,    -0.0,        NAN,
                                  kDInf,  -kDInf,   0.5 * kDMax, 0x1.0000000000001p1023,
                                  kDMax,  0x1p-1074};
  } else if constexpr (std::is_same_v<T, float>) {
    return std::array<float, 10>{0.0F, 1.0F,  -1.0F,  0.1F,    -2.5e3F,
                                 NAN,  kFInf, -kFInf, FLT_MAX, 0x1p-149F};
  } else {
    return std::array<T, 7>{0,
                            1,
                            -1,
                            7,
                            std::numeric_limits<T>::max(),
                            std::numeric_limits<T>::min(),
                            static_cast<T>(1.0e9)};
  }
}

const std::array<const char*, 5> kTexts = {"0.1", "nan", "1e400", "", "3"};
const std::array<const char*, 3> kAttributeNames = {"unit", "description", "u"};
constexpr std::size_t kFixedString = 8;  // bytes of the fixed-length string type

enum class Kind { Absent, Dataset, Group, SoftLink };
enum class Type { F64, F32, I32, I64, FixedString, VarString };
enum class Layout { Contiguous, Compact, Chunked, ChunkedUnlimitedDeflate };
enum class Space { Simple, Scalar, Null };

struct Attribute {
  const char* name;
  bool is_double;
  double value;
  const char* text;
};

struct Dataset {
  Type type = Type::F64;
  bool big_endian = false;
  Space space = Space::Simple;
  std::vector<hsize_t> dims;
  Layout layout = Layout::Contiguous;
  std::vector<hsize_t> chunk;
  bool written = true;
  std::vector<unsigned char> data;  // numbers and fixed strings: native elements, in order
  std::vector<unsigned char> fill;  // the fill value (native) when not written
  std::vector<const char*> texts;   // variable-length strings
  std::vector<double> as_double;    // numbers: each element as the reader must read it

  bool numeric() const { return type != Type::FixedString && type != Type::VarString; }
  hsize_t elements() const {
    if (space == Space::Null) return 0;
    return std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
  }
};

struct Object {
  Kind kind = Kind::Absent;
  unsigned target = 0;  // soft link: index into kPaths
  Dataset dataset;
  std::vector<Attribute> attributes;
};

constexpr unsigned kObjects = 4;
const std::array<const char*, kObjects + 1> kPaths = {"/u", "/v", "/w", "/grid/u", "/grid"};

template <class T>
T value(Bytes& in) {
  constexpr auto table = specials<T>();
  const unsigned tag = in.next();
  return tag < 0x80 ? table[tag % table.size()] : in.raw<T>();
}

template <class T>
void append(std::vector<unsigned char>& bytes, T v) {
  const auto* p = reinterpret_cast<const unsigned char*>(&v);
  bytes.insert(bytes.end(), p, p + sizeof v);
}

// One numeric element of type T: its native bytes into `bytes`, its double into `as_double`.
template <class T>
void numeric_element(Bytes& in, std::vector<unsigned char>& bytes, std::vector<double>& as_double) {
  const T v = value<T>(in);
  append(bytes, v);
  as_double.push_back(static_cast<double>(v));
}

void element(Bytes& in, Dataset& d, std::vector<unsigned char>& bytes) {
  switch (d.type) {
    case Type::F64:
      return numeric_element<double>(in, bytes, d.as_double);
    case Type::F32:
      return numeric_element<float>(in, bytes, d.as_double);
    case Type::I32:
      return numeric_element<std::int32_t>(in, bytes, d.as_double);
    case Type::I64:
      return numeric_element<std::int64_t>(in, bytes, d.as_double);
    case Type::FixedString: {
      std::array<char, kFixedString> s{};
      std::strncpy(s.data(), kTexts[in.pick(kTexts.size())], s.size());
      bytes.insert(bytes.end(), s.begin(), s.end());
      return;
    }
    case Type::VarString:
      d.texts.push_back(kTexts[in.pick(kTexts.size())]);
      return;
  }
}

Dataset decode_dataset(Bytes& in) {
  Dataset d;
  const unsigned type = in.pick(10);
  d.type = type < 8 ? static_cast<Type>(type / 2) : static_cast<Type>(type - 4);
  d.big_endian = type < 8 && type % 2 == 1;
  switch (in.pick(8)) {
    case 0:
      d.dims = {3, 4};
      break;
    case 1:
      d.dims = {4, 3};
      break;
    case 2:
      d.dims = {12};
      break;
    case 3:
      d.space = Space::Scalar;
      break;
    case 4:
      d.space = Space::Null;
      break;
    default:
      d.dims.resize(in.pick(4));
      for (auto& n : d.dims) n = in.pick(6);
      if (d.dims.empty()) d.space = Space::Scalar;
  }
  d.layout = static_cast<Layout>(in.pick(4));
  // Chunked storage needs a simple dataspace, compact storage one with a size.
  if (d.space != Space::Simple && d.layout != Layout::Compact) d.layout = Layout::Contiguous;
  if (d.space == Space::Null) d.layout = Layout::Contiguous;
  const bool unlimited =
      d.layout == Layout::ChunkedUnlimitedDeflate ||
      (d.layout == Layout::Chunked && std::find(d.dims.begin(), d.dims.end(), 0) != d.dims.end());
  if (d.layout == Layout::Chunked || d.layout == Layout::ChunkedUnlimitedDeflate) {
    if (unlimited) d.layout = Layout::ChunkedUnlimitedDeflate;
    for (const hsize_t n : d.dims) d.chunk.push_back(in.pick(static_cast<unsigned>(n) + 1) + 1);
    if (!unlimited)
      for (std::size_t k = 0; k < d.dims.size(); ++k) d.chunk[k] = std::min(d.chunk[k], d.dims[k]);
  }
  d.written = !(d.numeric() && in.pick(2) == 1);
  if (d.written) {
    for (hsize_t k = 0; k < d.elements(); ++k) element(in, d, d.data);
  } else {
    element(in, d, d.fill);
    d.as_double.assign(d.elements(), d.as_double.empty() ? 0.0 : d.as_double.front());
  }
  return d;
}

std::vector<Attribute> decode_attributes(Bytes& in) {
  std::vector<Attribute> attributes;
  for (unsigned n = in.pick(3), k = 0; k < n; ++k) {
    Attribute a{kAttributeNames[in.pick(kAttributeNames.size())], in.pick(2) == 0, 0.0, ""};
    if (a.is_double)
      a.value = value<double>(in);
    else
      a.text = kTexts[in.pick(kTexts.size())];
    bool repeat = false;
    for (const auto& b : attributes) repeat = repeat || std::strcmp(a.name, b.name) == 0;
    if (!repeat) attributes.push_back(a);
  }
  return attributes;
}

// --- writing the described file (every HDF5 call must succeed: a failure is a harness bug) ----

hid_t made(hid_t id, const char* what) {
  require(id >= 0, what);
  return id;
}
void done(herr_t status, const char* what) { require(status >= 0, what); }

H5Handle string_type(std::size_t size) {
  H5Handle t(made(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
  done(H5Tset_size(t.get(), size), "H5Tset_size");
  return t;
}

// The element type in memory (native) and in the file (with the described byte order).
H5Handle memory_type(const Dataset& d) {
  switch (d.type) {
    case Type::F64:
      return H5Handle(H5Tcopy(H5T_NATIVE_DOUBLE), H5Tclose);
    case Type::F32:
      return H5Handle(H5Tcopy(H5T_NATIVE_FLOAT), H5Tclose);
    case Type::I32:
      return H5Handle(H5Tcopy(H5T_NATIVE_INT32), H5Tclose);
    case Type::I64:
      return H5Handle(H5Tcopy(H5T_NATIVE_INT64), H5Tclose);
    case Type::FixedString:
      return string_type(kFixedString);
    case Type::VarString:
      return string_type(H5T_VARIABLE);
  }
  return {};
}
H5Handle file_type(const Dataset& d) {
  H5Handle t = memory_type(d);
  if (d.numeric()) done(H5Tset_order(t.get(), d.big_endian ? H5T_ORDER_BE : H5T_ORDER_LE), "order");
  return t;
}

H5Handle dataspace(const Dataset& d) {
  if (d.space == Space::Null) return H5Handle(made(H5Screate(H5S_NULL), "null space"), H5Sclose);
  if (d.space == Space::Scalar)
    return H5Handle(made(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  std::vector<hsize_t> max = d.dims;
  if (d.layout == Layout::ChunkedUnlimitedDeflate) max.assign(d.dims.size(), H5S_UNLIMITED);
  return H5Handle(made(H5Screate_simple(static_cast<int>(d.dims.size()), d.dims.data(), max.data()),
                       "simple space"),
                  H5Sclose);
}

H5Handle create_dataset(hid_t file, const char* path, const Dataset& d) {
  H5Handle dcpl(made(H5Pcreate(H5P_DATASET_CREATE), "dcpl"), H5Pclose);
  switch (d.layout) {
    case Layout::Contiguous:
      break;
    case Layout::Compact:
      done(H5Pset_layout(dcpl.get(), H5D_COMPACT), "compact");
      break;
    case Layout::ChunkedUnlimitedDeflate:
      done(H5Pset_shuffle(dcpl.get()), "shuffle");
      done(H5Pset_deflate(dcpl.get(), 1), "deflate");
      [[fallthrough]];
    case Layout::Chunked:
      done(H5Pset_chunk(dcpl.get(), static_cast<int>(d.chunk.size()), d.chunk.data()), "chunk");
      break;
  }
  const H5Handle mem = memory_type(d), stored = file_type(d), space = dataspace(d);
  if (!d.written) done(H5Pset_fill_value(dcpl.get(), mem.get(), d.fill.data()), "fill value");
  H5Handle ds(
      made(H5Dcreate2(file, path, stored.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
           "H5Dcreate2"),
      H5Dclose);
  if (d.written && d.elements() > 0) {
    const void* buf = d.type == Type::VarString ? static_cast<const void*>(d.texts.data())
                                                : static_cast<const void*>(d.data.data());
    done(H5Dwrite(ds.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf), "H5Dwrite");
  }
  return ds;
}

void write_attributes(hid_t object, const std::vector<Attribute>& attributes) {
  const H5Handle scalar(made(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  for (const auto& a : attributes) {
    const H5Handle type =
        a.is_double ? H5Handle(H5Tcopy(H5T_NATIVE_DOUBLE), H5Tclose) : string_type(kFixedString);
    std::array<char, kFixedString> text{};
    std::strncpy(text.data(), a.text, text.size());
    const H5Handle attr(
        made(H5Acreate2(object, a.name, type.get(), scalar.get(), H5P_DEFAULT, H5P_DEFAULT),
             "H5Acreate2"),
        H5Aclose);
    done(H5Awrite(attr.get(), type.get(),
                  a.is_double ? static_cast<const void*>(&a.value)
                              : static_cast<const void*>(text.data())),
         "H5Awrite");
  }
}

void write_file(const std::filesystem::path& path, bool latest_format,
                const std::array<Object, kObjects>& objects) {
  H5Handle fapl(made(H5Pcreate(H5P_FILE_ACCESS), "fapl"), H5Pclose);
  if (latest_format)
    done(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), "libver");
  H5Handle file(made(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), "H5Fcreate"),
                H5Fclose);
  if (objects[3].kind != Kind::Absent) {
    done(H5Gclose(
             made(H5Gcreate2(file.get(), "/grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "/grid")),
         "H5Gclose");
  }
  for (unsigned k = 0; k < kObjects; ++k) {
    const Object& o = objects[k];
    H5Handle created;
    switch (o.kind) {
      case Kind::Absent:
        break;
      case Kind::Dataset:
        created = create_dataset(file.get(), kPaths[k], o.dataset);
        break;
      case Kind::Group:
        created =
            H5Handle(made(H5Gcreate2(file.get(), kPaths[k], H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                          "H5Gcreate2"),
                     H5Gclose);
        break;
      case Kind::SoftLink:
        done(H5Lcreate_soft(kPaths[o.target], file.get(), kPaths[k], H5P_DEFAULT, H5P_DEFAULT),
             "H5Lcreate_soft");
        break;
    }
    if (created.get() >= 0) write_attributes(created.get(), o.attributes);
  }
}

// --- the oracle -------------------------------------------------------------------------------

// The dataset a path names after soft links; nullptr for a group, nothing or a link cycle.
const Dataset* dataset_at(const std::array<Object, kObjects>& objects, unsigned k, int hops = 0) {
  if (k >= kObjects || hops > static_cast<int>(kObjects)) return nullptr;  // /grid, a cycle
  const Object& o = objects[k];
  if (o.kind == Kind::SoftLink) return dataset_at(objects, o.target, hops + 1);
  return o.kind == Kind::Dataset ? &o.dataset : nullptr;
}

bool acceptable(const Dataset* d) {
  if (d == nullptr || !d->numeric() || d->space != Space::Simple ||
      d->dims != std::vector<hsize_t>{3, 4})
    return false;
  for (const double x : d->as_double)
    if (!(std::fabs(x) <= 0.5 * kDMax)) return false;
  return true;
}

// The face value `got` against the mean of cells a and b; int64 cells may differ from the
// description by one rounding (libhdf5 converts them itself).
void require_face(double got, double a, double b, bool rounded, const char* what) {
  const double want = 0.5 * (a + b);
  const double tol = rounded ? std::ldexp(std::fabs(a) + std::fabs(b), -51) : 0.0;
  require(std::fabs(got - want) <= tol, what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const bool latest_format = in.pick(2) == 1;
  std::array<Object, kObjects> objects;
  for (auto& o : objects) {
    o.kind = static_cast<Kind>(in.pick(4));
    if (o.kind == Kind::SoftLink) o.target = in.pick(kObjects + 1);
    if (o.kind == Kind::Dataset) o.dataset = decode_dataset(in);
    if (o.kind == Kind::Dataset || o.kind == Kind::Group) o.attributes = decode_attributes(in);
  }

  const segmix::fuzz::ScratchPath file(".h5");
  write_file(file.path(), latest_format, objects);
  const auto c = segmix::fuzz::velocity_case(file.path());
  const auto grid = segmix::numerics2d::grid_of(c);
  const auto faces = segmix::fuzz::read_velocity(c, grid);

  const Dataset* u = dataset_at(objects, 0);
  const Dataset* v = objects[1].kind == Kind::Absent ? nullptr : dataset_at(objects, 1);
  const bool accept = acceptable(u) && (objects[1].kind == Kind::Absent || acceptable(v));
  require(faces.has_value() == accept,
          accept ? "a valid /u (and /v) is accepted" : "an invalid /u or /v is rejected");
  if (!accept) return 0;
  const std::vector<double> zeros(grid.cells(), 0.0);
  const std::vector<double>& cu = u->as_double;
  const std::vector<double>& cv = v ? v->as_double : zeros;
  const bool u_rounded = u->type == Type::I64, v_rounded = v && v->type == Type::I64;
  const auto at = [&](const std::vector<double>& cells, long i, long j) {
    return cells[static_cast<std::size_t>(j * grid.nx + i)];
  };
  for (long j = 0; j < grid.ny; ++j) {
    for (long i = 0; i <= grid.nx; ++i) {
      // Walled x: a wall face takes its one cell (the mean of the cell with itself).
      const long w = i == 0 ? 0 : i - 1, e = i == grid.nx ? grid.nx - 1 : i;
      require_face(faces->u(i, j), at(cu, w, j), at(cu, e, j), u_rounded,
                   "u on an x-face is the mean of its cells");
    }
  }
  for (long j = 0; j <= grid.ny; ++j) {
    for (long i = 0; i < grid.nx; ++i) {
      const bool wall = j == 0 || j == grid.ny;
      require_face(faces->v(i, j), wall ? 0.0 : at(cv, i, j - 1), wall ? 0.0 : at(cv, i, j),
                   v_rounded, "v on a y-face is the mean of its cells, 0 on the walls");
    }
  }
  return 0;
}
