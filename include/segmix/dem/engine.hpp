#pragma once
// Engine: the DEM time integrator for a box periodic in x and z, bounded in y by a fixed bottom
// wall (y = 0) and an optional massive top wall free in y. It owns the particles (SoA, sorted by
// cell at each rebuild), the Verlet neighbour list with its tangential-spring history, and
// advances everything with symplectic Euler (v += F/m dt, then x += v dt).
//
// Threads: a persistent team (src/dem/detail/team.hpp), used for the time steps and the
// rebuild's loops (no OpenMP: a second runtime's spinning workers would compete with the team
// for the cores). Each thread owns one contiguous block of particles for both passes of a
// step; the blocks are rebalanced from each thread's measured busy time (the bed is denser, with
// more contacts, at the bottom, so equal particle counts are unequal work). The partition never
// changes a result, only who computes it.
//
// Steps run in regions of up to 32 without a barrier: each thread waits only for the blocks it
// exchanges data with, and only where it must (see Engine::run_region). Because a thread may
// start the next step's pair pass before all others have finished the current step, the
// rebuild decision of step s applies after step s + 1. The top-wall force is summed exactly
// (fixed point), so every thread advances its own bitwise-equal copy of the wall.
//
// Neighbour search: a cell grid of size >= 2 r_max + skin. No contact is missed while every
// particle is within skin/2 of its position at the last build; the list is rebuilt one step
// after a particle has moved more than 0.4 skin, and if that particle is already beyond
// 0.5 skin (the next step would use an incomplete list) the run stops with an
// InstabilityError. The list is a HALF list
// (each pair once, under its lower index). A step is two parallel passes with no write
// conflicts: (A) every pair is evaluated once and its force stored in its entry; (B) every
// particle gathers its entries and the reverse entries that name it, in a fixed order, adds
// walls, gravity and the stabilising force, and is integrated. The summation order depends
// only on the list, never on the thread count: results are bitwise identical for any number
// of threads. Spring history is carried across rebuilds, reorderings and periodic wraps (it
// is keyed by the pair, not by the image).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "segmix/dem/contact_kernels.hpp"
#include "segmix/dem/particles.hpp"

