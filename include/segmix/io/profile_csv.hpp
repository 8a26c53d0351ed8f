#pragma once
// Concentration profiles as CSV: "y,c" with a header line, y in m, c in [0, 1]; lines starting
// with '#' are comments (the writer puts the provenance and the units there). The reader is
// strict: every row is exactly two comma-separated numbers (a field is a number whole, "0.2abc"
// is not), y increases strictly; an optional header is a first row of two non-numbers.

#include <filesystem>
#include <span>
#include <vector>

namespace segmix::io {

struct Profile {
  std::vector<double> y;  // m, strictly increasing
  std::vector<double> c;  // -, in [0, 1]
};

/// Read a profile; throws config::InputError naming the file, the line and the reason.
Profile read_profile_csv(const std::filesystem::path& path);

/// Fail unless the profile lies inside the bed 0 <= y <= height and reaches within its largest
/// row spacing of both walls (interpolate() extends it constantly beyond its ends); throws
/// config::InputError naming `path`.
void check_profile_extent(const Profile& p, double height, const std::filesystem::path& path);

/// Write "y,c" rows to `path` atomically (temporary file, then rename).
void write_profile_csv(const std::filesystem::path& path, std::span<const double> y,
                       std::span<const double> c);

/// Linear interpolation of `p` at `y` (constant beyond its ends).
double interpolate(const Profile& p, double y);

}  // namespace segmix::io
