#include "segmix/io/transient_file.hpp"

#include <algorithm>

#include "segmix/io/schema.hpp"
#include "segmix/io/xdmf.hpp"

namespace segmix::io {

std::vector<double> uniform_edges(std::size_t n, double h) {
  std::vector<double> e(n + 1);
  for (std::size_t i = 0; i <= n; ++i) e[i] = h * static_cast<double>(i) / static_cast<double>(n);
  return e;
}

std::vector<double> centres_of(std::span<const double> edges) {
  std::vector<double> c(edges.size() - 1);
  for (std::size_t i = 0; i < c.size(); ++i) c[i] = 0.5 * (edges[i] + edges[i + 1]);
  return c;
}

TransientFile::TransientFile(const std::filesystem::path& path, std::string_view kind,
                             const std::string& case_toml, TransientGrid grid)
    : grid_(std::move(grid)), out_(path), h5_(out_.temporary_path()) {
  write_provenance(h5_, kind, case_toml);
  write_field(h5_, "/grid/y", centres_of(grid_.y_edges));
  write_field(h5_, "/grid/y_edges", grid_.y_edges);
  const auto ny = static_cast<hsize_t>(grid_.y_edges.size() - 1);
  std::vector<hsize_t> row{ny};
  if (grid_.x_edges) {
    write_field(h5_, "/grid/x", centres_of(*grid_.x_edges));
    write_field(h5_, "/grid/x_edges", *grid_.x_edges);
    row.push_back(static_cast<hsize_t>(grid_.x_edges->size() - 1));
    mass_ = growing_field(h5_, "/series/mass", {});
  }
  series_t_ = growing_field(h5_, "/series/t", {});
  yR_ = growing_field(h5_, "/series/yR", {});
  profiles_t_ = growing_field(h5_, "/profiles/t", {});
  // In 2D a row is n_y * n_x doubles already: one output time per chunk.
  c_ = growing_field(h5_, "/profiles/c", row, grid_.x_edges ? 1 : 64);
}

void TransientFile::attribute(const std::string& name, const std::string& value) {
  h5_.attribute("/", name, value);
}

void TransientFile::append(double t, std::span<const double> c, double yR,
                           std::optional<double> mass) {
  series_t_.append(std::span(&t, 1));
  profiles_t_.append(std::span(&t, 1));
  c_.append(c);
  yR_.append(std::span(&yR, 1));
  if (mass) mass_.append(std::span(&*mass, 1));
  times_.push_back(t);
  h5_.flush();
  // The rows' own bytes, not the file's size: HDF5 allocates whole chunks (64 output times of
  // a 1D profile), so the size grows in steps that would hold a copy back for a chunk.
  pending_bytes_ += (c.size() + 3 + (mass ? 1 : 0)) * sizeof(double);
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - published_at_).count();
  if (published_rows_ == 0 ||
      static_cast<double>(pending_bytes_) >=
          kPublishGrowth * static_cast<double>(published_bytes_) ||
      waited >= std::max(kPublishAfter, 10.0 * copy_seconds_)) {
    published_bytes_ = std::filesystem::file_size(out_.temporary_path());
    pending_bytes_ = 0;
    publish_rows();
  }
}

void TransientFile::publish_rows() {
  const auto start = std::chrono::steady_clock::now();
  out_.publish_copy();
  published_rows_ = times_.size();
  ++publications_;
  publish_xdmf(published_rows_);
  published_at_ = std::chrono::steady_clock::now();
  copy_seconds_ = std::chrono::duration<double>(published_at_ - start).count();
}

void TransientFile::finish(const std::string& status, const Numbers& numbers) {
  h5_.attribute("/", "status", status);
  write_scalars(h5_, numbers);
  for (auto* d : {&series_t_, &yR_, &mass_, &profiles_t_, &c_}) d->close();
  h5_.close();
  out_.publish();
  published_rows_ = times_.size();
  ++publications_;
  publish_xdmf(published_rows_);
}

void TransientFile::publish_xdmf(std::size_t rows) const {
  // A 1D profile is drawn as a column a tenth of the depth wide (it has no width).
  XdmfMesh mesh{grid_.y_edges.size() - 1, grid_.y_edges.back(), 1, grid_.y_edges.back() / 10.0};
  if (grid_.x_edges) {
    mesh.n_x = grid_.x_edges->size() - 1;
    mesh.width = grid_.x_edges->back();
  }
  const std::vector<std::string> timed{"/profiles/c"};
  write_xdmf(out_.target(), mesh, std::span(times_).first(rows), timed, {}, rows);
}

}  // namespace segmix::io