namespace segmix::dem {

/// 128-bit integer of the exact (fixed-point) top-wall force sum (GCC/Clang extension).
__extension__ typedef __int128 FixedForce;

namespace detail {
class Team;
struct Lane;
}  // namespace detail

/// Owner of the engine's thread team and its lanes; a copied engine starts without threads
/// (created on its first step), so engines copy like values.
struct TeamSlot {
  std::unique_ptr<detail::Team> team;
  std::unique_ptr<detail::Lane[]> lanes;
  TeamSlot();
  TeamSlot(const TeamSlot&);
  TeamSlot& operator=(const TeamSlot&);
  TeamSlot(TeamSlot&&) noexcept;
  TeamSlot& operator=(TeamSlot&&) noexcept;
  ~TeamSlot();
};

/// Raised when the integration goes unstable (NaN, overlap beyond the limit, a particle through
/// a wall). The message says which particle and why.
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EngineParams {
  ContactLaw law;             // contact law (manuscript defaults)
  double dt = 1.25e-4 / 40;   // s, time step; default t_c/40
  double gravity = 9.8;       // m/s^2, acts along -y; default 9.8
  double length = 0.035;      // m, periodic box length in x (l); default 0.035
  double width = 0.035;       // m, periodic box width in z (w); default 0.035
  double skin = 3e-4;         // m, Verlet skin > 0; default 0.3 mm
  bool bottom_wall = true;    // flat frictional plane at y = 0; default on
  bool top_wall = true;       // massive plane free in y; default on
  int threads = 1;            // -, worker threads >= 1; default 1
  double max_overlap = 0.2;   // -, instability limit on delta / min(r_i, r_j); default 0.2
  long check_interval = 500;  // steps between instability checks; default 500
};

/// The top wall: a flat frictional plane of mass M, free in y, translating at ux in x.
struct TopWall {
  double y = 0.0;        // m, position
  double vy = 0.0;       // m/s, vertical velocity
  double ux = 0.0;       // m/s, imposed streamwise velocity
  double mass = 0.0;     // kg, M = P l w / g
  double force = 0.0;    // N, y-force of the particles on the wall at the last evaluation
  bool fixed = false;    // held in place (not integrated), e.g. while the bed first settles
  double damping = 0.0;  // 1/s, drag rate on vy (implicit), used only while settling; default 0
};

/// Streamwise stabilising force F_x = A_i (gdot y - u_x), A_i = k_A P(y) d_i^2/(gdot d_bar),
/// P(y) = P_top + rho_B g (h - y) (MODEL.md section 6).
struct Stabiliser {
  bool active = false;      // applied only while shearing
  double gain = 0.0;        // -, k_A
  double shear_rate = 0.0;  // 1/s, gdot
  double d_bar = 0.0;       // m
  double p_top = 0.0;       // Pa, overburden P
  double rho_B_g = 0.0;     // Pa/m, rho_B g
  double height = 0.0;      // m, h
};

/// Force of one pair evaluation, kept per list entry for the gather pass.
struct PairForce {
  Vec3 force;  // N, on i (j receives the negative)
  Vec3 arm;    // N, n x F_t: the torque on i is -r_i arm, on j -r_j arm
};

/// Half neighbour list (CSR): particle i lists the j > i within r_i + r_j + skin, each entry
/// with its tangential spring (oriented with n from j to i). The reverse index lists, for
/// each j, the entries that name it, in entry order.
struct NeighbourList {
  std::vector<std::int64_t> offset;     // size N+1
  std::vector<std::int32_t> neighbour;  // j of each entry
  std::vector<Vec3> spring;             // m, tangential spring beta of entry (i, j)
  // derived from the above (rebuilt by Engine::rebuild_reverse_index), not state:
  std::vector<std::int64_t> rev_offset;  // size N+1
  std::vector<std::int64_t> rev_entry;   // entries k with neighbour[k] == j, by j
  std::vector<PairForce> pair;           // per entry, the pair force of the current step
};

class Engine {
 public:
  Engine(EngineParams params, Particles particles, TopWall wall = {});

  const EngineParams& params() const noexcept { return params_; }
  Particles& particles() noexcept { return p_; }
  const Particles& particles() const noexcept { return p_; }
  TopWall& top_wall() noexcept { return wall_; }
  const TopWall& top_wall() const noexcept { return wall_; }
  Stabiliser& stabiliser() noexcept { return stab_; }
  const NeighbourList& neighbours() const noexcept { return list_; }
  NeighbourList& neighbours() noexcept { return list_; }

  double time() const noexcept { return time_; }
  void set_time(double t) noexcept { time_ = t; }
  std::int64_t steps() const noexcept { return steps_; }
  void set_steps(std::int64_t s) noexcept { steps_ = s; }
  std::int64_t rebuilds() const noexcept { return rebuilds_; }
  void set_rebuilds(std::int64_t r) noexcept { rebuilds_ = r; }
  void set_threads(int threads);
  bool needs_rebuild() const noexcept { return need_rebuild_; }
  void set_needs_rebuild(bool b) noexcept { need_rebuild_ = b; }
  /// A particle passed the rebuild trigger in the last step: rebuild after the next one.
  bool rebuild_after_next_step() const noexcept { return rebuild_after_step_; }
  void set_rebuild_after_next_step(bool b) noexcept { rebuild_after_step_ = b; }

  /// Advance n steps (in regions that end at rebuilds, stability checks and rebalancing).
  void run(std::int64_t n);
  /// One symplectic Euler step: forces at (x, v), then v, then x; wrap; rebuild if needed.
  void step() { run(1); }
  /// Rebuild the neighbour list (and reorder particles by cell), carrying spring history.
  void rebuild();
  /// Check for NaN, excessive overlap, particles through walls; throw InstabilityError.
  void check_stability() const;

