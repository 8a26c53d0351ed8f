// The barrier-free region loop and the load balance (include/segmix/dem/scheduler.hpp).
//
// A region of steps s = 1..K runs on the team without a barrier. Thread t owns items [b, e)
// for both passes. With a half list (row i names only j > i) the data flow is:
//   pass A of t reads its own items and those of higher blocks (the j), and writes its rows;
//   pass B of t reads its rows and the lower blocks' rows that name its items, and writes
//     its items.
// So a thread waits only for:
//   (1) before the rows of pass A(s) that reach past e (its dependent rows): the higher
//       blocks' pass B(s-1) (their items are current, and they have read what the rows are
//       about to overwrite);
//   (2) before pass B(s): every block's pass B(s-1), for the exact total of step s-1 and for
//       the flags;
//   (3) before the items of pass B(s) that lower rows name (its dependent items): the lower
//       blocks' pass A(s).
// Each pass runs a block's free runs first and its dependent runs after the wait. Cell-sorted
// with y slowest, the dependent rows of a block are its top cell layer and its dependent items
// its bottom one; with x slowest (periodic), a layer at each end, the wrap's included. The
// rest of each pass overlaps the other threads' progress, so a thread waits only when the
// blocks drift out of balance within a step.
//
// A flag raised in pass B(s) ends the region after step s+1: by then another thread may
// already be in pass A(s+1), whose effects cannot be undone, so every thread finishes it.
#include "segmix/dem/scheduler.hpp"

#include <algorithm>
#include <chrono>

#include "detail/team.hpp"

