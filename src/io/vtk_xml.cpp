#include "segmix/io/vtk_xml.hpp"

#include <fmt/format.h>

#include <numeric>

#include "segmix/io/atomic_output.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::io {

namespace {

// The appended section: each array is a UInt64 byte count followed by its raw little-endian
// bytes; the XML header refers to it by the offset of that count.
class Appended {
 public:
  template <class T>
  std::size_t add(const std::vector<T>& v) {
    const std::size_t offset = bytes_.size();
    const std::uint64_t n = v.size() * sizeof(T);
    append(&n, sizeof n);
    append(v.data(), n);
    return offset;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void append(const void* p, std::size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

std::string array_xml(Appended& data, const VtpArray& a) {
  const bool f64 = !a.f64.empty() || a.i32.empty();
  const std::size_t values = f64 ? a.f64.size() : a.i32.size();
  const std::size_t offset = f64 ? data.add(a.f64) : data.add(a.i32);
  // NumberOfTuples is required in FieldData (VTK reads an empty array without it).
  return fmt::format(
      "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" NumberOfTuples=\"{}\" "
      "format=\"appended\" offset=\"{}\"/>\n",
      f64 ? "Float64" : "Int32", a.name, a.components,
      values / static_cast<std::size_t>(a.components), offset);
}

}  // namespace

void write_vtp(const std::filesystem::path& path, const VtpPiece& piece, double time) {
  const std::size_t n = piece.points_count();
  Appended data;
  std::string xml = fmt::format(
      "<?xml version=\"1.0\"?>\n<!-- {} -->\n"
      "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n<PolyData>\n",
      provenance_line());
  xml += "<FieldData>\n" + array_xml(data, {"TimeValue", 1, {time}, {}}) + "</FieldData>\n";
  const bool polys = !piece.poly_offsets.empty();
  xml += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfPolys=\"{}\">\n", n,
                     polys ? 0 : n, polys ? piece.poly_offsets.size() : 0);
  xml += "<Points>\n" + array_xml(data, {"Points", 3, piece.points, {}}) + "</Points>\n";
  xml += "<PointData>\n";
  for (const auto& a : piece.point_data) xml += array_xml(data, a);
  xml += "</PointData>\n<CellData>\n";
  for (const auto& a : piece.cell_data) xml += array_xml(data, a);
  xml += "</CellData>\n";
  // Int32 indices: 8 B per vertex instead of 16 (a snapshot has far fewer than 2^31 points).
  std::vector<std::int32_t> connectivity(piece.poly_connectivity.begin(),
                                         piece.poly_connectivity.end());
  std::vector<std::int32_t> offsets(piece.poly_offsets.begin(), piece.poly_offsets.end());
  if (!polys) {  // one vertex cell per point
    connectivity.resize(n);
    std::iota(connectivity.begin(), connectivity.end(), std::int32_t{0});
    offsets.resize(n);
    std::iota(offsets.begin(), offsets.end(), std::int32_t{1});
  }
  const std::size_t c_off = data.add(connectivity), o_off = data.add(offsets);
  xml += fmt::format(
      "<{0}>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"appended\" "
      "offset=\"{1}\"/>\n"
      "<DataArray type=\"Int32\" Name=\"offsets\" format=\"appended\" offset=\"{2}\"/>\n</{0}>\n",
      polys ? "Polys" : "Verts", c_off, o_off);
  xml += "</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
  publish_bytes(path, {xml, data.bytes(), "\n</AppendedData>\n</VTKFile>\n"});
}

void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries,
               const std::vector<std::string>& part_names) {
  std::string xml = fmt::format(
      "<?xml version=\"1.0\"?>\n<!-- {} -->\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
      "<Collection>\n",
      provenance_line());
  for (const auto& e : entries) {
    xml += fmt::format("<DataSet timestep=\"{:.17g}\" part=\"{}\" name=\"{}\" file=\"{}\"/>\n",
                       e.time, e.part, part_names.at(static_cast<std::size_t>(e.part)), e.file);
  }
  xml += "</Collection>\n</VTKFile>\n";
  publish_bytes(path, {xml});
}

}  // namespace segmix::io
