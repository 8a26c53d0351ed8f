#include "segmix/io/profile_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "segmix/config/input_error.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::io {

Profile read_profile_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw config::InputError(path.string(), "", "cannot open the profile file");
  Profile p;
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream row(line);
    double y = 0.0, c = 0.0;
    if (!(row >> y >> c)) {
      if (p.y.empty() && !header_seen) {  // header line "y,c"
        header_seen = true;
        continue;
      }
      throw config::InputError(path.string(), fmt::format("line {}", line_no),
                               "expected two numbers \"y,c\"");
    }
    if (!std::isfinite(y) || !std::isfinite(c) || c < 0.0 || c > 1.0) {
      throw config::InputError(path.string(), fmt::format("line {}", line_no),
                               fmt::format("c = {} must lie in [0, 1]", c));
    }
    if (!p.y.empty() && !(y > p.y.back())) {
      throw config::InputError(path.string(), fmt::format("line {}", line_no),
                               "y must increase strictly from row to row");
    }
    p.y.push_back(y);
    p.c.push_back(c);
  }
  if (p.y.size() < 2) throw config::InputError(path.string(), "", "needs at least two rows");
  return p;
}

void write_profile_csv(const std::filesystem::path& path, std::span<const double> y,
                       std::span<const double> c) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temporary_path());
    f << "# " << provenance_line()
      << "\n# units: y m, c 1 (volume fraction of the rising species)\n";
    f << "y,c\n";
    for (std::size_t i = 0; i < y.size(); ++i) f << fmt::format("{:.17g},{:.17g}\n", y[i], c[i]);
    if (!f) throw std::runtime_error(fmt::format("cannot write {}", out.temporary_path().string()));
  }
  out.publish();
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
