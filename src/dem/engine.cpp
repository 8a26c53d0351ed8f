#include "segmix/dem/engine.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>

#include "detail/team.hpp"
#include "segmix/io/hdf5_group.hpp"

namespace segmix::dem {

namespace {
// Bits of Engine::wall_springs_.
constexpr std::uint8_t kBottomSpring = 1;
constexpr std::uint8_t kTopSpring = 2;
}  // namespace

Engine::Engine(EngineParams params, Particles particles, TopWall wall)
    : params_(params),
      coef_(make_coefficients(params.law)),
      p_(std::move(particles)),
      wall_(wall),
      box_(params.length, params.width),
      neighbours_(params.skin),
      scheduler_(params.threads) {
  if (!(params_.dt > 0.0)) throw std::invalid_argument("dem::Engine: dt must be > 0");
  if (!(params_.skin > 0.0)) throw std::invalid_argument("dem::Engine: skin must be > 0");
  if (params_.threads < 1) params_.threads = 1;
  pair_kernel_ = resolve(params_.pair_kernel);
  if (pair_kernel_ == PairKernel::avx512 && !avx512_available())
    throw std::invalid_argument("dem::Engine: the AVX-512 pair kernel needs a CPU with AVX-512");
}

void Engine::set_threads(int threads) {
  params_.threads = std::max(1, threads);
  scheduler_.set_threads(params_.threads);
  // With more than two threads the cross sums are added to, not first stored (ContactSums):
  // they must start from zero, which two threads' unflagged leftovers are not.
  LazyZeroArray& cross = neighbours_.list().cross;
  if (params_.threads > 2 && cross.size() > 0) cross.assign_zeros(cross.size());
}

// ---- time loop ------------------------------------------------------------------------------
//
// The steps run in regions on the scheduler (scheduler.hpp): pass A is the pair pass
// (pair_forces), pass B the gather and integration (gather_and_integrate), the exact sum of a
// step is the particles' push on the top wall, and the flag of a pass B is the rebuild
// trigger: a particle that has moved more than kRebuildTrigger skin since the last build. The
// region then ends one step later (another thread may already be in pass A(s+1), whose spring
// updates cannot be undone). A contact can be missed only if a particle moved beyond skin/2
// by step s+1; pass B(s) raises the alarm for this (kSkinLimit) and the run stops with an
// InstabilityError if it happened with the first trigger.

namespace {
// Fraction of the skin a particle may move before the list is rebuilt (after the next step),
// and the hard limit at that next step. A particle slower than 0.1 skin per step (30 um, or
// 10 m/s at the default skin and dt) can never reach the limit.
constexpr double kRebuildTrigger = 0.4;
constexpr double kSkinLimit = 0.5;
// The top-wall force is summed in fixed point (units of 2^-64 N) in 128-bit integers: exact,
// hence independent of the order of the terms and of the partition into blocks. Each term is
// rounded to 5e-20 N, far below the double rounding of the sum (~1e-17 N on the standard cell).
constexpr double kTopForceScale = 0x1p64;
inline FixedForce to_fixed(double f) {
  double s = f * kTopForceScale;
  if (!(std::fabs(s) < 0x1p120)) s = std::copysign(0x1p120, s);  // a blow-up; caught elsewhere
  return static_cast<FixedForce>(s);
}
}  // namespace

void Engine::run(std::int64_t n) {
  while (n > 0) {
    if (need_rebuild_) rebuild();
    const NeighbourList& nl = neighbours_.list();
    if (nl.sums.size() != 6 * p_.size() || nl.owner.size() != nl.neighbour.size() ||
        wall_springs_.size() != p_.size() || step_constants_.size() != p_.size())
      rebuild_derived_arrays();
    scheduler_.team(static_cast<std::int64_t>(p_.size()));
    std::int64_t len = n;
    if (params_.check_interval > 0)
      len = std::min(len, params_.check_interval - steps_ % params_.check_interval);
    len = scheduler_.region_limit(len);
    if (rebuild_after_step_) len = 1;
    // The last step of the call runs alone and stores the pair forces (what the measurements
    // read between calls); the others only sum them.
    if (n > 1) len = std::min(len, n - 1);
    store_pairs_ = n == 1;
    n -= run_region(std::max<std::int64_t>(1, len));
    if (params_.check_interval > 0 && steps_ % params_.check_interval == 0) check_stability();
  }
}

void Engine::pass_a(int t, std::int64_t begin, std::int64_t end) {
  // the rows from the next block's first on are another thread's: their sums are cross sums
  // (with two threads only block 0 adds to block 1's cross sums: plain adds)
  const PairPassTarget target{scheduler_.split()[static_cast<std::size_t>(t) + 1], store_pairs_,
                              scheduler_.threads() > 2};
  pair_forces(pair_kernel_, coef_, params_.dt, box_, p_, neighbours_.list(), begin, end, target);
}

void Engine::before_pass_b(int t, ExactSum previous_total) {
  // every thread advances its own bitwise-equal copy of the wall from the exact sum
  advance_top_wall(thread_walls_[static_cast<std::size_t>(t)].wall, previous_total);
}

void Engine::pass_b(int t, std::int64_t begin, std::int64_t end, PassReport& report) {
  gather_and_integrate(begin, end, thread_walls_[static_cast<std::size_t>(t)].wall, report);
}

std::int64_t Engine::run_region(std::int64_t max_steps) {
  const bool single_step = rebuild_after_step_;
  thread_walls_.resize(static_cast<std::size_t>(scheduler_.threads()));
  for (auto& w : thread_walls_) w.wall = wall_;
  const RegionResult r =
      scheduler_.run_region(static_cast<std::uint32_t>(max_steps), single_step, *this);
  const std::uint32_t steps = r.steps;
  wall_ = thread_walls_[0].wall;
  advance_top_wall(wall_, r.last_total);
  for (std::uint32_t k = 0; k < steps; ++k) time_ += params_.dt;
  steps_ += steps;
  if (single_step) {
    // The step after a trigger: its own flags do not matter, the list is rebuilt now.
    rebuild_after_step_ = false;
    need_rebuild_ = true;
  } else if (r.first_flag != 0) {
    if (r.alarm) {
      std::ostringstream m;
      m << "dem: when the neighbour-list rebuild trigger (" << kRebuildTrigger
        << " skin) was first passed, a particle was already more than " << kSkinLimit
        << " skin from where it was at the last build, so the step after it (t = " << time_
        << " s) may have missed contacts: the time step is too large for the velocities, or "
           "the run blew up";
      throw InstabilityError(m.str());
    }
    if (r.first_flag < steps)
      need_rebuild_ = true;
    else
      rebuild_after_step_ = true;
  }
  return steps;
}

// ---- forces and integration ----------------------------------------------------------------

namespace {
// Particle i's contact sums (forces.hpp): the force F and n x F_t (arm; torque = -r_i arm) of
// its contacts of this step, from its own block's rows and, where flagged, its cross sums from
// lower blocks; exact integers, converted once (to the nearest double). The own sums are then
// zeroed for the next step, the cross sums' flag cleared, and the cross sums themselves zeroed
// only where several blocks add to them (`zero_cross`, more than two threads: ContactSums).
__attribute__((always_inline)) inline void take_sums(std::int64_t i, std::int64_t* __restrict own,
                                                     std::int64_t* __restrict cross,
                                                     std::uint8_t* __restrict crossed,
                                                     bool any_cross, bool zero_cross, Vec3& f,
                                                     Vec3& arm) {
  std::int64_t* s = own + 6 * i;
  std::int64_t q[6] = {s[0], s[1], s[2], s[3], s[4], s[5]};
  s[0] = s[1] = s[2] = s[3] = s[4] = s[5] = 0;
  if (any_cross && crossed[i]) {
    std::int64_t* c = cross + 6 * i;
    for (int k = 0; k < 6; ++k) q[k] = wrapping_add(q[k], c[k]);
    if (zero_cross)
      for (int k = 0; k < 6; ++k) c[k] = 0;
    crossed[i] = 0;
  }
  constexpr double unit = 1.0 / kForceUnits;
  f = {static_cast<double>(q[0]) * unit, static_cast<double>(q[1]) * unit,
       static_cast<double>(q[2]) * unit};
  arm = {static_cast<double>(q[3]) * unit, static_cast<double>(q[4]) * unit,
         static_cast<double>(q[5]) * unit};
}
}  // namespace

// Pass B is compiled twice, for the baseline x86-64 and for AVX-512 (no FMA, so the arithmetic
// is the same IEEE operations in both: only the sums above use wider registers), and the
// loader picks the clone for the CPU. Not under ThreadSanitizer: the clone's resolver runs
// while the loader relocates, before TSan's runtime is up, and its instrumented code crashes.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__)
#define SEGMIX_CLONES __attribute__((target_clones("avx512f", "default")))
#else
#define SEGMIX_CLONES
#endif

SEGMIX_CLONES void Engine::gather_and_integrate(std::int64_t begin, std::int64_t end,
                                                const TopWall& wall, PassReport& out) {
  if (grains_.any()) {
    // the wall grains of [begin, end) go to their walls; the free rows between are integrated
    const Rows free = free_rows();
    const auto lo = static_cast<std::int64_t>(free.begin), hi = static_cast<std::int64_t>(free.end);
    move_wall_grains(begin, std::min(end, lo), wall, out);
    move_wall_grains(std::max(begin, hi), end, wall, out);
    begin = std::max(begin, lo);
    end = std::min(end, hi);
    if (begin >= end) return;
  }
  const ContactCoefficients c = coef_;
  const double dt = params_.dt;
  const double g = params_.gravity;
  const double l = params_.length, w = params_.width;
  const double trigger2 = (kRebuildTrigger * params_.skin) * (kRebuildTrigger * params_.skin);
  const double limit2 = (kSkinLimit * params_.skin) * (kSkinLimit * params_.skin);
  const bool bottom = params_.bottom_wall;
  const bool top = params_.top_wall;
  const double y_top = wall.y;
  const Vec3 v_top{wall.ux, wall.vy, 0.0};
  // the body-forcing terms acting now, and the components they act on (forcing.hpp)
  const unsigned forced = forcing_.components();
  LinearForceBlock lin;
  for (int comp = 0; comp < 3; ++comp) {
    if ((forced & (1u << comp)) == 0) continue;
    std::fill_n(lin.b[comp], kForcingBlock, 0.0);
    std::fill_n(lin.A[comp], kForcingBlock, 0.0);
  }

  double* __restrict X = p_.x.data();
  double* __restrict Y = p_.y.data();
  double* __restrict Z = p_.z.data();
  double* __restrict VX = p_.vx.data();
  double* __restrict VY = p_.vy.data();
  double* __restrict VZ = p_.vz.data();
  double* __restrict WX = p_.wx.data();
  double* __restrict WY = p_.wy.data();
  double* __restrict WZ = p_.wz.data();
  const StepConstants* __restrict SC = step_constants_.data();
  const double* __restrict RAD = p_.radius.data();
  const double* __restrict MASS = p_.mass.data();
  std::int32_t* __restrict IX = p_.image_x.data();
  std::int32_t* __restrict IZ = p_.image_z.data();
  double* __restrict TOPF = p_.top_force.data();
  double* __restrict BOTF = p_.bottom_force.data();
  NeighbourList& nl = neighbours_.list();
  std::int64_t* __restrict SUMS = nl.sums.data();
  std::int64_t* __restrict CROSS = nl.cross.data();
  std::uint8_t* __restrict CROSSED = nl.crossed.data();
  const bool any_cross = scheduler_.threads() > 1;  // (one thread writes no cross sums)
  const bool zero_cross = scheduler_.threads() > 2;
  std::uint8_t* __restrict WALL = wall_springs_.data();
  // wall springs (bottom, top)
  double* __restrict SBX = p_.sbx.data();
  double* __restrict SBY = p_.sby.data();
  double* __restrict SBZ = p_.sbz.data();
  double* __restrict STX = p_.stx.data();
  double* __restrict STY = p_.sty.data();
  double* __restrict STZ = p_.stz.data();
  double max_disp2 = 0.0;
  FixedForce top_force = out.sum;

  for (std::int64_t block = begin; block < end; block += kForcingBlock) {
    const std::int64_t block_end = std::min(end, block + kForcingBlock);
    // the forcing terms' b and A for this block (one call per term and block)
    if (forced != 0) evaluate_forcing(block, block_end, lin);
    for (std::int64_t i = block; i < block_end; ++i) {
      const std::int64_t slot = i - block;
      const StepConstants& ci = SC[i];
      const double ri = RAD[i], mi = MASS[i];
      const double yi = Y[i];
      Vec3 f, arm;
      take_sums(i, SUMS, CROSS, CROSSED, any_cross, zero_cross, f, arm);
      Vec3 t = (-ri) * arm;
      f.y -= mi * g;
      const Vec3 vi{VX[i], VY[i], VZ[i]};
      const Vec3 wi{WX[i], WY[i], WZ[i]};
      // Walls: flat frictional planes, same law with m_eff = m_i, r_wall = 0.
      // One wall: its contact if touching, else its spring goes once the contact has ended (the
      // flag spares reading the spring arrays of the particles away from the walls).
      // (always inlined: as a call it cost 20 % more instructions in this pass, callgrind)
      auto touch_wall = [&](double delta, Vec3 nrm, Vec3 v_wall, double* SX, double* SY, double* SZ,
                            std::uint8_t bit, Vec3& fw) __attribute__((always_inline)) {
        if (delta > 0.0) {
          Vec3 s{SX[i], SY[i], SZ[i]};
          fw = wall_contact(c, dt, delta, nrm, v_wall, vi, wi, ri, mi, s, f, t);
          SX[i] = s.x;
          SY[i] = s.y;
          SZ[i] = s.z;
          WALL[i] |= bit;
          return true;
        }
        if (WALL[i] & bit) {
          SX[i] = SY[i] = SZ[i] = 0.0;
          WALL[i] &= static_cast<std::uint8_t>(~bit);
        }
        return false;
      };
      Vec3 fw;
      const std::uint8_t flagged = WALL[i];  // the walls it touched at the last step
      double fb = 0.0;  // load carried by the bottom wall (upward on the particle)
      if (bottom && touch_wall(wall_overlap(ri, yi), Vec3{0.0, 1.0, 0.0}, Vec3{}, SBX, SBY, SBZ,
                               kBottomSpring, fw))
        fb = fw.y;
      double ft = 0.0;  // push of the particle on the top wall (upward)
      if (top && touch_wall(wall_overlap(ri, y_top - yi), Vec3{0.0, -1.0, 0.0}, v_top, STX, STY,
                            STZ, kTopSpring, fw)) {
        ft = -fw.y;
        top_force += to_fixed(ft);
      }
      // A wall-load entry is non-zero only where the particle is flagged (it touched that wall
      // at the last step) or touches it now; elsewhere it is already 0 and is not written, so
      // that the particles away from the walls cost two streams fewer.
      if (fb != 0.0 || (flagged & kBottomSpring)) BOTF[i] = fb;
      if (ft != 0.0 || (flagged & kTopSpring)) TOPF[i] = ft;
      // Symplectic Euler: v(n+1) = v(n) + F(x(n), v(n)) dt / m, x(n+1) = x(n) + v(n+1) dt.
      // A forced component takes its F = b - A v implicitly (v at n+1), stable for any A: the
      // stabilising drag's A dt / m reaches 3 k_A at the manuscript's highest overburden and
      // lowest shear rate, where the explicit update would diverge for k_A > 2/3.
      const double a = ci.inv_mass * dt;
      // (each slot of the block's rows is used once and handed back zeroed: the terms add to
      // zeroed rows, and zeroing here costs two stores to lines in cache, not another loop)
      auto forced_velocity = [&](int comp, double v, double f_other)
          __attribute__((always_inline)) {
        const double u = implicit_velocity(v, f_other, lin.b[comp][slot], lin.A[comp][slot], a);
        lin.b[comp][slot] = 0.0;
        lin.A[comp][slot] = 0.0;
        return u;
      };
      const double vx = (forced & kForcingX) ? forced_velocity(0, vi.x, f.x) : vi.x + f.x * a;
      const double vy = (forced & kForcingY) ? forced_velocity(1, vi.y, f.y) : vi.y + f.y * a;
      const double vz = (forced & kForcingZ) ? forced_velocity(2, vi.z, f.z) : vi.z + f.z * a;
      VX[i] = vx;
      VY[i] = vy;
      VZ[i] = vz;
      const double b = ci.inv_inertia * dt;
      WX[i] = wi.x + t.x * b;
      WY[i] = wi.y + t.y * b;
      WZ[i] = wi.z + t.z * b;
      double x = X[i] + vx * dt;
      double z = Z[i] + vz * dt;
      const double y = yi + vy * dt;
      if (x >= l) {
        x -= l;
        ++IX[i];
      } else if (x < 0.0) {
        x += l;
        --IX[i];
      }
      if (z >= w) {
        z -= w;
        ++IZ[i];
      } else if (z < 0.0) {
        z += w;
        --IZ[i];
      }
      X[i] = x;
      Y[i] = y;
      Z[i] = z;
      const double ddx = wrap_dx(x - ci.x_ref);
      const double ddy = y - ci.y_ref;
      const double ddz = wrap_dz(z - ci.z_ref);
      max_disp2 = std::max(max_disp2, ddx * ddx + ddy * ddy + ddz * ddz);
    }
  }
  out.flag = out.flag || max_disp2 > trigger2;  // rebuild after the next step
  out.alarm = out.alarm || max_disp2 > limit2;  // ... which may miss contacts
  out.sum = top_force;
}

void Engine::move_wall_grains(std::int64_t begin, std::int64_t end, const TopWall& wall,
                              PassReport& out) {
  if (begin >= end) return;
  const double dt = params_.dt, l = params_.length;
  const double trigger2 = (kRebuildTrigger * params_.skin) * (kRebuildTrigger * params_.skin);
  const double limit2 = (kSkinLimit * params_.skin) * (kSkinLimit * params_.skin);
  NeighbourList& nl = neighbours_.list();
  const auto top_begin = static_cast<std::int64_t>(p_.size() - grains_.top);
  double max_disp2 = 0.0;
  for (std::int64_t i = begin; i < end; ++i) {
    Vec3 f, arm;
    take_sums(i, nl.sums.data(), nl.cross.data(), nl.crossed.data(), true, scheduler_.threads() > 2,
              f, arm);
    const double fy = f.y;  // the particles' force on the grain, y component
    if (i < top_begin) {
      // a bottom grain: the load it passes to the bottom wall (upward on the bed)
      p_.bottom_force[i] = -fy;
      p_.top_force[i] = 0.0;
      continue;
    }
    // a top grain: the particles' push on the top wall, and the grain moved with the wall
    p_.top_force[i] = fy;
    p_.bottom_force[i] = 0.0;
    out.sum += to_fixed(fy);
    p_.vx[i] = wall.ux;
    p_.vy[i] = wall.vy;
    p_.vz[i] = 0.0;
    double x = p_.x[i] + wall.ux * dt;
    if (x >= l) {
      x -= l;
      ++p_.image_x[i];
    } else if (x < 0.0) {
      x += l;
      --p_.image_x[i];
    }
    p_.x[i] = x;
    p_.y[i] = wall.y;
    const double ddx = wrap_dx(x - p_.x_ref[i]), ddy = wall.y - p_.y_ref[i];
    const double ddz = wrap_dz(p_.z[i] - p_.z_ref[i]);
    max_disp2 = std::max(max_disp2, ddx * ddx + ddy * ddy + ddz * ddz);
  }
  out.flag = out.flag || max_disp2 > trigger2;
  out.alarm = out.alarm || max_disp2 > limit2;
}

void Engine::evaluate_forcing(std::int64_t begin, std::int64_t end, LinearForceBlock& out) const {
  for (const auto& term : forcing_.terms())
    if (term->components() != 0) term->add(p_, begin, end, out);
}

void Engine::advance_top_wall(TopWall& wall, FixedForce top_force) const {
  // The top wall: its weight against the particles' push (summed exactly, see to_fixed).
  if (!params_.top_wall) return;
  wall.advance(static_cast<double>(top_force) / kTopForceScale, params_.gravity, params_.dt);
}

void Engine::rebuild_derived_arrays() {
  const std::size_t n = p_.size();
  neighbours_.size_derived_arrays(n);
  const NeighbourList& nl = neighbours_.list();
  scheduler_.set_dependencies(nl.offset, nl.neighbour);
  wall_springs_.resize(n);
  step_constants_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    step_constants_[i] = {inverse_mass(p_.mass[i]), inverse_inertia(p_.mass[i], p_.radius[i]),
                          p_.x_ref[i], p_.y_ref[i], p_.z_ref[i]};
    // flagged where the spring or the wall-load entry may be non-zero (pass B writes neither
    // for a particle that is not flagged and does not touch the wall)
    const bool bottom =
        p_.sbx[i] != 0.0 || p_.sby[i] != 0.0 || p_.sbz[i] != 0.0 || p_.bottom_force[i] != 0.0;
    const bool top =
        p_.stx[i] != 0.0 || p_.sty[i] != 0.0 || p_.stz[i] != 0.0 || p_.top_force[i] != 0.0;
    wall_springs_[i] =
        static_cast<std::uint8_t>((bottom ? kBottomSpring : 0) | (top ? kTopSpring : 0));
  }
}

