#pragma once
// Scheduler: runs the steps of a two-pass time loop on a team of threads, without a barrier per
// step, and balances the work between them (docs/dem.md section 3). It knows nothing of the
// physics: it sees items 0..N-1 (the particles), two passes per step, and where the passes of
// neighbouring blocks depend on each other.
//
//   blocks   thread t owns the items [split[t], split[t+1]) for both passes of every step
//   pass A   (rows) of item i reads items up to reach_a[i] (>= i) and writes only i's row
//   pass B   (gather) of item j reads the rows of items down to reach_b[j] (<= j) and writes j
//   waits    before the rows of its pass A(s) that reach past its block, thread t waits for
//            the higher blocks' pass B(s-1); before its pass B(s), for every block's pass
//            B(s-1) (the step's exact sum, below); before the items of its pass B(s) that
//            lower rows name, for the lower blocks' pass A(s). Everything else overlaps: each
//            pass does its free runs first, then waits, then its dependent runs.
//   sum      each pass B returns an exact (integer) sum; before pass B(s) every thread is handed
//            the total of step s-1, the same bits on every thread whatever the partition
//   flag     a pass B may raise a flag: the region then ends after the NEXT step (a thread may
//            already be in it), on every thread at the same step; an alarm raised with the
//            first flag is reported with it
//   balance  every 32 steps the block boundaries move half-way towards an equal share of the
//            measured busy time (detail::rebalance_blocks); the partition changes who computes
//            an item, never the order of any sum.
//
// The team is persistent (src/dem/detail/team.hpp); a copied scheduler starts without threads.

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

namespace segmix::dem {

/// Raised when the operating system refuses to start the requested threads (a process limit,
/// ulimit -u, or no memory for their stacks); the threads already started are joined first.
class ThreadStartError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// 128-bit integer of the exact (fixed-point) sums the passes return (GCC/Clang extension).
__extension__ typedef __int128 ExactSum;

namespace detail {
class Team;
struct Lane;
struct DependencyRuns;
}  // namespace detail

/// What one pass B of one block reports.
struct PassReport {
  bool flag = false;   // end the region after the next step
  bool alarm = false;  // reported if raised in the step of the first flag
  ExactSum sum = 0;    // this block's share of the step's exact sum
};

/// The two passes of a step, as the scheduler calls them (thread t, items [begin, end)).
class StepPasses {
 public:
  virtual ~StepPasses() = default;
  virtual void pass_a(int t, std::int64_t begin, std::int64_t end) = 0;
  /// Before pass B of every step but a region's first: the exact total of the previous step.
  virtual void before_pass_b(int t, ExactSum previous_total) = 0;
  virtual void pass_b(int t, std::int64_t begin, std::int64_t end, PassReport& report) = 0;
};

/// How a region ended.
struct RegionResult {
  std::uint32_t steps = 0;       // steps taken
  ExactSum last_total = 0;       // exact total of the last step's pass B
  std::uint32_t first_flag = 0;  // region step of the first flag (0: none)
  bool alarm = false;            // an alarm in that step
};

class Scheduler {
 public:
  explicit Scheduler(int threads = 1);
  Scheduler(const Scheduler&);
  Scheduler& operator=(const Scheduler&);
  Scheduler(Scheduler&&) noexcept;
  Scheduler& operator=(Scheduler&&) noexcept;
  ~Scheduler();

  int threads() const noexcept { return threads_; }
  void set_threads(int threads);
  /// The team for n items (created, or re-partitioned evenly, when the thread count or n
  /// changed).
  detail::Team& team(std::int64_t n);
  /// Block boundaries (size threads + 1).
  std::span<const std::int64_t> split() const noexcept { return split_; }

  /// The pass dependencies of a half list in CSR form (row i names the items neighbour[k],
  /// k in [offset[i], offset[i+1]), all > i); call after every change of the list.
  void set_dependencies(std::span<const std::int64_t> offset,
                        std::span<const std::int32_t> neighbour);

  /// The longest region that keeps the balancing on schedule, at most n steps.
  std::int64_t region_limit(std::int64_t n) const;
  /// Run up to max_steps (>= 1) steps; with single_step exactly one. Rebalances when due.
  RegionResult run_region(std::uint32_t max_steps, bool single_step, StepPasses& passes);

  std::size_t memory_bytes() const;

 private:
  void reset_partition(std::int64_t n);
  void prepare_region_bounds();
  void rebalance();

  int threads_;
  std::unique_ptr<detail::Team> team_;
  std::unique_ptr<detail::Lane[]> lanes_;
  std::vector<std::int64_t> split_;
  std::vector<double> scratch_busy_;
  int steps_since_rebalance_ = 0;
  // Per item, the largest item of its row and the smallest item whose row names it; per
  // thread, the runs of its rows that name a higher block's items (pass A waits before them)
  // and of its items that lower blocks' rows name (pass B waits before them), derived from
  // the above and split_. With the cells sorted along an open axis (y) these are one run at
  // the block's top and one at its bottom; along a periodic one (x), a run at each end.
  std::vector<std::int32_t> row_max_neighbour_, min_reverse_owner_;
  std::vector<detail::DependencyRuns> pass_a_runs_, pass_b_runs_;
  bool region_bounds_dirty_ = true;
};

}  // namespace segmix::dem
