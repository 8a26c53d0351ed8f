// A DemRecord from the frames of a DemSource (compare/source_record.hpp has the definitions).
#include "segmix/compare/source_record.hpp"

#include <fmt/format.h>
#include <glob.h>
#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "segmix/config/case_reader.hpp"
#include "segmix/config/input_error.hpp"
#include "segmix/dem/export_lammps.hpp"
#include "segmix/dem/measurements.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "segmix/io/dump_reader.hpp"

namespace segmix::compare {

namespace fs = std::filesystem;

namespace {

using config::InputError;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The top-wall height (and pressure) of a series written every sample interval, looked up by
/// step: linear between rows, which is exact at the rows themselves.
class WallSeries {
 public:
  explicit WallSeries(const io::DemSeries& s) : source_(s.source) {
    if (s.empty()) return;
    step_ = s.find("step");
    wall_ = s.find("wall_y");
    pressure_ = s.find("wall_pressure");
    if (!step_ || !wall_) {
      std::string names;
      for (const auto& n : s.names) names += (names.empty() ? "" : " ") + n;
      throw InputError(
          s.source, "",
          fmt::format("the top-wall series needs columns step and wall_y (it has {})", names));
    }
    for (std::size_t k = 1; k < step_->size(); ++k)
      if (!((*step_)[k] > (*step_)[k - 1]))
        throw InputError(fmt::format("{}:{}", s.source, k + 1), "",
                         "the steps of the top-wall series do not increase");
  }
  bool present() const { return step_ != nullptr; }

  /// wall_y at `step`; `where` names the frame asking.
  double height_at(std::int64_t step, const std::string& where) const {
    const auto& st = *step_;
    const double x = static_cast<double>(step);
    if (st.empty() || x < st.front() || x > st.back())
      throw InputError(
          where, "",
          fmt::format("step {} lies outside the top-wall series {} (steps {} to {})", step, source_,
                      st.empty() ? 0.0 : st.front(), st.empty() ? 0.0 : st.back()));
    const auto k = static_cast<std::size_t>(std::upper_bound(st.begin(), st.end(), x) - st.begin());
    if (k == st.size()) return wall_->back();
    const double w = (x - st[k - 1]) / (st[k] - st[k - 1]);
    return (1.0 - w) * (*wall_)[k - 1] + w * (*wall_)[k];
  }

  /// The rows from step a to step b: their wall heights and (when written) pressures.
  void rows_between(std::int64_t a, std::int64_t b, std::vector<double>& heights,
                    std::vector<double>& pressures) const {
    for (std::size_t k = 0; k < step_->size(); ++k) {
      const double s = (*step_)[k];
      if (s < static_cast<double>(a) || s > static_cast<double>(b)) continue;
      heights.push_back((*wall_)[k]);
      if (pressure_) pressures.push_back((*pressure_)[k]);
    }
  }