void Engine::set_wall_grains(WallGrains grains) {
  if (grains.bottom + grains.top > p_.size())
    throw std::invalid_argument("dem::Engine: more wall grains than particles");
  grains_ = grains;
  need_rebuild_ = true;
}

void Engine::place_top_wall(double y) {
  wall_.y = y;
  wall_.vy = 0.0;
  for (std::size_t i = p_.size() - grains_.top; i < p_.size(); ++i) {
    p_.y[i] = y;
    p_.vy[i] = 0.0;
  }
  if (grains_.top > 0) need_rebuild_ = true;
}

void Engine::rebuild() {
  need_rebuild_ = false;
  rebuild_after_step_ = false;
  ++rebuilds_;
  if (p_.size() == 0) {
    neighbours_.list().offset.assign(1, 0);
    return;
  }
  detail::Team& tm = scheduler_.team(static_cast<std::int64_t>(p_.size()));
  neighbours_.rebuild(p_, box_, tm, scheduler_.split(), grains_, pair_kernel_);
  rebuild_derived_arrays();
}

// ---- checkpoint -----------------------------------------------------------------------------

void Engine::write_checkpoint(const io::H5Group& root) const {
  const io::H5Group g = root.create_group("engine");
  g.write_scalar("time", time_, "s");
  g.describe("time", "simulated time since the fill (settling included)");
  g.write_scalar("steps", steps_, "1");
  g.write_scalar("rebuilds", rebuilds_, "1");
  g.write_flag("rebuild_before_next_step", need_rebuild_);
  g.write_flag("rebuild_after_next_step", rebuild_after_step_);
  g.describe("rebuild_after_next_step",
             "a particle passed the rebuild trigger in the last step (the pipelined loop's lag)");
  if (grains_.any()) {
    g.write_scalar("wall_grains_bottom", static_cast<std::int64_t>(grains_.bottom), "1");
    g.describe("wall_grains_bottom", "the first rows of /particles, glued to the bottom wall");
    g.write_scalar("wall_grains_top", static_cast<std::int64_t>(grains_.top), "1");
    g.describe("wall_grains_top", "the last rows of /particles, glued to the top wall");
  }
  p_.write_checkpoint(root.create_group("particles"));
  neighbours_.write_checkpoint(root.create_group("neighbours"));
  wall_.write_checkpoint(root.create_group("top_wall"));
  for (const auto& term : forcing_.terms()) term->write_checkpoint(root.create_group(term->name()));
}

