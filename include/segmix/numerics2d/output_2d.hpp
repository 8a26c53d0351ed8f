#pragma once
// Output of a 2D run (rank 0 only): the transient file of io/transient_file.hpp (layout in
// docs/output.md: /grid/{x,y}{,_edges}, /series/{t,yR,mass}, /profiles/{t,c} with c of shape
// [n_t, n_y, n_x]) with its XDMF beside it, published at every output time; root attributes
// kind = "run2d", x_boundary, and at the end status, mass_drift, ranks and the CVODE counts.

#include <filesystem>
#include <span>

#include "segmix/config/case.hpp"
#include "segmix/io/transient_file.hpp"
#include "segmix/numerics2d/continuum_2d.hpp"

namespace segmix::numerics2d {

class Transient2DFiles {
 public:
  Transient2DFiles(const std::filesystem::path& h5_path, const config::Case& c, const Grid2D& grid);
  void append(double t, std::span<const double> c, double yR, double mass);
  /// Final attributes (status "complete", "failed: ..." or "interrupted by signal N"), close and
  /// publish the HDF5 file and its XDMF file.
  void finish(const Transient2DOutcome& r);
  /// Output times published so far (io::TransientFile::published_rows).
  std::size_t published_rows() const { return file_.published_rows(); }

 private:
  io::TransientFile file_;
};

}  // namespace segmix::numerics2d
