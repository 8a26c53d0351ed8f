#pragma once
// Engine: the DEM time integrator for a box periodic in x and z, bounded in y by a fixed bottom
// wall (y = 0) and an optional massive top wall free in y (docs/dem.md sections 1 and 3). It
// owns the particles (SoA, sorted by cell at each rebuild) and composes the parts of a step:
//
//   neighbours.hpp  the cell grid, the half Verlet list and its spring carry-over (rebuilt one
//                   step after a particle has moved more than 0.4 skin; a particle already
//                   beyond 0.5 skin by then stops the run with an InstabilityError)
//   forces.hpp      pass A: each pair once, through the one contact geometry and the kernels
//                   of contact_kernels.hpp; its force and n x F_t are added to both particles'
//                   sums in fixed point (exact, so in any order), and stored in the list entry
//                   on the last step of a run() call (what the measurements read)
//   this file       pass B: each particle takes its sums, adds the walls (forces.hpp) and
//                   gravity, and is integrated by symplectic Euler:
//                     v(n+1) = v(n) + F(x(n), v(n)) dt/m,   x(n+1) = x(n) + v(n+1) dt
//   forcing.hpp     what the cell adds: body-forcing terms F = b - A v, taken implicitly in v
//                   (the shear cell's stabilising drag), evaluated block by block in pass B;
//                   and the top wall, a moving boundary with its own equation of motion
//   scheduler.hpp   the threads: regions of steps without barriers, load balance; its exact
//                   sum per step is the particles' push on the top wall (fixed point), so
//                   every thread advances its own bitwise-equal copy of the wall
//   wall grains     (particles.hpp: WallGrains) rows glued to a wall: pass B sums their pair
//                   forces like any particle's and hands them to the wall (the bottom's load,
//                   the push on the top wall) instead of integrating them; the bottom grains
//                   stay at rest, the top grains move with the wall at its velocity:
//                     x(n+1) = x(n) + u_wall dt,  y(n+1) = y_wall(n),  v = (u_wall, v_wall, 0)
//                   (y one step behind the wall: the wall's next height needs this step's sum;
//                   the lag is v_wall dt, nanometres, against micrometre overlaps)
//
// The contact sums are exact integers and every other sum is a particle's own: results are
// bitwise identical for any number of threads and any partition. Spring history is carried across
// rebuilds, reorderings and periodic wraps (it is keyed by the pair, not by the image).
//
// Checkpoints (docs/dem.md section 5): the engine writes its counters to the group /engine
// and has each part it owns write its own group (/particles, /neighbours, /top_wall, and one
// per forcing term, e.g. /stabiliser); reading them back restores the state bitwise, whatever
// the thread counts. A term's group is read into the term the engine already holds: whoever
// sets up the engine (ShearCell) adds its terms before reading a checkpoint.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "segmix/dem/contact_kernels.hpp"
#include "segmix/dem/forces.hpp"
#include "segmix/dem/forcing.hpp"
#include "segmix/dem/neighbours.hpp"
#include "segmix/dem/particles.hpp"
#include "segmix/dem/scheduler.hpp"

namespace segmix::io {
class H5Group;
}

namespace segmix::dem {

/// 128-bit integer of the exact (fixed-point) top-wall force sum (the scheduler's exact sum).
using FixedForce = ExactSum;

/// Raised when the integration goes unstable (NaN, overlap beyond the limit, a particle through
/// a wall). The message says which particle and why.
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How soft the contacts are: delta / min(r_i, r_j) over the touching pairs of the list at the
/// present positions. The DEM's plateau at high pressure and low shear rate moves with it
/// (docs/validation.md, "The contact stiffness at 10 1/s").
struct ContactOverlaps {
  std::size_t contacts = 0;  // touching pairs
  double mean = 0.0;         // -, mean relative overlap (0 without contacts)
  double max = 0.0;          // -, the largest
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
  PairKernel pair_kernel = PairKernel::automatic;  // pass A's implementation; default automatic
};

class Engine : private StepPasses {
 public:
  Engine(EngineParams params, Particles particles, TopWall wall = {});

  const EngineParams& params() const noexcept { return params_; }
  Particles& particles() noexcept { return p_; }
  const Particles& particles() const noexcept { return p_; }
  TopWall& top_wall() noexcept { return wall_; }
  const TopWall& top_wall() const noexcept { return wall_; }
  /// The body-forcing terms (forcing.hpp), added up in pass B in the order they were added.
  ForcingTerms& forcing() noexcept { return forcing_; }
  const ForcingTerms& forcing() const noexcept { return forcing_; }
  const NeighbourList& neighbours() const noexcept { return neighbours_.list(); }
  /// The particles' order since the last rebuild (where the threads' blocks meet).
  CellOrder cell_order() const noexcept { return neighbours_.order(); }
  /// The rows glued to the walls (none by default). Set before the first step, or with a
  /// rebuild pending: the first and last rows must be the grains.
  void set_wall_grains(WallGrains grains);
  WallGrains wall_grains() const noexcept { return grains_; }
  /// Move the top wall to height y, at rest in y, with its grains, and rebuild the list before
  /// the next step (the grains may have jumped by more than the skin).
  void place_top_wall(double y);
  /// The free particles' rows (all rows without wall grains).
  Rows free_rows() const noexcept { return grains_.free_rows(p_.size()); }

  double time() const noexcept { return time_; }
  std::int64_t steps() const noexcept { return steps_; }
  std::int64_t rebuilds() const noexcept { return rebuilds_; }
  void set_threads(int threads);
  bool needs_rebuild() const noexcept { return need_rebuild_; }
  /// A particle passed the rebuild trigger in the last step: rebuild after the next one.
  bool rebuild_after_next_step() const noexcept { return rebuild_after_step_; }

