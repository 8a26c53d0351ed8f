#pragma once
// Team: a persistent group of threads for the engine's time steps. Members synchronise point
// to point: each publishes its progress in a counter (Lane) and waits on the counters of the
// members it exchanges data with, spinning briefly and then sleeping (futex, through C++20
// std::atomic::wait).
//
// Why not OpenMP: libgomp spins for about 300,000 iterations before sleeping, fixed when the
// library loads (GOMP_SPINCOUNT). On a machine shared with other work a descheduled team member
// then costs a whole scheduler slice at every synchronisation: measured on the 2-core
// development machine with one competing process, 2 threads ran at 1.7-2.3 M particle-steps/s
// with the OpenMP default against 5-8 M with this team. These waits spin for a bounded time
// (200 us: enough to absorb the load imbalance of a pass) and then block.
//
// The caller splits the work into contiguous blocks (the Scheduler keeps the boundaries and
// moves them with rebalance_blocks); the partition decides only who computes what.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <span>
#include <thread>
#include <utility>
#include <vector>

#include "segmix/dem/scheduler.hpp"  // ExactSum

namespace segmix::dem::detail {

class Team {
 public:
  explicit Team(int threads);
  ~Team();
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;

  int size() const noexcept { return size_; }

  /// Run job(t) on every member t = 0..size-1 (t = 0 on the calling thread); return when all
  /// have finished. No allocation: the job is passed by reference.
  template <class F>
  void run(F& job) {
    run_impl([](void* ctx, int t) { (*static_cast<F*>(ctx))(t); }, &job);
  }

  /// Wait until `counter` >= k (acquire), spinning for the team's spin time and then sleeping.
  /// Returns the seconds spent waiting (0 without a clock read when it already holds).
  double wait_at_least(const std::atomic<std::uint32_t>& counter, std::uint32_t k) const;
  /// Set `counter` to k (release) and wake its sleepers.
  static void publish(std::atomic<std::uint32_t>& counter, std::uint32_t k) {
    counter.store(k, std::memory_order_release);
    counter.notify_all();
  }

  /// [begin, end) of member t's share of n items (contiguous static blocks).
  static void split(std::int64_t n, int t, int size, std::int64_t& begin, std::int64_t& end) {
    const std::int64_t q = n / size, r = n % size;
    begin = t * q + (t < r ? t : r);
    end = begin + q + (t < r ? 1 : 0);
  }

 private:
  void run_impl(void (*fn)(void*, int), void* ctx);
  void worker(int t);
  // Spin (for spin_) and then sleep on `word` until done(value) holds.
  template <class Done>
  void spin_then_sleep(const std::atomic<std::uint32_t>& word, Done done) const;
  void wait_until_changed(const std::atomic<std::uint32_t>& word, std::uint32_t seen) const;

  int size_;
  std::chrono::microseconds spin_;
  std::vector<std::thread> threads_;
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::atomic<std::uint32_t> start_gen_{0};
  std::atomic<std::uint32_t> done_count_{0};
  std::atomic<std::uint32_t> done_gen_{0};
  std::atomic<bool> stop_{false};
};

/// One team member's progress through a multi-step region of the scheduler, read by the others
/// (point-to-point dependencies instead of barriers). Each counter has its own cache line, so
/// that polling one never steals the line its owner is about to write.
struct alignas(64) Lane {
  alignas(64) std::atomic<std::uint32_t> a_done{0};      // last region step whose pass A is done
  alignas(64) std::atomic<std::uint32_t> b_done{0};      // ... whose pass B is done
  alignas(64) std::atomic<std::uint32_t> flag_first{0};  // first step with a flag (region end)
  std::atomic<std::uint32_t> alarm_first{0};             // first step with an alarm
  ExactSum sum[2] = {0, 0};  // its block's share of the step's exact sum, by step parity
  double busy = 0.0;         // s, time not spent waiting since the last rebalance
};

/// Move the boundaries of contiguous blocks (bounds[0] = 0 < ... < bounds[T] = n) towards an
/// equal share of the measured cost: the cost density inside each block is taken as uniform
/// (its busy time over its length), each inner boundary moves half-way to where the cumulative
/// cost reaches t/T of the total (halving damps timing noise), and every block keeps at least
/// one item. Nothing moves while the busiest block is within 2 % of the mean, or for more than
/// 64 blocks.
void rebalance_blocks(std::span<std::int64_t> bounds, std::span<const double> busy);

/// A block's items split by whether a pass on them must wait for another block: `free` and
/// `dependent` are disjoint runs [begin, end) covering [b, e), each in increasing order.
struct DependencyRuns {
  std::vector<std::pair<std::int64_t, std::int64_t>> free, dependent;
};
/// The runs of [b, e) for which dependent(i) holds, and the rest. Two dependent runs closer
/// than `min_gap` items are merged (the items between then only wait earlier than they must),
/// so that a block whose dependencies are scattered still makes a few calls, not many.
template <class Dependent>
void split_dependency_runs(std::int64_t b, std::int64_t e, Dependent dependent,
                           std::int64_t min_gap, DependencyRuns& out) {
  out.free.clear();
  out.dependent.clear();
  for (std::int64_t i = b; i < e;) {
    if (!dependent(i)) {
      ++i;
      continue;
    }
    std::int64_t end = i + 1;
    for (std::int64_t k = end; k < e && k < end + min_gap; ++k)
      if (dependent(k)) end = k + 1;
    if (!out.dependent.empty() && i - out.dependent.back().second < min_gap)
      out.dependent.back().second = end;
    else
      out.dependent.emplace_back(i, end);
    i = end;
  }
  std::int64_t next = b;
  for (const auto& [lo, hi] : out.dependent) {
    if (lo > next) out.free.emplace_back(next, lo);
    next = hi;
  }
  if (next < e) out.free.emplace_back(next, e);
}

}  // namespace segmix::dem::detail
