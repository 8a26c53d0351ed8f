#pragma once
// VTK XML PolyData (.vtp) in binary form (appended raw data, UInt64 block headers) and
// ParaView collections (.pvd). Each .vtp carries its time as a FieldData array "TimeValue",
// which ParaView reads when the series is opened without the .pvd.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace segmix::io {

struct VtpArray {
  std::string name;
  int components = 1;
  std::vector<double> f64;        // Float64 values (components per point), or
  std::vector<std::int32_t> i32;  // Int32 values
};

struct VtpPiece {
  std::vector<double> points;  // m, x y z of each point
  /// Polygons as VTK lists (connectivity, end offsets). Empty: one vertex per point.
  std::vector<std::int64_t> poly_connectivity, poly_offsets;
  std::vector<VtpArray> point_data;
  std::vector<VtpArray> cell_data;
  std::size_t points_count() const { return points.size() / 3; }
};

/// Write `piece` at `time` (s) to `path` atomically.
void write_vtp(const std::filesystem::path& path, const VtpPiece& piece, double time);

struct PvdEntry {
  double time;       // s
  int part;          // block of the collection (0, 1, ...), named by part_names
  std::string file;  // relative to the .pvd
};
/// Write a ParaView collection of `entries` to `path` atomically.
void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries,
               const std::vector<std::string>& part_names);

}  // namespace segmix::io
