#pragma once
// Concentration profiles as CSV: "y,c" with a header line, y in m, c in [0, 1]; lines starting
// with '#' are comments (the writer puts the provenance and the units there).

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

/// Write "y,c" rows to `path` atomically (temporary file, then rename).
void write_profile_csv(const std::filesystem::path& path, std::span<const double> y,
                       std::span<const double> c);

/// Linear interpolation of `p` at `y` (constant beyond its ends).
double interpolate(const Profile& p, double y);

}  // namespace segmix::io
