#include "segmix/numerics2d/output_2d.hpp"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

namespace segmix::numerics2d {

namespace {
std::vector<double> centres(long n, double (Grid2D::*at)(long) const, const Grid2D& g) {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) v[static_cast<std::size_t>(k)] = (g.*at)(k);
  return v;
}
}  // namespace

Transient2DFiles::Transient2DFiles(const std::filesystem::path& h5_path, const config::Case& c,
                                   const Grid2D& grid)
    : grid_(grid), out_(h5_path), h5_(out_.temporary_path()) {
  h5_.write("/grid/x", centres(grid.nx, &Grid2D::xc, grid));
  h5_.write("/grid/y", centres(grid.ny, &Grid2D::yc, grid));
  h5_.attribute("/grid/x", "units", std::string("m"));
  h5_.attribute("/grid/y", "units", std::string("m"));
  h5_.attribute("/", "case", c.resolved_toml);
  h5_.attribute("/", "kind", std::string("run2d"));
  h5_.attribute("/", "x_boundary", std::string(to_string(grid.x_boundary)));
  time_ = h5_.growing("/time", {});
  // One output time per chunk: a row is ny * nx doubles already.
  c_ = h5_.growing("/c", {static_cast<hsize_t>(grid.ny), static_cast<hsize_t>(grid.nx)}, 1);
  yR_ = h5_.growing("/yR", {});
  mass_ = h5_.growing("/mass", {});
}

void Transient2DFiles::append(double t, std::span<const double> c, double yR, double mass) {
  time_.append(std::span(&t, 1));
  c_.append(c);
  yR_.append(std::span(&yR, 1));
  mass_.append(std::span(&mass, 1));
  times_.push_back(t);
  h5_.flush();
}

std::filesystem::path Transient2DFiles::xdmf_path(const std::filesystem::path& h5_path) {
  auto p = h5_path;
  p.replace_extension(".xmf");
  return p;
}

void Transient2DFiles::finish(const Transient2DOutcome& r) {
  h5_.attribute("/", "status", r.failure ? "failed: " + *r.failure : std::string("complete"));
  h5_.attribute("/", "mass_drift", r.mass_drift);
  h5_.attribute("/", "ranks", static_cast<double>(r.ranks));
  h5_.attribute("/", "cvode_steps", static_cast<double>(r.stats.steps));
  h5_.attribute("/", "krylov_iterations", static_cast<double>(r.stats.lin_iters));
  h5_.close();
  out_.publish();

  const auto xmf = xdmf_path(out_.target());
  io::AtomicOutput x(xmf);
  {
    std::ofstream f(x.temporary_path());
    f << xdmf_text(grid_, times_, out_.target().filename().string());
    if (!f) throw std::runtime_error("cannot write " + x.temporary_path().string());
  }
  x.publish();
}

std::string xdmf_text(const Grid2D& g, std::span<const double> times, const std::string& h5) {
  const auto nt = times.size();
  std::string s =
      "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      "<Xdmf Version=\"2.0\">\n <Domain>\n"
      "  <Grid Name=\"c\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < nt; ++k) {
    s += fmt::format(
        "   <Grid Name=\"t{0}\" GridType=\"Uniform\">\n"
        "    <Time Value=\"{1:.17g}\"/>\n"
        "    <Topology TopologyType=\"2DRectMesh\" Dimensions=\"{2} {3}\"/>\n"
        "    <Geometry GeometryType=\"VXVY\">\n"
        "     <DataItem Dimensions=\"{3}\" NumberType=\"Float\" Precision=\"8\" "
        "Format=\"HDF\">{4}:/grid/x</DataItem>\n"
        "     <DataItem Dimensions=\"{2}\" NumberType=\"Float\" Precision=\"8\" "
        "Format=\"HDF\">{4}:/grid/y</DataItem>\n"
        "    </Geometry>\n"
        "    <Attribute Name=\"c\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"{2} {3}\" Type=\"HyperSlab\">\n"
        "      <DataItem Dimensions=\"3 3\" Format=\"XML\">{0} 0 0 1 1 1 1 {2} {3}</DataItem>\n"
        "      <DataItem Dimensions=\"{5} {2} {3}\" NumberType=\"Float\" Precision=\"8\" "
        "Format=\"HDF\">{4}:/c</DataItem>\n"
        "     </DataItem>\n"
        "    </Attribute>\n"
        "   </Grid>\n",
        k, times[k], g.ny, g.nx, h5, nt);
  }
  s += "  </Grid>\n </Domain>\n</Xdmf>\n";
  return s;
}

}  // namespace segmix::numerics2d