void Engine::read_checkpoint(const io::H5Group& root) {
  const io::H5Group g = root.group("engine");
  const double time = g.read_scalar_double("time", "s");
  const std::int64_t steps = g.read_scalar_int64("steps", "1");
  const std::int64_t rebuilds = g.read_scalar_int64("rebuilds", "1");
  const bool before = g.read_flag("rebuild_before_next_step");
  const bool after = g.read_flag("rebuild_after_next_step");
  // absent before rough walls, and for flat walls
  WallGrains grains;
  if (g.has("wall_grains_bottom"))
    grains.bottom = static_cast<std::size_t>(g.read_scalar_int64("wall_grains_bottom", "1"));
  if (g.has("wall_grains_top"))
    grains.top = static_cast<std::size_t>(g.read_scalar_int64("wall_grains_top", "1"));
  const TopWall wall = TopWall::read_checkpoint(root.group("top_wall"));
  ForcingTerms forcing = forcing_;
  for (const auto& term : forcing.terms()) term->read_checkpoint(root.group(term->name()));
  Particles p = Particles::read_checkpoint(root.group("particles"));
  // the last read that can fail: a refused checkpoint leaves the engine as it was
  if (grains.bottom + grains.top > p.size())
    g.fail("wall_grains_top", "more wall grains than particles");
  neighbours_.read_checkpoint(root.group("neighbours"), p.size(), before);
  p_ = std::move(p);
  grains_ = grains;
  wall_ = wall;
  forcing_ = std::move(forcing);
  time_ = time;
  steps_ = steps;
  rebuilds_ = rebuilds;
  need_rebuild_ = before;
  rebuild_after_step_ = after;
  if (!neighbours_.list().offset.empty()) rebuild_derived_arrays();
}

