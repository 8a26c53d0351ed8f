#pragma once
// The HDF5 file of a transient continuum run (`segmix run`, 1D and 2D) and its XDMF beside it,
// in the layout of io/schema.hpp:
//   /grid/y, /grid/y_edges (and /grid/x, /grid/x_edges in 2D)
//   /series/t, /series/yR (and /series/mass in 2D)     one row per output time
//   /profiles/t (= /series/t), /profiles/c [n_t, n_y(, n_x)]
// The rows are published as they are appended: the file is written under a temporary name and
// a copy is renamed onto the target (io::AtomicOutput::publish_copy), with the XDMF listing the
// rows published. A user can open a long run while it goes; a killed run leaves every output
// time published. A copy costs the whole file, so publishing every row would make a run of N
// rows cost O(N^2) (a tiny output interval took minutes per second of run): a row is published
// when it is the first, when the rows since the last copy hold at least kPublishGrowth of the
// published size in bytes (so the bytes copied stay below (1 + 1/kPublishGrowth) times the final
// size), or when kPublishAfter seconds and ten times the last copy's duration have passed since
// it (so a slow run stays live, at most a tenth of its time copying). finish() writes the final
// attributes (status says where a failed run stopped) and publishes the file for the last
// time. A failed write throws io::WriteError; the target then keeps its last published copy
// (published_rows() output times).

#include <chrono>
#include <cstdint>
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
  /// Copies published so far (finish's included).
  std::size_t publications() const noexcept { return publications_; }

  static constexpr double kPublishGrowth = 0.1;  // -, growth of the file that forces a copy
  static constexpr double kPublishAfter = 1.0;   // s, the longest a slow run waits for a copy

 private:
  void publish_rows();
  void publish_xdmf(std::size_t rows) const;
  TransientGrid grid_;
  AtomicOutput out_;
  H5Writer h5_;
  H5GrowingDataset series_t_, yR_, mass_, profiles_t_, c_;
  std::vector<double> times_;
  std::size_t published_rows_ = 0;
  std::size_t publications_ = 0;
  std::uintmax_t published_bytes_ = 0;                  // size of the last published copy
  std::uintmax_t pending_bytes_ = 0;                    // bytes of the rows appended since
  std::chrono::steady_clock::time_point published_at_;  // when it was published
  double copy_seconds_ = 0.0;                           // how long that copy took
};

/// Cell edges 0, h/n, ..., h of n uniform cells on [0, h].
std::vector<double> uniform_edges(std::size_t n, double h);
/// Midpoints of consecutive edges.
std::vector<double> centres_of(std::span<const double> edges);

}  // namespace segmix::io