 private:
  std::string source_;
  const std::vector<double>* step_ = nullptr;
  const std::vector<double>* wall_ = nullptr;
  const std::vector<double>* pressure_ = nullptr;
};

/// Sums of one output window over its frames.
struct WindowSums {
  std::vector<double> vol_rising, vol_total, mass, momentum_x;
  double frames = 0.0;
  explicit WindowSums(std::size_t bins)
      : vol_rising(bins, 0.0), vol_total(bins, 0.0), mass(bins, 0.0), momentum_x(bins, 0.0) {}
};

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

DemRecord record_from_source(io::DemSource& src, const std::string& case_toml,
                             const std::string& case_name, const std::string& name) {
  const RunCase rc = parse_run_case(case_toml, case_name);
  const config::Case& c = rc.c;
  const dem::Schedule schedule = dem::schedule_of(c, rc.d);
  const dem::Bins bins = dem::profile_bins(c, rc.d);
  const auto nb = static_cast<std::size_t>(bins.count);
  const bool size_mix = c.mixture.kind == config::MixtureKind::Size;
  const double rho_of[2] = {size_mix ? c.mixture.rho : c.mixture.rho_H,
                            size_mix ? c.mixture.rho : c.mixture.rho_L};
  const WallSeries series(src.series());

  DemRecord r;
  r.source = name;
  r.case_toml = case_toml;
  r.bin_width = bins.width;
  for (int b = 0; b < bins.count; ++b) r.profile_y.push_back(bins.centre(b));

  dem::Particles p;  // the grains in the order of their ids in the first frame
  std::unordered_map<std::int64_t, std::size_t> slot;
  std::vector<std::int64_t> seen;  // frame count at which each slot was last filled
  std::vector<double> vr(nb), vt(nb), ms(nb), mo(nb), my(nb);
  WindowSums sums(nb);
  std::int64_t step0 = 0, last = 0, window = 0, frames = 0;
  double width = 0.0, area = 0.0, grain_volume = 0.0, grain_mass = 0.0;
  const std::int64_t W = schedule.output_every;

  auto flush = [&](std::int64_t end_step) {
    r.profile_t.push_back(static_cast<double>(end_step) * schedule.dt);
    for (std::size_t b = 0; b < nb; ++b) {
      const dem::WindowBin v = dem::window_bin(sums.vol_rising[b], sums.vol_total[b], sums.mass[b],
                                               sums.momentum_x[b], sums.frames, area, bins.width);
      r.c.push_back(v.c);
      r.ux.push_back(v.ux);
      r.phi_y.push_back(v.phi);
    }
    sums = WindowSums(nb);
  };

  io::DemFrame f;
  while (src.next(f)) {
    const std::string where = src.where();
    if (frames == 0) {
      if (f.size() == 0) throw InputError(where, "", "the first frame holds no atoms");
      step0 = f.step;
      width = f.box[5] - f.box[4];
      area = (f.box[1] - f.box[0]) * width;
      std::vector<std::size_t> order(f.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(),
                [&](std::size_t a, std::size_t b) { return f.id[a] < f.id[b]; });
      for (const std::size_t i : order) {
        if (!slot.emplace(f.id[i], p.size()).second)
          throw InputError(where, "", fmt::format("atom id {} appears twice", f.id[i]));
        p.add(f.x[i], f.y[i], f.z[i], f.radius[i], rho_of[f.species[i]], f.species[i],
              static_cast<std::int32_t>(p.size()));
        grain_volume += 4.0 / 3.0 * std::numbers::pi * std::pow(f.radius[i], 3);
        grain_mass += p.mass.back();
      }
      seen.assign(p.size(), -1);
    } else {
      if (f.step <= last)
        throw InputError(where, "",
                         fmt::format("step {} does not follow step {} of the frame before: the "
                                     "frames of a run must be in time order (several files are "
                                     "read in natural order of their names)",
                                     f.step, last));
      if (f.size() != p.size())
        throw InputError(where, "",
                         fmt::format("{} atoms at step {}, the first frame had {}: a run keeps "
                                     "its grains",
                                     f.size(), f.step, p.size()));
    }
    for (std::size_t i = 0; i < f.size(); ++i) {
      const auto it = slot.find(f.id[i]);
      if (it == slot.end())
        throw InputError(where, "", fmt::format("atom id {} is not in the first frame", f.id[i]));
      const std::size_t j = it->second;
      if (seen[j] == frames)
        throw InputError(where, "", fmt::format("atom id {} appears twice", f.id[i]));
      seen[j] = frames;
      if (f.has_images()) {
        p.image_z[j] = f.iz[i];
      } else if (frames > 0) {
        // no image flags: a grain crossing the periodic side reappears a width away
        const double dz = f.z[i] - p.z[j];
        if (dz > 0.5 * width) --p.image_z[j];
        if (dz < -0.5 * width) ++p.image_z[j];
      }
      p.x[j] = f.x[i];
      p.y[j] = f.y[i];
      p.z[j] = f.z[i];
      p.vx[j] = f.vx[i];
      p.vy[j] = f.vy[i];
      p.vz[j] = f.vz[i];
      p.radius[j] = f.radius[i];
      p.species[j] = f.species[i];
      if (frames == 0) p.z_origin[j] = p.z[j] + p.image_z[j] * width;
    }

    const std::int64_t s = f.step - step0;
    double h = 0.0;
    if (series.present()) {
      h = series.height_at(f.step, where);
    } else {
      for (std::size_t i = 0; i < p.size(); ++i) h = std::max(h, p.y[i] + p.radius[i]);
    }
    for (auto* v : {&vr, &vt, &ms, &mo, &my}) std::fill(v->begin(), v->end(), 0.0);
    dem::accumulate_volumes(p, bins, vr, vt);
    dem::accumulate_velocity(p, bins, ms, mo, my);
    r.t.push_back(static_cast<double>(s) * schedule.dt);
    r.yR.push_back(dem::segregation_index(bins, vr, vt, h));
    r.wall_y.push_back(h);
    r.msd_z.push_back(dem::msd_z(p, width));
    // the MSD_y windows: a lag of dem.msd_y_lag_strain, in whole frame spacings (the first)
    if (frames == 1)
      r.msd_y.lag_samples = dem::GradientWindows::samples_per_lag(
          rc.d.msd_y_lag_strain, c.flow.shear_rate, static_cast<double>(s) * schedule.dt);
    r.msd_y.sample(p, r.t.back(), h);

    // the first window holds the frame at the start of shear and those up to W steps after it
    const std::int64_t j = s == 0 ? 0 : (s - 1) / W;
    if (j != window) {
      flush((window + 1) * W);
      if (j > window + 1)
        throw InputError(where, "",
                         fmt::format("no frame in the output window from t = {:.6g} s to {:.6g} "
                                     "s: the dumps need a frame at least every "
                                     "run.output_interval = {:.6g} s",
                                     static_cast<double>((window + 1) * W) * schedule.dt,
                                     static_cast<double>((window + 2) * W) * schedule.dt,
                                     static_cast<double>(W) * schedule.dt));
      window = j;
    }
    for (std::size_t b = 0; b < nb; ++b) {
      sums.vol_rising[b] += vr[b];
      sums.vol_total[b] += vt[b];
      sums.mass[b] += ms[b];
      sums.momentum_x[b] += mo[b];
    }
    sums.frames += 1.0;
    last = f.step;
    ++frames;
  }
  if (frames < 2)
    throw InputError(name, "--dem", "fewer than two frames: no sheared phase to measure");
  flush(std::min((window + 1) * W, last - step0));

  // the bed: the series' samples over the frames' span, else the frames themselves
  std::vector<double> heights, pressures;
  if (series.present())
    series.rows_between(step0, last, heights, pressures);
  else
    heights = r.wall_y;
  std::vector<double> phi;
  phi.reserve(heights.size());
  for (const double h : heights) phi.push_back(grain_volume / (area * h));
  r.height = mean_of(heights);
  r.phi = mean_of(phi);
  r.rho_B = grain_mass / (area * r.height);
  // not used by the comparison; NaN when the run wrote no wall pressure
  r.wall_pressure = pressures.empty() ? kNaN : mean_of(pressures);
  r.has_msd_y = true;
  r.D_z = dem::fit_diffusivity(r.t, r.msd_z, rc.d.fit_start, rc.d.fit_end);
  if (!std::isfinite(r.D_z))
    throw InputError(
        name, "--dem",
        fmt::format("fewer than 3 frames between dem.fit_start = {} s and "
                    "dem.fit_end = {} s of sheared time: D_z cannot be fitted",
                    config::format_value(rc.d.fit_start), config::format_value(rc.d.fit_end)));
  const double d_bar = c.mixture.d_bar();
  r.C_D = r.D_z / (c.flow.shear_rate * d_bar * d_bar);
  return r;
}

namespace {

/// a < b with digit runs compared as numbers: dump.200 before dump.1000.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  auto digit = [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)) != 0; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      std::size_t i1 = i, j1 = j;
      while (i1 < a.size() && digit(a[i1])) ++i1;
      while (j1 < b.size() && digit(b[j1])) ++j1;
      std::string_view x(a.data() + i, i1 - i), y(b.data() + j, j1 - j);
      while (x.size() > 1 && x.front() == '0') x.remove_prefix(1);
      while (y.size() > 1 && y.front() == '0') y.remove_prefix(1);
      if (x.size() != y.size()) return x.size() < y.size();
      if (x != y) return x < y;
      i = i1;
      j = j1;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j;
}

/// The files an entry names: the file itself, or a glob pattern's matches.
std::vector<fs::path> expand(const std::string& entry) {
  std::error_code ec;
  if (fs::is_regular_file(entry, ec)) return {entry};
  if (entry.find_first_of("*?[") == std::string::npos)
    throw InputError(entry, "--dem", "no such file (or not a regular file)");
  glob_t g{};
  const int rc = ::glob(entry.c_str(), 0, nullptr, &g);
  std::vector<fs::path> out;
  if (rc == 0)
    for (std::size_t k = 0; k < g.gl_pathc; ++k)
      if (fs::is_regular_file(g.gl_pathv[k], ec)) out.emplace_back(g.gl_pathv[k]);
  ::globfree(&g);
  if (out.empty()) throw InputError(entry, "--dem", "the pattern matches no file");
  return out;
}

bool is_hdf5(const fs::path& file) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // segmix reports errors itself
  return H5Fis_hdf5(file.c_str()) > 0;
}

/// A file that is not HDF5 must look like a dump: its first non-blank line an ITEM: line (the
/// dump reader reports everything after that with its line).
void check_looks_like_dump(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  for (std::int64_t n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line.rfind("ITEM:", 0) == 0) return;
    throw InputError(fmt::format("{}:{}", file.string(), n), "--dem",
                     "neither a segmix DEM run (HDF5) nor a LAMMPS/LIGGGHTS dump (text whose "
                     "first line is \"ITEM: TIMESTEP\")");
  }
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The dump files among `files` (those that are not HDF5), in natural order of their names.
std::vector<fs::path> dumps_of(std::span<const fs::path> files) {
  std::vector<fs::path> dumps;
  for (const auto& file : files)
    if (!is_hdf5(file)) dumps.push_back(file);
  std::sort(dumps.begin(), dumps.end(), [](const fs::path& a, const fs::path& b) {
    return natural_less(a.string(), b.string());
  });
  return dumps;
}

std::vector<fs::path> files_of(std::span<const std::string> group) {
  std::vector<fs::path> files;
  for (const auto& entry : group)
    for (auto& file : expand(entry)) files.push_back(std::move(file));
  return files;
}

}  // namespace