// ---- diagnostics -----------------------------------------------------------------------------

template <class F>
void Engine::for_each_contact(F&& f) const {
  const NeighbourList& nl = neighbours_.list();
  for (std::size_t i = 0; i < p_.size(); ++i)
    for (std::int64_t k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(nl.neighbour[k]);
      ContactGeometry g;
      if (sphere_contact(box_.branch(p_.x[i], p_.y[i], p_.z[i], p_.x[j], p_.y[j], p_.z[j]),
                         p_.radius[i] + p_.radius[j], g))
        f(i, j, g, std::min(p_.radius[i], p_.radius[j]));
    }
}

void Engine::check_stability() const {
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const bool finite = std::isfinite(p_.x[i]) && std::isfinite(p_.y[i]) &&
                        std::isfinite(p_.z[i]) && std::isfinite(p_.vx[i]) &&
                        std::isfinite(p_.vy[i]) && std::isfinite(p_.vz[i]);
    std::ostringstream m;
    if (!finite) {
      m << "dem: particle " << p_.id[i] << " has a non-finite position or velocity at t = " << time_
        << " s";
      throw InstabilityError(m.str());
    }
    const bool glued = i < grains_.bottom || i >= n - grains_.top;  // sit on their walls
    if (!glued &&
        ((params_.bottom_wall && p_.y[i] < 0.0) || (params_.top_wall && p_.y[i] > wall_.y))) {
      m << "dem: particle " << p_.id[i] << " passed through a wall (y = " << p_.y[i]
        << " m, top wall at " << wall_.y << " m) at t = " << time_ << " s";
      throw InstabilityError(m.str());
    }
  }
  for_each_contact([&](std::size_t i, std::size_t j, const ContactGeometry& g, double rmin) {
    if (g.overlap > params_.max_overlap * rmin) {
      std::ostringstream m;
      m << "dem: overlap of particles " << p_.id[i] << " and " << p_.id[j] << " is "
        << g.overlap / rmin << " of the smaller radius (limit " << params_.max_overlap
        << ") at t = " << time_ << " s";
      throw InstabilityError(m.str());
    }
  });
}

ContactOverlaps Engine::contact_overlaps() const {
  ContactOverlaps o;
  double sum = 0.0;
  for_each_contact([&](std::size_t, std::size_t, const ContactGeometry& g, double rmin) {
    const double relative = g.overlap / rmin;
    ++o.contacts;
    sum += relative;
    o.max = std::max(o.max, relative);
  });
  if (o.contacts > 0) o.mean = sum / static_cast<double>(o.contacts);
  return o;
}

double Engine::kinetic_energy() const {
  double e = 0.0;
  const Rows free = free_rows();
  for (std::size_t i = free.begin; i < free.end; ++i)
    e += 0.5 * p_.mass[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
  return e;
}

std::size_t Engine::memory_bytes() const {
  std::size_t b = 0;
  p_.for_each_array(
      [&](const std::vector<double>& a) { b += a.capacity() * sizeof(double); },
      [&](const std::vector<std::int32_t>& a) { b += a.capacity() * sizeof(std::int32_t); });
  b += neighbours_.memory_bytes() + wall_springs_.capacity() + scheduler_.memory_bytes() +
       step_constants_.capacity() * sizeof(StepConstants);
  return b;
}

}  // namespace segmix::dem