  /// Write the engine's state to the checkpoint root `root`: /engine (time, counters, pending
  /// rebuilds), /particles, /neighbours, /top_wall, and each forcing term's group.
  void write_checkpoint(const io::H5Group& root) const;
  /// Replace the state by the one write_checkpoint wrote to `root` (the parameters stay this
  /// engine's). Throws config::InputError naming the file and the dataset when a part is
  /// missing or inconsistent.
  void read_checkpoint(const io::H5Group& root);

  /// Advance n steps (in regions that end at rebuilds, stability checks and rebalancing).
  void run(std::int64_t n);
  /// One symplectic Euler step: forces at (x, v), then v, then x; wrap; rebuild if needed.
  void step() { run(1); }
  /// Rebuild the neighbour list (and reorder particles by cell), carrying spring history.
  void rebuild();
  /// Check for NaN, excessive overlap, particles through walls; throw InstabilityError.
  void check_stability() const;

  /// The periodic box and its minimum-image displacements (exactly antisymmetric).
  const PeriodicBox& box() const noexcept { return box_; }
  double wrap_dx(double d) const noexcept { return box_.wrap_dx(d); }
  double wrap_dz(double d) const noexcept { return box_.wrap_dz(d); }

  /// Total translational kinetic energy (J) of the free particles, summed in index order.
  double kinetic_energy() const;
  /// The relative overlaps of the contacts now (the list's touching pairs, wall grains too).
  ContactOverlaps contact_overlaps() const;
  /// Bytes held by the particle arrays and the neighbour list (capacity).
  std::size_t memory_bytes() const;

 private:
  /// Visit every touching pair (i, j) of the list at the present positions with its geometry
  /// and smaller radius: f(i, j, g, r_min). The one loop of the diagnostics over contacts.
  template <class F>
  void for_each_contact(F&& f) const;
  std::int64_t run_region(std::int64_t max_steps);
  // The two passes of a step, as the scheduler runs them on thread t.
  void pass_a(int t, std::int64_t begin, std::int64_t end) override;
  void before_pass_b(int t, ExactSum previous_total) override;
  void pass_b(int t, std::int64_t begin, std::int64_t end, PassReport& report) override;
  // Pass B: sum each particle's pair forces, add walls, gravity and the forcing terms,
  // integrate; report the rebuild trigger (flag), the skin limit (alarm) and the exact push
  // on the top wall (sum).
  void gather_and_integrate(std::int64_t begin, std::int64_t end, const TopWall& wall,
                            PassReport& out);
  // Add the forcing terms' b and A for the particles [begin, end) (<= kForcingBlock) to the
  // zeroed rows of `out`; kept out of line so that pass B's loop stays small.
  __attribute__((noinline)) void evaluate_forcing(std::int64_t begin, std::int64_t end,
                                                  LinearForceBlock& out) const;
  // Pass B of the wall grains among the rows [begin, end): their pair sums to their wall,
  // the top grains moved with it; adds to the report like gather_and_integrate.
  void move_wall_grains(std::int64_t begin, std::int64_t end, const TopWall& wall, PassReport& out);
  void advance_top_wall(TopWall& wall, FixedForce top_force) const;
  /// Recompute the state derived from the list and the particles (after a rebuild or a
  /// restore): the reverse index from offset/neighbour, the wall-spring flags from the
  /// stored wall springs, and the step constants. So radius, mass and their inverses change
  /// only with a rebuild (the fill's, or need_rebuild_ set).
  void rebuild_derived_arrays();

  EngineParams params_;
  ContactCoefficients coef_;
  PairKernel pair_kernel_ = PairKernel::scalar;  // params_.pair_kernel resolved for this CPU
  Particles p_;
  TopWall wall_;
  ForcingTerms forcing_;
  PeriodicBox box_;
  Neighbours neighbours_;
  WallGrains grains_;
  // Per particle: bit 0 if its bottom-wall spring or bottom_force entry may be non-zero (it
  // touched the wall at the last step), bit 1 the same for the top wall. Derived from those
  // arrays after a rebuild or restore; spares the gather reading six spring arrays and writing
  // the two wall-load arrays for the particles away from the walls.
  std::vector<std::uint8_t> wall_springs_;
  // Per particle, the values pass B reads that no step writes and the particle arrays do not
  // hold as such (the inverse mass and moment of inertia, and the position at the last
  // build), one 40 B record each, derived from the particle arrays after a rebuild or a
  // restore and read in sequence. Radius and mass come from the particle arrays, whose lines
  // pass A has just read: copying them too cost 24 B per particle and bought nothing
  // (docs/dem.md section 8). The particle arrays stay the state; the record is never written
  // back.
  struct StepConstants {
    double inv_mass, inv_inertia;  // 1/kg, 1/(kg m^2)
    double x_ref, y_ref, z_ref;    // m
  };
  std::vector<StepConstants> step_constants_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  std::int64_t rebuilds_ = 0;
  bool need_rebuild_ = true;
  bool rebuild_after_step_ = false;
  // Pass A stores the pair forces in the list this region (the last step of a run() call)
  bool store_pairs_ = true;

  Scheduler scheduler_;
  // Each thread's copy of the top wall during a region (advanced bitwise-equally by all), one
  // cache line each.
  struct alignas(64) ThreadWall {
    TopWall wall;
  };
  std::vector<ThreadWall> thread_walls_;
};

}  // namespace segmix::dem
