#include "detail/team.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>
#include <system_error>

namespace segmix::dem::detail {

namespace {
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}
// Spin this long before sleeping: longer than the load imbalance of a pass (tens of
// microseconds), far shorter than a scheduler slice (milliseconds). Timed, not counted: the
// cost of `pause` differs tenfold between CPU generations.
// SEGMIX_DEM_SPIN_US overrides it (a tuning knob for other machines, read once per team).
std::chrono::microseconds spin_time() {
  if (const char* v = std::getenv("SEGMIX_DEM_SPIN_US")) {
    const long us = std::strtol(v, nullptr, 10);
    if (us >= 0 && us <= 1000000) return std::chrono::microseconds(us);
  }
  return std::chrono::microseconds(200);
}
}  // namespace

Team::Team(int threads) : size_(threads < 1 ? 1 : threads), spin_(spin_time()) {
  try {
    for (int t = 1; t < size_; ++t) threads_.emplace_back([this, t] { worker(t); });
  } catch (const std::system_error& e) {
    // A joinable std::thread destroyed during unwinding would call std::terminate: stop and
    // join the members started so far, then report how many the system allowed.
    const std::size_t started = threads_.size() + 1;  // the calling thread is member 0
    stop_.store(true, std::memory_order_release);
    start_gen_.fetch_add(1, std::memory_order_acq_rel);
    start_gen_.notify_all();
    for (auto& th : threads_) th.join();
    throw ThreadStartError("cannot start " + std::to_string(size_) + " threads: the system " +
                           "refused thread " + std::to_string(started + 1) + " (" + e.what() + ")");
  }
}

Team::~Team() {
  stop_.store(true, std::memory_order_release);
  start_gen_.fetch_add(1, std::memory_order_acq_rel);
  start_gen_.notify_all();
  for (auto& th : threads_) th.join();
}

template <class Done>
void Team::spin_then_sleep(const std::atomic<std::uint32_t>& word, Done done) const {
  const auto t0 = std::chrono::steady_clock::now();
  std::uint32_t v = word.load(std::memory_order_acquire);
  for (unsigned k = 1; !done(v); ++k) {
    cpu_relax();
    v = word.load(std::memory_order_acquire);
    if ((k & 63u) == 0 && std::chrono::steady_clock::now() - t0 > spin_) break;
  }
  while (!done(v)) {
    word.wait(v, std::memory_order_acquire);
    v = word.load(std::memory_order_acquire);
  }
}

void Team::wait_until_changed(const std::atomic<std::uint32_t>& word, std::uint32_t seen) const {
  spin_then_sleep(word, [seen](std::uint32_t v) { return v != seen; });
}

double Team::wait_at_least(const std::atomic<std::uint32_t>& counter, std::uint32_t k) const {
  if (counter.load(std::memory_order_acquire) >= k) return 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  spin_then_sleep(counter, [k](std::uint32_t v) { return v >= k; });
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void Team::run_impl(void (*fn)(void*, int), void* ctx) {
  if (size_ == 1) {
    fn(ctx, 0);
    return;
  }
  fn_ = fn;
  ctx_ = ctx;
  const std::uint32_t done_seen = done_gen_.load(std::memory_order_acquire);
  done_count_.store(0, std::memory_order_relaxed);
  start_gen_.fetch_add(1, std::memory_order_acq_rel);  // publishes job_ and done_count_
  start_gen_.notify_all();
  fn(ctx, 0);
  wait_until_changed(done_gen_, done_seen);
}

void Team::worker(int t) {
  // The generation at construction (not a fresh load: the first run() may bump it before this
  // thread gets scheduled).
  std::uint32_t seen = 0;
  while (true) {
    wait_until_changed(start_gen_, seen);
    seen = start_gen_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    fn_(ctx_, t);
    if (done_count_.fetch_add(1, std::memory_order_acq_rel) + 1 ==
        static_cast<std::uint32_t>(size_ - 1)) {
      done_gen_.fetch_add(1, std::memory_order_acq_rel);
      done_gen_.notify_all();
    }
  }
}

void rebalance_blocks(std::span<std::int64_t> bounds, std::span<const double> busy) {
  constexpr std::size_t kMaxBlocks = 64;  // targets live on the stack (called in the time loop)
  const std::size_t t_count = busy.size();
  if (t_count < 2 || t_count > kMaxBlocks || bounds.size() != t_count + 1) return;
  double total = 0.0, worst = 0.0;
  for (const double b : busy) {
    total += b;
    worst = std::max(worst, b);
  }
  const double mean = total / static_cast<double>(t_count);
  if (!(mean > 0.0) || worst < 1.02 * mean) return;
  const std::int64_t n = bounds[t_count];
  // Targets from the old boundaries (all computed before any is moved).
  std::int64_t moved_to[kMaxBlocks];
  const std::size_t inner = t_count - 1;
  std::size_t block = 0;
  double cost_before = 0.0;  // cost of the blocks before `block`
  for (std::size_t k = 1; k <= inner; ++k) {
    const double goal = mean * static_cast<double>(k);
    while (block + 1 < t_count && cost_before + busy[block] < goal) cost_before += busy[block++];
    const double len = static_cast<double>(bounds[block + 1] - bounds[block]);
    const double frac = busy[block] > 0.0 ? (goal - cost_before) / busy[block] : 0.5;
    const double target = static_cast<double>(bounds[block]) + std::clamp(frac, 0.0, 1.0) * len;
    const double half_way = 0.5 * (static_cast<double>(bounds[k]) + target);
    moved_to[k] = static_cast<std::int64_t>(std::llround(half_way));
  }
  for (std::size_t k = 1; k <= inner; ++k) {
    const auto lo = bounds[k - 1] + 1;
    const auto hi = n - static_cast<std::int64_t>(t_count - k);
    bounds[k] = std::clamp(moved_to[k], lo, std::max(lo, hi));
  }
}

}  // namespace segmix::dem::detail
