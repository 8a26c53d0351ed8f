#pragma once
// DemSource: a DEM run seen from outside the engine that produced it, as frames of particles in
// time order plus the run's time series and interval-averaged profiles (docs/scale.md,
// "Bringing the results back"). LAMMPS and LIGGGHTS dumps implement it (io/dump_reader.hpp);
// segmix's own DEM HDF5 file can too. The comparison's compare::DemRecord is meant to be filled
// from any DemSource (yR and MSD_z from the frames, the series and profiles as read). SI units.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace segmix::io {

/// One frame. Columns the source does not hold are empty (image flags); the others have size().
struct DemFrame {
  std::int64_t step = 0;                                   // -, the engine's step number
  double time = std::numeric_limits<double>::quiet_NaN();  // s, NaN when the source has no dt
  std::array<double, 6> box{};                             // m, xlo xhi ylo yhi zlo zhi
  std::vector<std::int64_t> id;
  std::vector<std::int32_t> type;        // -, the engine's particle type
  std::vector<std::int32_t> species;     // -, 0 sinking, 1 rising (from the type map)
  std::vector<double> radius;            // m
  std::vector<double> x, y, z;           // m
  std::vector<double> vx, vy, vz;        // m/s
  std::vector<std::int32_t> ix, iy, iz;  // -, periodic images crossed (empty when absent)

  std::size_t size() const noexcept { return id.size(); }
  bool has_images() const noexcept { return !ix.empty(); }
};

/// Named columns of equal length, e.g. step, t, wall_y, wall_pressure, bottom_pressure.
struct DemSeries {
  std::string source;  // the file it was read from, for messages
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  // columns[k] belongs to names[k]

  bool empty() const noexcept { return names.empty(); }
  /// The column called `name`, or nullptr.
  const std::vector<double>* find(const std::string& name) const;
};

/// Interval-averaged profiles on bins in y: rows of bin_y.size() values per interval.
struct DemProfiles {
  std::vector<std::int64_t> step;  // -, step at the end of each interval
  std::vector<double> bin_y;       // m, bin centres
  std::vector<double> c;           // -, volume fraction of the rising species (NaN when empty)
  std::vector<double> ux;          // m/s, mass-weighted streamwise velocity (NaN when empty)

  bool empty() const noexcept { return step.empty(); }
};

class DemSource {
 public:
  virtual ~DemSource() = default;
  /// Read the next frame into `frame`; false after the last one.
  virtual bool next(DemFrame& frame) = 0;
  /// The run's wall-height and pressure series (empty when the run wrote none).
  virtual const DemSeries& series() const = 0;
  /// The run's own interval-averaged profiles (empty when the run wrote none).
  virtual const DemProfiles& profiles() const = 0;
  /// What the source reads, for messages.
  virtual std::string describe() const = 0;
  /// Where the frame last read begins ("FILE:LINE" for a text file), for messages about it.
  virtual std::string where() const { return describe(); }
};

}  // namespace segmix::io
