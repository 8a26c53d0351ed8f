#pragma once
// The HDF5 file of a transient continuum run (`segmix run`, 1D and 2D) and its XDMF beside it,
// in the layout of io/schema.hpp:
//   /grid/y, /grid/y_edges (and /grid/x, /grid/x_edges in 2D)
//   /series/t, /series/yR (and /series/mass in 2D)     one row per output time
//   /profiles/t (= /series/t), /profiles/c [n_t, n_y(, n_x)]
// Every row is published as it is appended: the file is written under a temporary name and a
// copy is renamed onto the target after each row (io::AtomicOutput::publish_copy), with the XDMF
// listing the rows so far. A user can open a long run while it goes; a killed run leaves every
// completed output time. finish() writes the final attributes (status says where a failed run
// stopped) and publishes the file for the last time. A failed write throws io::WriteError; the
// target then keeps its last published copy (published_rows() output times).

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "segmix/io/atomic_output.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::io {

struct TransientGrid {
  std::vector<double> y_edges;                 // m, n_y + 1 increasing
  std::optional<std::vector<double>> x_edges;  // m, n_x + 1 increasing (2D)
};

class TransientFile {
 public:
  /// kind: "run" or "run2d"; case_toml: the resolved case; extra root attributes follow.
  TransientFile(const std::filesystem::path& path, std::string_view kind,
                const std::string& case_toml, TransientGrid grid);
  /// Root string attribute written at once (e.g. the 2D x boundary).
  void attribute(const std::string& name, const std::string& value);
  /// One output time: c has n_y (n_y * n_x, row-major in y) values; mass only in 2D.
  void append(double t, std::span<const double> c, double yR, std::optional<double> mass = {});
  /// Final root attributes (status, numbers), close, publish the file and its XDMF.
  void finish(const std::string& status,
              const std::vector<std::pair<std::string, double>>& numbers);
  /// Output times whose copy reached the target (what a reader has if a later write fails).
  std::size_t published_rows() const noexcept { return published_rows_; }

 private:
  void publish_xdmf() const;
  TransientGrid grid_;
  AtomicOutput out_;
  H5Writer h5_;
  H5GrowingDataset series_t_, yR_, mass_, profiles_t_, c_;
  std::vector<double> times_;
  std::size_t published_rows_ = 0;
};

/// Cell edges 0, h/n, ..., h of n uniform cells on [0, h].
std::vector<double> uniform_edges(std::size_t n, double h);
/// Midpoints of consecutive edges.
std::vector<double> centres_of(std::span<const double> edges);

}  // namespace segmix::io
