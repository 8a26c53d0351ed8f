// segmix-dem-bench: throughput of the DEM engine on the manuscript's standard shear cell
// Not a timed test: run it by hand on a quiet machine.
//
//   Standard cell: size mixture d = 2/4 mm (+-10 %), rho = 2500 kg/m^3, l = w = 35 mm,
//   h = 25 mm (about 2,430 particles), P = rho_B g h, gdot = 5 1/s, the manuscript's contact
//   law, dt = t_c/40. The large cell (l = 280 mm, about 19,400 particles) is the settled
//   standard cell tiled 8 times along x (exactly periodic, so a valid settled state); the huge
//   cell (210 x 245 mm, 102,060 particles) tiles it 6 times along x and 7 along z.
//
//   segmix-dem-bench [--state FILE] [--steps N] [--threads LIST] [--cells small,large,huge]
//                    [--repetitions R] [--per-cpu]
//
// Sheared state: the standard cell is filled, settled and sheared for 0.05 s (once; with
// --state the result is cached in FILE as a checkpoint). Each measurement then copies the
// engine, warms up 200 steps and times N steps of the sheared phase (stabilising force on).
// With R > 1 the thread counts of a cell are measured in turn, R rounds (1, 2, 1, 2, ...), so
// that a slow spell of a shared machine hits every thread count alike; the summary line of
// each (cell, threads) gives the median and the best of the R rates.
// With --per-cpu the 1-thread measurement of each round is repeated pinned to each CPU the
// process may use (the "cpu" field): on a virtual machine the cores need not be equal (the
// development VM's two vCPUs differ by up to 20 % on this memory-bound loop in some phases,
// while the calibration loop below reads the same), and the 2-thread run uses both. The
// summary then gives the median of each core, and two efficiencies: against the faster core
// (the usual definition, "median_parallel_efficiency") and against the sum of the cores
// ("efficiency_vs_cores", what the hardware offered).
// Each measurement also times a fixed scalar loop (calibration_ms, about 165 ms on an idle
// core of the development machine): when it is slower than usual, the machine was busy.
// Output: one JSON object per measurement on stdout (particles, threads, steps, wall_s,
// particle_steps_per_s, per_thread, memory_bytes_per_particle (the engine's arrays),
// peak_rss_bytes_per_particle (the process's peak resident set, getrusage, over this cell's
// particles: measure the huge cell alone, `--cells huge`, for its figure), rebuilds,
// calibration_ms, load), then one "summary" object per (cell, threads).

#include <sched.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/dem/checkpoint.hpp"
#include "segmix/dem/shear_cell.hpp"

using namespace segmix;

namespace {

const char* kStandardCell = R"(
[mixture]
kind = "size"
d_S = 0.002
d_L = 0.004
rho = 2500.0
phi = 0.6
[flow]
shear_rate = 5.0
height = 0.025
length = 0.035
width = 0.035
overburden_lithostatic = 1.0
[initial]
kind = "mixed"
[run]
t_end = 0.05
output_interval = 0.05
[dem]
seed = 1
)";

// A fixed chain of dependent floating-point operations (no memory traffic): its wall time
// measures how much of a core this process is actually getting.
double calibration_ms() {
  const auto t0 = std::chrono::steady_clock::now();
  volatile double seed = 1.0;
  double x = seed;
  for (long k = 0; k < 100'000'000; ++k) x = x * 0.999999 + 1e-9;
  seed = x;
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double load_average() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  double l = -1.0;
  if (f) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1.0;
    std::fclose(f);
  }
  return l;
}

// Pairs of the neighbour list that overlap now, per particle.
double contacts_per_particle(const dem::Engine& e) {
  const auto& p = e.particles();
  const auto& nl = e.neighbours();
  long cnt = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (auto k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(nl.neighbour[k]);
      if (dem::spheres_touch(e.box().branch(p.x[i], p.y[i], p.z[i], p.x[j], p.y[j], p.z[j]),
                             p.radius[i] + p.radius[j]))
        ++cnt;
    }
  return static_cast<double>(cnt) / static_cast<double>(p.size());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stoi(item));
  return v;
}

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1024.0 * static_cast<double>(u.ru_maxrss);  // ru_maxrss in KiB on Linux
}

