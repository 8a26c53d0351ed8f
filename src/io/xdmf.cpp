#include "segmix/io/xdmf.hpp"

#include <fmt/format.h>

#include "segmix/io/atomic_output.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::io {

namespace {

constexpr const char* kFloat = "NumberType=\"Float\" Precision=\"8\"";

// Cells of one output time, slowest axis first: "n_y n_x" (XDMF lists z y x).
std::string cell_dims(const XdmfMesh& m) { return fmt::format("{} {}", m.n_y, m.n_x); }

std::string geometry(const XdmfMesh& m) {
  const double dy = m.height / static_cast<double>(m.n_y);
  const double dx = m.width / static_cast<double>(m.n_x);
  return fmt::format(
      "    <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"2 {1} {2}\"/>\n"
      "    <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
      "     <DataItem Dimensions=\"3\" {0} Format=\"XML\">0 0 0</DataItem>\n"
      "     <DataItem Dimensions=\"3\" {0} Format=\"XML\">{3:.17g} {4:.17g} {3:.17g}</DataItem>\n"
      "    </Geometry>\n",
      kFloat, m.n_y + 1, m.n_x + 1, dx, dy);
}

std::string attribute(const std::string& h5, const XdmfMesh& m, std::string_view path,
                      const std::string& selection) {
  return fmt::format(
      "    <Attribute Name=\"{}\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      "     <DataItem Dimensions=\"{}\" {} Format=\"HDF\">{}:{}{}</DataItem>\n"
      "    </Attribute>\n",
      field(path).name(), cell_dims(m), kFloat, h5, path, selection);
}

// "|start:stride:count:dims" of row k of a [rows, n_y(, n_x)] dataset.
std::string row_selection(const XdmfMesh& m, std::size_t row, std::size_t rows) {
  if (m.n_x == 1 && rows > 0)  // depth profile: a rank-2 dataset
    return fmt::format("|{} 0:1 1:1 {}:{} {}", row, m.n_y, rows, m.n_y);
  return fmt::format("|{} 0 0:1 1 1:1 {} {}:{} {} {}", row, m.n_y, m.n_x, rows, m.n_y, m.n_x);
}

}  // namespace

std::string xdmf_text(const std::string& h5, const XdmfMesh& mesh, std::span<const double> times,
                      std::span<const std::string> timed, std::span<const std::string> steady,
                      std::size_t timed_rows) {
  std::string s =
      fmt::format("<?xml version=\"1.0\" ?>\n<!-- {} -->\n<Xdmf Version=\"3.0\">\n <Domain>\n",
                  provenance_line());
  auto grid = [&](std::string_view name, std::size_t row, const double* t) {
    std::string g = fmt::format("   <Grid Name=\"{}\" GridType=\"Uniform\">\n", name);
    if (t) g += fmt::format("    <Time Value=\"{:.17g}\"/>\n", *t);
    g += geometry(mesh);
    for (const auto& p : timed) g += attribute(h5, mesh, p, row_selection(mesh, row, timed_rows));
    for (const auto& p : steady) g += attribute(h5, mesh, p, "");
    return g + "   </Grid>\n";
  };
  if (times.empty()) {
    s += grid("profiles", 0, nullptr);
  } else {
    s += "  <Grid Name=\"profiles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t k = 0; k < times.size(); ++k) s += grid(fmt::format("t{}", k), k, &times[k]);
    s += "  </Grid>\n";
  }
  return s + " </Domain>\n</Xdmf>\n";
}

std::filesystem::path xdmf_path(const std::filesystem::path& h5_path) {
  auto p = h5_path;
  p.replace_extension(".xmf");
  return p;
}

void write_xdmf(const std::filesystem::path& h5_path, const XdmfMesh& mesh,
                std::span<const double> times, std::span<const std::string> timed,
                std::span<const std::string> steady, std::size_t timed_rows) {
  publish_bytes(xdmf_path(h5_path),
                {xdmf_text(h5_path.filename().string(), mesh, times, timed, steady, timed_rows)});
}

}  // namespace segmix::io
