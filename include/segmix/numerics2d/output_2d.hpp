#pragma once
// Output of a 2D run (rank 0 only): an HDF5 file streamed as the run goes, and an XDMF file
// beside it so that ParaView (or VisIt) opens the time series directly.
//
//   /grid/x [nx], /grid/y [ny]   cell centres, m
//   /time   [nt]                 s
//   /c      [nt, ny, nx]         concentration of the rising species
//   /yR, /mass [nt]              segregation index, integral of c (m^2)
//   attributes on "/": case (resolved TOML), kind = "run2d", status, mass_drift, ranks, CVODE stats
//
// The XDMF file (<name>.xmf) holds one 2DRectMesh (VXVY geometry from /grid/x, /grid/y) per
// output time, with c a node-centred attribute read by hyperslab from /c. Both files are written
// under temporary names and renamed into place (io::AtomicOutput) when the run ends, also when
// it fails (then status says where it stopped).

#include <filesystem>
#include <span>

#include "segmix/config/case.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/numerics2d/continuum_2d.hpp"

namespace segmix::numerics2d {

class Transient2DFiles {
 public:
  Transient2DFiles(const std::filesystem::path& h5_path, const config::Case& c, const Grid2D& grid);
  void append(double t, std::span<const double> c, double yR, double mass);
  /// Final attributes, close and publish the HDF5 file, then write and publish the XDMF file.
  void finish(const Transient2DOutcome& r);
  /// "<h5 path without extension>.xmf".
  static std::filesystem::path xdmf_path(const std::filesystem::path& h5_path);

 private:
  Grid2D grid_;
  io::AtomicOutput out_;
  io::H5Writer h5_;
  io::H5GrowingDataset time_, c_, yR_, mass_;
  std::vector<double> times_;
};

/// XDMF 2 text for `times.size()` rows of /c in `h5_name` (a path relative to the .xmf).
std::string xdmf_text(const Grid2D& grid, std::span<const double> times,
                      const std::string& h5_name);

}  // namespace segmix::numerics2d
