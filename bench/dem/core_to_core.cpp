// segmix-core-to-core: the round trip of one cache line between two CPUs, the cost the DEM's two
// threads pay for every line of state or contact sums they exchange at their blocks' boundary
// (docs/dem.md section 8, "How far apart the two vCPUs are"). Not a timed test.
//
//   segmix-core-to-core [--cpus A,B] [--round-trips N] [--repetitions R]
//
// Two threads, pinned to CPUs A and B (default: the first two the process may use), hand a
// counter back and forth through two atomics on separate cache lines: thread A stores k and
// waits for B to echo it, N times (default 200,000). One round trip is two transfers of a line
// from one core's cache to the other's. On a virtual machine the figure tells where the
// hypervisor has placed the two vCPUs: on the development machine it reads about 150 ns in
// the phases where the DEM's two threads reach 90 % efficiency on the small cells and 500-650
// ns in those where they fall to 75 %.
// Output: one JSON line, {"cpus": [A, B], "round_trips": N, "round_trip_ns": [R values],
// "median_round_trip_ns": m}.

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

bool pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

struct alignas(64) Line {
  std::atomic<long> value{0};
};

// Mean round trip (ns) of n hand-overs between CPUs a (this thread) and b.
double round_trip_ns(int a, int b, long n) {
  Line ping, pong;
  bool pinned_b = false;  // written by the echo thread, read after it is joined
  std::thread echo([&] {
    pinned_b = pin_to(b);
    for (long k = 1; k <= n; ++k) {
      while (ping.value.load(std::memory_order_acquire) != k) {
      }
      pong.value.store(k, std::memory_order_release);
    }
  });
  const bool pinned_a = pin_to(a);
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 1; k <= n; ++k) {
    ping.value.store(k, std::memory_order_release);
    while (pong.value.load(std::memory_order_acquire) != k) {
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  echo.join();
  if (!pinned_a || !pinned_b) {
    std::fprintf(stderr, "segmix-core-to-core: cannot pin to CPUs %d and %d\n", a, b);
    std::exit(2);
  }
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(n);
}

}  // namespace

int main(int argc, char** argv) {
  int a = -1, b = -1;
  long n = 200'000;
  int reps = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--cpus" && i + 1 < argc && std::sscanf(argv[i + 1], "%d,%d", &a, &b) == 2) {
      ++i;
    } else if (arg == "--round-trips" && i + 1 < argc) {
      n = std::strtol(argv[++i], nullptr, 10);
    } else if (arg == "--repetitions" && i + 1 < argc) {
      reps = static_cast<int>(std::strtol(argv[++i], nullptr, 10));
    } else {
      std::fprintf(stderr,
                   "usage: segmix-core-to-core [--cpus A,B] [--round-trips N] [--repetitions R]\n");
      return 2;
    }
  }
  if (n < 1 || reps < 1) {
    std::fprintf(stderr, "segmix-core-to-core: N and R must be >= 1\n");
    return 2;
  }
  if (a < 0) {
    cpu_set_t allowed;
    if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return 2;
    for (int c = 0; c < CPU_SETSIZE && b < 0; ++c)
      if (CPU_ISSET(c, &allowed)) (a < 0 ? a : b) = c;
    if (b < 0) {
      std::fprintf(stderr, "segmix-core-to-core: the process may use only one CPU\n");
      return 2;
    }
  }
  if (a == b) {
    // two spinning threads on one CPU would each wait out the other's scheduler slice
    std::fprintf(stderr, "segmix-core-to-core: the two CPUs must differ\n");
    return 2;
  }
  std::vector<double> ns(static_cast<std::size_t>(reps));
  for (double& v : ns) v = round_trip_ns(a, b, n);
  std::vector<double> sorted = ns;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t mid = sorted.size() / 2;
  const double median = sorted.size() % 2 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]);
  std::printf("{\"cpus\": [%d, %d], \"round_trips\": %ld, \"round_trip_ns\": [", a, b, n);
  for (std::size_t k = 0; k < ns.size(); ++k) std::printf("%s%.1f", k ? ", " : "", ns[k]);
  std::printf("], \"median_round_trip_ns\": %.1f}\n", median);
  return 0;
}