  /// Minimum-image displacement in x (or z), exactly antisymmetric.
  double wrap_dx(double d) const noexcept {
    if (d > half_l_) return d - params_.length;
    if (d < -half_l_) return d + params_.length;
    return d;
  }
  double wrap_dz(double d) const noexcept {
    if (d > half_w_) return d - params_.width;
    if (d < -half_w_) return d + params_.width;
    return d;
  }

  /// Total translational kinetic energy (J), summed in index order.
  double kinetic_energy() const;
  /// Bytes held by the particle arrays and the neighbour list (capacity).
  std::size_t memory_bytes() const;

 private:
  // What a thread's pass B reports back: rebuild trigger, hard skin limit, top-wall force.
  struct GatherResult {
    bool moved = false;          // a particle moved more than the rebuild trigger
    bool skin_exceeded = false;  // ... more than half the skin (contacts could be missed)
    FixedForce top_force = 0;    // fixed-point sum of the particles' push on the top wall
  };
  std::int64_t run_region(std::int64_t max_steps);
  void prepare_region_bounds();
  void pair_pass(std::int64_t begin, std::int64_t end);
  void gather_and_integrate(std::int64_t begin, std::int64_t end, const TopWall& wall,
                            GatherResult& out);
  void advance_top_wall(TopWall& wall, FixedForce top_force) const;
  detail::Team& team();
  void reset_partition(int threads, std::int64_t n);
  void rebalance();

 public:
  /// Recompute the state derived from the list and the particles (after a rebuild or a
  /// restore): the reverse index from offset/neighbour, and the wall-spring flags from the
  /// stored wall springs.
  void rebuild_reverse_index();

 private:
  EngineParams params_;
  ContactCoefficients coef_;
  Particles p_;
  TopWall wall_;
  Stabiliser stab_;
  NeighbourList list_;
  // Per particle: bit 0 if its bottom-wall spring may be non-zero (it touched the wall at the
  // last step), bit 1 the same for the top wall. Derived from the springs after a rebuild or
  // restore; spares the gather reading six spring arrays for the particles away from walls.
  std::vector<std::uint8_t> wall_springs_;
  double half_l_ = 0.0;
  double half_w_ = 0.0;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  std::int64_t rebuilds_ = 0;
  bool need_rebuild_ = true;
  bool rebuild_after_step_ = false;

  // scratch buffers reused by rebuild() (no allocation in the time loop once grown)
  std::vector<std::int32_t> cell_of_, cell_start_, order_, tmp_neigh_, tmp_count_;
  std::vector<double> scratch_d_;
  std::vector<std::int32_t> scratch_i_;
  std::vector<std::int64_t> scratch_rev_;
  NeighbourList old_list_;
  TeamSlot team_;
  // Load balance: block boundaries (size threads + 1), the same for both passes.
  std::vector<std::int64_t> split_;
  std::vector<double> scratch_busy_;
  int steps_since_rebalance_ = 0;
  // Region bookkeeping, derived from the list and split_ (recomputed when either changes):
  // per particle, the largest neighbour index of its row and the smallest index whose row
  // names it; per thread, where its pass A starts needing the next blocks' particles and where
  // its pass B stops needing the previous blocks' pair forces.
  std::vector<std::int32_t> row_max_neighbour_, min_reverse_owner_;
  std::vector<std::int64_t> outer_begin_, boundary_end_;
  bool region_bounds_dirty_ = true;
  std::int64_t region_steps_ = 0;  // steps taken by the last region (written by thread 0)
  TopWall region_wall_;            // thread 0's copy of the wall at the end of the last region
  std::size_t capacity_ = 48;
};

}  // namespace segmix::dem