// The settled cell repeated tiles_x times along x and tiles_z times along z: periodic in both,
// so the copies join into one valid settled bed.
dem::Engine tiled(const dem::Engine& e, int tiles_x, int tiles_z) {
  dem::EngineParams prm = e.params();
  const double l = prm.length, w = prm.width;
  prm.length = l * tiles_x;
  prm.width = w * tiles_z;
  const int tiles = tiles_x * tiles_z;
  const dem::Particles& src = e.particles();
  dem::Particles p;
  p.reserve(static_cast<std::size_t>(tiles) * src.size());
  for (int t = 0; t < tiles; ++t) {
    const double dx = (t % tiles_x) * l, dz = (t / tiles_x) * w;
    for (std::size_t i = 0; i < src.size(); ++i) {
      const std::size_t k = p.size();
      p.add(src.x[i] + dx, src.y[i], src.z[i] + dz, src.radius[i],
            src.mass[i] / (4.0 / 3.0 * 3.141592653589793 * std::pow(src.radius[i], 3)),
            src.species[i], static_cast<std::int32_t>(k));
      p.vx[k] = src.vx[i];
      p.vy[k] = src.vy[i];
      p.vz[k] = src.vz[i];
      p.wx[k] = src.wx[i];
      p.wy[k] = src.wy[i];
      p.wz[k] = src.wz[i];
    }
  }
  dem::TopWall wall = e.top_wall();
  wall.mass *= tiles;
  dem::Engine out(prm, std::move(p), wall);
  out.forcing() = e.forcing();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string state;
  long steps = 0;
  int repetitions = 1;
  bool per_cpu = false;
  std::vector<int> threads{1, 2};
  std::vector<std::string> cells{"small", "large"};
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "missing value after %s\n", arg.c_str());
        std::exit(1);
      }
      return argv[++a];
    };
    if (arg == "--state")
      state = next();
    else if (arg == "--steps")
      steps = std::stol(next());
    else if (arg == "--threads")
      threads = parse_list(next());
    else if (arg == "--repetitions")
      repetitions = std::max(1, std::stoi(next()));
    else if (arg == "--per-cpu")
      per_cpu = true;
    else if (arg == "--cells") {
      cells.clear();
      std::stringstream ss(next());
      std::string item;
      while (std::getline(ss, item, ',')) cells.push_back(item);
    } else {
      std::fprintf(stderr,
                   "usage: segmix-dem-bench [--state FILE] [--steps N] [--threads 1,2] "
                   "[--cells small,large,huge] [--repetitions R] [--per-cpu]\n");
      return 1;
    }
  }
  auto r1 = config::CaseReader::from_string(kStandardCell, "standard cell");
  const config::Case c = config::parse_case(r1);
  auto r2 = config::CaseReader::from_string(kStandardCell, "standard cell");
  dem::DemParams d = dem::parse_dem_params(r2);
  dem::ShearCell cell(c, d);
  bool restored = false;
  if (!state.empty() && std::filesystem::exists(state)) {
    try {
      dem::restore_checkpoint(state, cell);
      restored = true;
      std::fprintf(stderr, "restored the sheared state from %s\n", state.c_str());
    } catch (const std::exception& ex) {  // e.g. an older checkpoint format: make a new one
      std::fprintf(stderr, "cannot use %s (%s): regenerating it\n", state.c_str(), ex.what());
      cell = dem::ShearCell(c, d);
    }
  }
  if (!restored) {
    std::fprintf(stderr, "filling, settling and shearing the standard cell (%zu particles)...\n",
                 cell.engine().particles().size());
    while (!cell.done()) cell.step();
    if (!state.empty()) dem::write_checkpoint(state, cell, {kStandardCell, "standard cell", {}});
  }
  cpu_set_t all_cpus;
  CPU_ZERO(&all_cpus);
  if (sched_getaffinity(0, sizeof all_cpus, &all_cpus) != 0) per_cpu = false;
  std::vector<int> cpus;
  for (int k = 0; k < CPU_SETSIZE; ++k)
    if (CPU_ISSET(k, &all_cpus)) cpus.push_back(k);
  auto pin = [&](int cpu) {  // cpu < 0: every allowed CPU again
    cpu_set_t set;
    CPU_ZERO(&set);
    if (cpu >= 0)
      CPU_SET(cpu, &set);
    else
      set = all_cpus;
    sched_setaffinity(0, sizeof set, &set);
  };
  for (const auto& which : cells) {
    if (which != "small" && which != "large" && which != "huge") {
      std::fprintf(stderr, "unknown cell %s (small, large, huge)\n", which.c_str());
      return 1;
    }
    const int tiles_x = which == "small" ? 1 : (which == "large" ? 8 : 6);
    const int tiles_z = which == "huge" ? 7 : 1;
    const int tiles = tiles_x * tiles_z;
    std::vector<std::vector<double>> rates(threads.size());
    std::vector<std::vector<double>> rates_by_cpu(cpus.size());
    std::size_t particles = 0;
    auto measure = [&](int nt, int cpu) {
      pin(cpu);  // before the engine copy: its team's threads inherit the affinity
      const double calib = calibration_ms();
      const double load = load_average();
      dem::Engine e = tiles == 1 ? cell.engine() : tiled(cell.engine(), tiles_x, tiles_z);
      e.set_threads(nt);
      e.run(200);
      // The timed window spans several neighbour-list rebuilds (one every ~300 steps of the
      // sheared cells), so that its rebuild rate, and the first rebuild after the copy (which
      // grows the list's buffers), weigh as in a long run: timed over 150 steps, one rebuild
      // among them, the 100k cell read 8 % below its rate over 1,500 (docs/dem.md section 8).
      const long n_steps = steps > 0 ? steps : (tiles == 1 ? 4000 : (tiles == 8 ? 1200 : 1500));
      const auto r0 = e.rebuilds();
      const auto t0 = std::chrono::steady_clock::now();
      e.run(n_steps);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double n = static_cast<double>(e.particles().size());
      particles = e.particles().size();
      const double rate = n * static_cast<double>(n_steps) / wall;
      std::printf(
          "{\"cell\": \"%s\", \"particles\": %zu, \"threads\": %d, \"cpu\": %d, \"steps\": %ld, "
          "\"wall_s\": %.4f, \"particle_steps_per_s\": %.4g, \"per_thread\": %.4g, "
          "\"memory_bytes_per_particle\": %.0f, \"peak_rss_bytes_per_particle\": %.0f, "
          "\"rebuilds\": %lld, "
          "\"contacts_per_particle\": %.3f, \"list_entries_per_particle\": %.3f, "
          "\"calibration_ms\": %.1f, \"load\": %.2f}\n",
          which.c_str(), e.particles().size(), nt, cpu, n_steps, wall, rate, rate / nt,
          static_cast<double>(e.memory_bytes()) / n, peak_rss_bytes() / n,
          static_cast<long long>(e.rebuilds() - r0), contacts_per_particle(e),
          static_cast<double>(e.neighbours().neighbour.size()) / n, calib, load);
      std::fflush(stdout);
      pin(-1);
      return rate;
    };
    for (int round = 0; round < repetitions; ++round) {
      for (std::size_t ti = 0; ti < threads.size(); ++ti) {
        const int nt = threads[ti];
        if (nt == 1 && per_cpu) {
          double best = 0.0;
          for (std::size_t k = 0; k < cpus.size(); ++k) {
            const double r = measure(1, cpus[k]);
            rates_by_cpu[k].push_back(r);
            best = std::max(best, r);
          }
          rates[ti].push_back(best);  // the faster core of this round
        } else {
          rates[ti].push_back(measure(nt, -1));
        }
      }
    }
    for (std::size_t ti = 0; ti < threads.size(); ++ti) {
      const double med = median(rates[ti]);
      const double best = *std::max_element(rates[ti].begin(), rates[ti].end());
      std::printf(
          "{\"summary\": true, \"cell\": \"%s\", \"particles\": %zu, \"threads\": %d, "
          "\"repetitions\": %d, \"median_particle_steps_per_s\": %.4g, "
          "\"best_particle_steps_per_s\": %.4g",
          which.c_str(), particles, threads[ti], repetitions, med, best);
      const bool cores = per_cpu && threads[0] == 1;
      if (ti == 0 && cores) {
        std::printf(", \"median_by_cpu\": [");
        for (std::size_t k = 0; k < cpus.size(); ++k)
          std::printf("%s%.4g", k ? ", " : "", median(rates_by_cpu[k]));
        std::printf("]");
      }
      if (ti > 0 && threads[0] == 1) {
        std::printf(", \"median_parallel_efficiency\": %.3f",
                    med / (threads[ti] * median(rates[0])));
        if (cores && static_cast<std::size_t>(threads[ti]) == cpus.size()) {
          double sum = 0.0;
          for (const auto& r : rates_by_cpu) sum += median(r);
          std::printf(", \"efficiency_vs_cores\": %.3f", med / sum);
        }
      }
      std::printf("}\n");
    }
    std::fflush(stdout);
  }
  return 0;
}
