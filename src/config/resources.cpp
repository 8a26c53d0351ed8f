// The machine's limits and the up-front refusal of runs beyond them (resources.hpp).
#include "segmix/config/resources.hpp"

#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/statvfs.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "segmix/config/case.hpp"
#include "segmix/config/input_error.hpp"

namespace segmix::config {

namespace {

// A "Key:  value kB" line of a /proc file, in bytes.
std::optional<double> proc_kilobytes(const char* file, std::string_view key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0 || line.size() <= key.size() || line[key.size()] != ':') continue;
    std::istringstream row(line.substr(key.size() + 1));
    double kb = 0.0;
    if (row >> kb) return kb * 1024.0;
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> available_memory_bytes() {
  std::optional<double> avail = proc_kilobytes("/proc/meminfo", "MemAvailable");
  rlimit lim{};
  if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    // Under an address-space limit the process's own mappings count against it.
    const double used = proc_kilobytes("/proc/self/status", "VmSize").value_or(0.0);
    const double left = std::max(0.0, static_cast<double>(lim.rlim_cur) - used);
    avail = avail ? std::min(*avail, left) : left;
  }
  return avail;
}

std::optional<double> available_disk_bytes(const std::filesystem::path& file) {
  const auto dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  struct statvfs s {};
  if (statvfs(dir.c_str(), &s) != 0) return std::nullopt;
  return static_cast<double>(s.f_bavail) * static_cast<double>(s.f_frsize);
}

std::string format_bytes(double bytes) {
  static constexpr const char* kUnits[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  if (!std::isfinite(bytes)) return "more than any machine has";
  double v = bytes;
  std::size_t u = 0;
  while (v >= 1000.0 && u + 1 < std::size(kUnits)) v /= 1000.0, ++u;
  if (v >= 1000.0) return fmt::format("{:.2g} B", bytes);
  return u == 0 ? fmt::format("{:.0f} B", v) : fmt::format("{:.3g} {}", v, kUnits[u]);
}

void require_memory(const std::string& source, const std::string& key, double bytes,
                    std::string_view what) {
  const auto avail = available_memory_bytes();
  if (std::isfinite(bytes) && (!avail || bytes <= *avail)) return;
  throw InputError(
      source, key,
      fmt::format("the run would need {} of memory for {}; {} {} available", format_bytes(bytes),
                  what, avail ? format_bytes(*avail) : std::string("less"), avail ? "are" : "is"));
}

void require_disk(const std::string& source, const std::string& key,
                  const std::filesystem::path& file, double bytes, std::string_view what) {
  const auto avail = available_disk_bytes(file);
  if (std::isfinite(bytes) && (!avail || bytes <= *avail)) return;
  throw InputError(
      source, key,
      fmt::format("{} would grow to {} ({}); its file system has {} free", file.string(),
                  format_bytes(bytes), what, avail ? format_bytes(*avail) : std::string("less")));
}

std::int64_t output_times(const Case& c) {
  // The loop's own count (numerics/continuum_1d.cpp): ceil with a tolerance of 1e-9 intervals,
  // so that t_end = 50, interval = 0.5 gives 100 steps, not 101 from round-off.
  const double steps = std::ceil(c.run.t_end / c.run.output_interval - 1e-9);
  if (!(steps + 1.0 <= kMaxOutputTimes)) {
    throw InputError(c.source, "run.output_interval",
                     fmt::format("= {} gives {} output times up to run.t_end = {}; at most 2^53 "
                                 "can be told apart",
                                 format_value(c.run.output_interval), format_value(steps + 1.0),
                                 format_value(c.run.t_end)));
  }
  return static_cast<std::int64_t>(steps) + 1;
}

}  // namespace segmix::config
