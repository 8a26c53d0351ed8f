#pragma once
// Team: a persistent group of threads for the engine's time step, with a barrier that spins
// briefly and then sleeps (futex, through C++20 std::atomic::wait).
//
// Why not OpenMP's barrier: libgomp spins for about 300,000 iterations before sleeping, fixed
// when the library loads (GOMP_SPINCOUNT). On a machine shared with other work a descheduled
// team member then costs a whole scheduler slice at each of the two barriers per step: measured
// on the 2-core development machine with one competing process, 2 threads ran at 1.7-2.3 M
// particle-steps/s with the OpenMP default against 5-8 M with this team. This barrier spins
// for a bounded time (200 us: enough to absorb the load imbalance of a pass) and then blocks.
//
// Work is split statically by the caller (thread t of T takes the same index range every
// step), so the partition, like the results, is a pure function of (n, T).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <span>
#include <thread>
#include <vector>

namespace segmix::dem::detail {

class Team {
 public:
  explicit Team(int threads);
  ~Team();
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;

  int size() const noexcept { return size_; }

  /// Run job(t) on every member t = 0..size-1 (t = 0 on the calling thread); return when all
  /// have finished. job may call barrier(). No allocation: the job is passed by reference.
  template <class F>
  void run(F& job) {
    run_impl([](void* ctx, int t) { (*static_cast<F*>(ctx))(t); }, &job);
  }

  /// All members wait until every member has arrived.
  void barrier();

  /// [begin, end) of member t's share of n items (contiguous static blocks).
  static void split(std::int64_t n, int t, int size, std::int64_t& begin, std::int64_t& end) {
    const std::int64_t q = n / size, r = n % size;
    begin = t * q + (t < r ? t : r);
    end = begin + q + (t < r ? 1 : 0);
  }

 private:
  void run_impl(void (*fn)(void*, int), void* ctx);
  void worker(int t);
  void wait_until_changed(std::atomic<std::uint32_t>& word, std::uint32_t seen);

  int size_;
  std::chrono::microseconds spin_;
  std::vector<std::thread> threads_;
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  std::atomic<std::uint32_t> start_gen_{0};
  std::atomic<std::uint32_t> done_count_{0};
  std::atomic<std::uint32_t> done_gen_{0};
  std::atomic<std::uint32_t> bar_count_{0};
  std::atomic<std::uint32_t> bar_gen_{0};
  std::atomic<bool> stop_{false};
};

/// Move the boundaries of contiguous blocks (bounds[0] = 0 < ... < bounds[T] = n) towards an
/// equal share of the measured cost: the cost density inside each block is taken as uniform
/// (its busy time over its length), each inner boundary moves half-way to where the cumulative
/// cost reaches t/T of the total (halving damps timing noise), and every block keeps at least
/// one item. Nothing moves while the busiest block is within 2 % of the mean, or for more than
/// 64 blocks.
void rebalance_blocks(std::span<std::int64_t> bounds, std::span<const double> busy);

}  // namespace segmix::dem::detail
