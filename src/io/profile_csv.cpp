#include "segmix/io/profile_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <string_view>
#include <vector>

#include "segmix/config/case_reader.hpp"  // echo, format_value
#include "segmix/config/input_error.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::io {

namespace {

// The fields of a CSV line, split at commas, blanks around each field removed (the '\r' of a
// CRLF file among them).
std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> out;
  while (true) {
    const auto comma = line.find(',');
    std::string_view f = line.substr(0, comma);
    const auto b = f.find_first_not_of(" \t\r"), e = f.find_last_not_of(" \t\r");
    out.push_back(b == std::string_view::npos ? std::string_view{} : f.substr(b, e - b + 1));
    if (comma == std::string_view::npos) return out;
    line.remove_prefix(comma + 1);
  }
}

// The whole field as a number: "0.2abc" and "" are not numbers.
std::optional<double> number_of(std::string_view f) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (ec != std::errc{} || end != f.data() + f.size() || f.empty()) return std::nullopt;
  return v;
}

}  // namespace

Profile read_profile_csv(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw config::InputError(path.string(), "",
                             std::filesystem::is_directory(path, ec)
                                 ? "is a directory, not a profile file"
                                 : "cannot open the profile file (no such file)");
  }
  std::ifstream in(path);
  if (!in) throw config::InputError(path.string(), "", "cannot open the profile file");
  Profile p;
  std::string line;
  int line_no = 0;
  bool first_row = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    const auto where = fmt::format("line {}", line_no);
    const auto f = fields_of(line);
    if (f.size() != 2) {
      throw config::InputError(
          path.string(), where,
          fmt::format("expected two comma-separated values \"y,c\", got {}", f.size()));
    }
    const auto y = number_of(f[0]), c = number_of(f[1]);
    // An optional header: the first row, when neither of its fields is a number ("y,c").
    if (first_row && !y && !c) {
      first_row = false;
      continue;
    }
    first_row = false;
    if (!y || !c) {
      throw config::InputError(path.string(), where,
                               fmt::format("'{}' is not a number", config::echo(y ? f[1] : f[0])));
    }
    if (!std::isfinite(*y)) {
      throw config::InputError(path.string(), where,
                               fmt::format("y = {} must be finite", config::format_value(*y)));
    }
    if (!(*c >= 0.0 && *c <= 1.0)) {
      throw config::InputError(path.string(), where,
                               fmt::format("c = {} must lie in [0, 1]", config::format_value(*c)));
    }
    if (!p.y.empty() && !(*y > p.y.back())) {
      throw config::InputError(path.string(), where, "y must increase strictly from row to row");
    }
    p.y.push_back(*y);
    p.c.push_back(*c);
  }
  if (p.y.size() < 2) {
    throw config::InputError(path.string(), "",
                             fmt::format("needs at least two rows \"y,c\", has {}", p.y.size()));
  }
  return p;
}

void check_profile_extent(const Profile& p, double height, const std::filesystem::path& path) {
  // Beyond its ends a profile is extended with its end values: a profile in mm (y up to 25 for
  // a bed of 0.025 m), or one that covers part of the bed, would be clamped, not read.
  const double slack = 1e-9 * height;  // round-off of a written profile's last centre
  if (p.y.front() < -slack || p.y.back() > height + slack) {
    throw config::InputError(
        path.string(), "",
        fmt::format("y runs from {} to {} m, outside the bed 0 <= y <= flow.height = {} m (y is "
                    "in metres)",
                    config::format_value(p.y.front()), config::format_value(p.y.back()),
                    config::format_value(height)));
  }
  double spacing = 0.0;
  for (std::size_t k = 1; k < p.y.size(); ++k) spacing = std::max(spacing, p.y[k] - p.y[k - 1]);
  // A profile of cell centres starts half a spacing above the wall: one spacing is allowed.
  if (p.y.front() > spacing + slack || height - p.y.back() > spacing + slack) {
    throw config::InputError(
        path.string(), "",
        fmt::format("y runs from {} to {} m and leaves more than its largest row spacing ({} m) "
                    "of the bed 0 <= y <= {} m uncovered; give rows up to both walls",
                    config::format_value(p.y.front()), config::format_value(p.y.back()),
                    config::format_value(spacing), config::format_value(height)));
  }
}

void write_profile_csv(const std::filesystem::path& path, std::span<const double> y,
                       std::span<const double> c) {
  std::string text = "# " + provenance_line() +
                     "\n# units: y m, c 1 (volume fraction of the rising species)\ny,c\n";
  for (std::size_t i = 0; i < y.size(); ++i) text += fmt::format("{:.17g},{:.17g}\n", y[i], c[i]);
  publish_bytes(path, {text});
}

double interpolate(const Profile& p, double y) {
  if (y <= p.y.front()) return p.c.front();
  if (y >= p.y.back()) return p.c.back();
  const auto it = std::upper_bound(p.y.begin(), p.y.end(), y);
  const std::size_t j = static_cast<std::size_t>(it - p.y.begin());
  const double w = (y - p.y[j - 1]) / (p.y[j] - p.y[j - 1]);
  return (1.0 - w) * p.c[j - 1] + w * p.c[j];
}

}  // namespace segmix::io