std::vector<fs::path> dem_run_inputs(std::span<const std::string> group) {
  std::vector<fs::path> inputs = files_of(group);
  const auto dumps = dumps_of(inputs);
  if (dumps.empty()) return inputs;
  const fs::path dir = dumps.front().parent_path();
  std::error_code ec;
  for (const fs::path& companion : {dir / "segmix_case.toml", dir / dem::kLammpsSeriesName})
    if (fs::is_regular_file(companion, ec)) inputs.push_back(companion);
  return inputs;
}

std::vector<DemRecord> read_dem_runs(std::span<const std::string> group,
                                     const std::string& case_toml, const std::string& case_name) {
  std::vector<DemRecord> runs;
  const auto files = files_of(group);
  for (const auto& file : files) {
    if (is_hdf5(file))
      runs.push_back(read_dem_record(file));
    else
      check_looks_like_dump(file);
  }
  const auto dumps = dumps_of(files);
  if (dumps.empty()) return runs;
  // The run's own case when the export left it beside the dumps, else the command's.
  const fs::path dir = dumps.front().parent_path();
  const fs::path own_case = dir / "segmix_case.toml";
  std::error_code ec;
  const bool has_own = fs::is_regular_file(own_case, ec);
  const std::string run_toml = has_own ? slurp(own_case) : case_toml;
  const std::string run_name = has_own ? own_case.string() : case_name;
  // the run's own map first: the export's case holds the deck's types
  std::string map_text = parse_run_case(run_toml, run_name).d.type_map;
  if (map_text.empty()) map_text = parse_run_case(case_toml, case_name).d.type_map;
  if (map_text.empty())
    throw InputError(case_name, "dem.type_map",
                     "is empty: reading dumps needs the species of their atom types "
                     "(TYPE=SPECIES,...; the export's segmix_export.json lists it as type_map)");
  const io::TypeMap types = io::TypeMap::parse(map_text, "dem.type_map");
  const fs::path series = dir / dem::kLammpsSeriesName;
  std::optional<fs::path> series_file;
  if (fs::is_regular_file(series, ec)) series_file = series;
  const std::string name = dumps.size() == 1
                               ? dumps.front().string()
                               : fmt::format("{} .. {} ({} files)", dumps.front().string(),
                                             dumps.back().string(), dumps.size());
  io::DumpSource source(dumps, types, series_file, std::nullopt);
  runs.push_back(record_from_source(source, run_toml, run_name, name));
  return runs;
}

}  // namespace segmix::compare