namespace segmix::dem {

namespace {
// Steps of busy time accumulated before the blocks are rebalanced: long enough that timer
// jitter and a stray interrupt average out (a few ms of work on the standard cell), short
// enough to follow the bed's slow changes.
constexpr int kRebalanceInterval = 32;
// Dependent runs closer than this many items are merged (detail::split_dependency_runs): a
// pass call costs little, but a block's dependent rows should stay a few runs, not hundreds.
constexpr std::int64_t kMinFreeRun = 64;
}  // namespace

Scheduler::Scheduler(int threads) : threads_(std::max(1, threads)) {}
// A copy starts without threads (created on its first region), so engines copy like values.
Scheduler::Scheduler(const Scheduler& o)
    : threads_(o.threads_),
      split_(o.split_),
      steps_since_rebalance_(o.steps_since_rebalance_),
      row_max_neighbour_(o.row_max_neighbour_),
      min_reverse_owner_(o.min_reverse_owner_),
      pass_a_runs_(o.pass_a_runs_),
      pass_b_runs_(o.pass_b_runs_),
      region_bounds_dirty_(o.region_bounds_dirty_) {}
Scheduler& Scheduler::operator=(const Scheduler& o) {
  if (this != &o) *this = Scheduler(o);
  return *this;
}
Scheduler::Scheduler(Scheduler&&) noexcept = default;
Scheduler& Scheduler::operator=(Scheduler&&) noexcept = default;
Scheduler::~Scheduler() = default;

void Scheduler::set_threads(int threads) { threads_ = std::max(1, threads); }

detail::Team& Scheduler::team(std::int64_t n) {
  if (!team_ || team_->size() != threads_) {
    team_ = std::make_unique<detail::Team>(threads_);
    lanes_ = std::make_unique<detail::Lane[]>(static_cast<std::size_t>(threads_));
  }
  const auto blocks = static_cast<std::size_t>(threads_) + 1;
  if (split_.size() != blocks || split_.back() != n) reset_partition(n);
  return *team_;
}

void Scheduler::reset_partition(std::int64_t n) {
  const auto t_count = static_cast<std::size_t>(threads_);
  split_.assign(t_count + 1, 0);
  for (int t = 0; t < threads_; ++t) {
    std::int64_t b = 0, e = 0;
    detail::Team::split(n, t, threads_, b, e);
    split_[static_cast<std::size_t>(t) + 1] = e;
  }
  for (std::size_t t = 0; t < t_count; ++t) lanes_[t].busy = 0.0;
  steps_since_rebalance_ = 0;
  region_bounds_dirty_ = true;
}

void Scheduler::rebalance() {
  const std::size_t t_count = split_.size() - 1;
  std::vector<double>& busy = scratch_busy_;  // no allocation once grown
  busy.resize(t_count);
  for (std::size_t t = 0; t < t_count; ++t) {
    busy[t] = lanes_[t].busy;
    lanes_[t].busy = 0.0;
  }
  detail::rebalance_blocks(split_, busy);
  steps_since_rebalance_ = 0;
  region_bounds_dirty_ = true;
}

void Scheduler::set_dependencies(std::span<const std::int64_t> offset,
                                 std::span<const std::int32_t> neighbour) {
  const std::size_t n = offset.size() - 1;
  row_max_neighbour_.assign(n, -1);
  min_reverse_owner_.resize(n);
  for (std::size_t j = 0; j < n; ++j) min_reverse_owner_[j] = static_cast<std::int32_t>(j);
  for (std::size_t i = 0; i < n; ++i)
    for (std::int64_t k = offset[i]; k < offset[i + 1]; ++k) {
      const std::int32_t j = neighbour[static_cast<std::size_t>(k)];
      row_max_neighbour_[i] = std::max(row_max_neighbour_[i], j);
      min_reverse_owner_[j] = std::min(min_reverse_owner_[j], static_cast<std::int32_t>(i));
    }
  region_bounds_dirty_ = true;
}

void Scheduler::prepare_region_bounds() {
  const int T = static_cast<int>(split_.size()) - 1;
  pass_a_runs_.resize(static_cast<std::size_t>(T));
  pass_b_runs_.resize(static_cast<std::size_t>(T));
  for (int t = 0; t < T; ++t) {
    const std::int64_t b = split_[t], e = split_[t + 1];
    const auto ts = static_cast<std::size_t>(t);
    detail::split_dependency_runs(
        b, e, [&](std::int64_t i) { return row_max_neighbour_[i] >= e; }, kMinFreeRun,
        pass_a_runs_[ts]);
    detail::split_dependency_runs(
        b, e, [&](std::int64_t i) { return min_reverse_owner_[i] < b; }, kMinFreeRun,
        pass_b_runs_[ts]);
  }
  region_bounds_dirty_ = false;
}

std::int64_t Scheduler::region_limit(std::int64_t n) const {
  if (threads_ > 1) n = std::min<std::int64_t>(n, kRebalanceInterval - steps_since_rebalance_);
  return std::min<std::int64_t>(n, std::int64_t{1} << 30);  // region steps are 32-bit
}

RegionResult Scheduler::run_region(std::uint32_t K, bool single_step, StepPasses& passes) {
  detail::Team& tm = *team_;
  const int T = tm.size();
  detail::Lane* lanes = lanes_.get();
  if (region_bounds_dirty_) prepare_region_bounds();
  for (int t = 0; t < T; ++t) {
    lanes[t].a_done.store(0, std::memory_order_relaxed);
    lanes[t].b_done.store(0, std::memory_order_relaxed);
    lanes[t].flag_first.store(0, std::memory_order_relaxed);
    lanes[t].alarm_first.store(0, std::memory_order_relaxed);
  }
  auto total = [&](std::uint32_t s) {
    ExactSum f = 0;
    for (int u = 0; u < T; ++u) f += lanes[u].sum[s & 1u];
    return f;
  };
  std::uint32_t region_steps = 0;
  auto job = [&](int t) {
    using clock = std::chrono::steady_clock;
    const auto t_begin = clock::now();
    double waited = 0.0;
    detail::Lane& me = lanes[t];
    const detail::DependencyRuns& runs_a = pass_a_runs_[static_cast<std::size_t>(t)];
    const detail::DependencyRuns& runs_b = pass_b_runs_[static_cast<std::size_t>(t)];
    std::uint32_t s = 1;
    for (;; ++s) {
      // pass A(s)
      for (const auto& [lo, hi] : runs_a.free) passes.pass_a(t, lo, hi);
      if (!runs_a.dependent.empty()) {
        for (int u = t + 1; u < T; ++u) waited += tm.wait_at_least(lanes[u].b_done, s - 1);
        for (const auto& [lo, hi] : runs_a.dependent) passes.pass_a(t, lo, hi);
      }
      detail::Team::publish(me.a_done, s);
      // pass B(s)
      if (s > 1) {
        for (int u = 0; u < T; ++u)
          if (u != t) waited += tm.wait_at_least(lanes[u].b_done, s - 1);
        passes.before_pass_b(t, total(s - 1));
      }
      PassReport r;
      for (const auto& [lo, hi] : runs_b.free) passes.pass_b(t, lo, hi, r);
      if (!runs_b.dependent.empty()) {
        for (int u = 0; u < t; ++u) waited += tm.wait_at_least(lanes[u].a_done, s);
        for (const auto& [lo, hi] : runs_b.dependent) passes.pass_b(t, lo, hi, r);
      }
      me.sum[s & 1u] = r.sum;
      if (r.flag && me.flag_first.load(std::memory_order_relaxed) == 0)
        me.flag_first.store(s, std::memory_order_relaxed);
      if (r.alarm && me.alarm_first.load(std::memory_order_relaxed) == 0)
        me.alarm_first.store(s, std::memory_order_relaxed);
      detail::Team::publish(me.b_done, s);
      // End of the region: its length, or a flag in step s-1 (every B(s-1) is done, so all
      // threads see the same flags and stop at the same step).
      if (s >= K || single_step) break;
      bool flagged = false;
      for (int u = 0; u < T; ++u) {
        const std::uint32_t m = lanes[u].flag_first.load(std::memory_order_relaxed);
        flagged = flagged || (m != 0 && m < s);
      }
      if (flagged) break;
    }
    me.busy += std::chrono::duration<double>(clock::now() - t_begin).count() - waited;
    if (t == 0) region_steps = s;
  };
  tm.run(job);

  RegionResult res;
  res.steps = region_steps;
  res.last_total = total(region_steps);
  for (int u = 0; u < T; ++u) {
    const std::uint32_t m = lanes[u].flag_first.load(std::memory_order_relaxed);
    if (m != 0 && (res.first_flag == 0 || m < res.first_flag)) res.first_flag = m;
  }
  for (int u = 0; u < T; ++u)
    res.alarm =
        res.alarm || (res.first_flag != 0 &&
                      lanes[u].alarm_first.load(std::memory_order_relaxed) == res.first_flag);
  if (T > 1 && (steps_since_rebalance_ += static_cast<int>(res.steps)) >= kRebalanceInterval)
    rebalance();
  return res;
}

std::size_t Scheduler::memory_bytes() const {
  return (row_max_neighbour_.capacity() + min_reverse_owner_.capacity()) * sizeof(std::int32_t);
}

}  // namespace segmix::dem
