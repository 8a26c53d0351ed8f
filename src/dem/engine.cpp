#include "segmix/dem/engine.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <sstream>

#include "detail/team.hpp"

namespace segmix::dem {

namespace {
// Steps of busy time accumulated before the blocks are rebalanced: long enough that timer
// jitter and a stray interrupt average out (a few ms of work on the standard cell), short
// enough to follow the bed's slow changes.
constexpr int kRebalanceInterval = 32;
// Bits of Engine::wall_springs_.
constexpr std::uint8_t kBottomSpring = 1;
constexpr std::uint8_t kTopSpring = 2;
}  // namespace

Engine::Engine(EngineParams params, Particles particles, TopWall wall)
    : params_(params),
      coef_(make_coefficients(params.law)),
      p_(std::move(particles)),
      wall_(wall),
      half_l_(0.5 * params.length),
      half_w_(0.5 * params.width) {
  if (!(params_.dt > 0.0)) throw std::invalid_argument("dem::Engine: dt must be > 0");
  if (!(params_.skin > 0.0)) throw std::invalid_argument("dem::Engine: skin must be > 0");
  if (params_.threads < 1) params_.threads = 1;
}

void Engine::set_threads(int threads) { params_.threads = std::max(1, threads); }

TeamSlot::TeamSlot() = default;
TeamSlot::TeamSlot(const TeamSlot&) {}
TeamSlot& TeamSlot::operator=(const TeamSlot&) {
  team.reset();
  return *this;
}
TeamSlot::TeamSlot(TeamSlot&&) noexcept = default;
TeamSlot& TeamSlot::operator=(TeamSlot&&) noexcept = default;
TeamSlot::~TeamSlot() = default;

// ---- time loop ------------------------------------------------------------------------------
//
// A region of steps s = 1..K runs on the team without a barrier. Thread t owns particles
// [b, e) for both passes. With a half list (pair (i, j) stored under i < j) its data flow is:
//   pass A of t reads the state of its own particles and of higher blocks (the j), and writes
//     the pair forces of its own rows;
//   pass B of t reads the pair forces of its rows and of lower blocks' rows that name its
//     particles, and writes the state of its own particles.
// So a thread waits only for:
//   (1) before the part of pass A(s) whose rows reach past e (owners >= outer_begin): the
//       higher blocks' pass B(s-1) (their state is current, and they have read the forces
//       about to be overwritten);
//   (2) before pass B(s): every block's pass B(s-1), for the top wall (each thread advances
//       its own bitwise-equal copy of the wall from the summed forces of step s-1) and for the
//       rebuild trigger;
//   (3) before the part of pass B(s) whose particles are named by lower rows (indices below
//       boundary_end): the lower blocks' pass A(s).
// Cell-sorted with y slowest, the "outer" rows of a block are its top cell layer and its
// boundary particles its bottom one; the rest of each pass overlaps the other threads'
// progress, so a thread waits only when the blocks drift out of balance within a step.
//
// Rebuilds: pass B(s) flags a particle that has moved more than kRebuildTrigger skin since the
// last build. By then another thread may already be in pass A(s+1), whose spring updates
// cannot be undone, so every thread finishes step s+1 with the old list and the region ends.
// A contact can be missed only if a particle moved beyond skin/2 by step s+1; pass B(s)
// checks this (kSkinLimit) and the run stops with an InstabilityError if it happened.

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
    if (list_.rev_offset.size() != p_.size() + 1 ||
        list_.rev_entry.size() != list_.neighbour.size() || wall_springs_.size() != p_.size())
      rebuild_reverse_index();
    const int threads = team().size();
    std::int64_t len = n;
    if (params_.check_interval > 0)
      len = std::min(len, params_.check_interval - steps_ % params_.check_interval);
    if (threads > 1) len = std::min<std::int64_t>(len, kRebalanceInterval - steps_since_rebalance_);
    len = std::min<std::int64_t>(len, std::int64_t{1} << 30);  // region steps are 32-bit
    if (rebuild_after_step_) len = 1;
    const std::int64_t done = run_region(std::max<std::int64_t>(1, len));
    n -= done;
    if (threads > 1 && (steps_since_rebalance_ += static_cast<int>(done)) >= kRebalanceInterval)
      rebalance();
    if (params_.check_interval > 0 && steps_ % params_.check_interval == 0) check_stability();
  }
}

std::int64_t Engine::run_region(std::int64_t max_steps) {
  detail::Team& tm = team();
  const int T = tm.size();
  detail::Lane* lanes = team_.lanes.get();
  if (region_bounds_dirty_) prepare_region_bounds();
  for (int t = 0; t < T; ++t) {
    lanes[t].pairs_done.store(0, std::memory_order_relaxed);
    lanes[t].gather_done.store(0, std::memory_order_relaxed);
    lanes[t].moved_first.store(0, std::memory_order_relaxed);
    lanes[t].skin_exceeded_first.store(0, std::memory_order_relaxed);
  }
  const bool single_step = rebuild_after_step_;
  const auto K = static_cast<std::uint32_t>(max_steps);
  auto total_top_force = [&](std::uint32_t s) {
    FixedForce f = 0;
    for (int u = 0; u < T; ++u) f += lanes[u].top_force[s & 1u];
    return f;
  };
  auto job = [&](int t) {
    using clock = std::chrono::steady_clock;
    const auto t_begin = clock::now();
    double waited = 0.0;
    detail::Lane& me = lanes[t];
    const std::int64_t b = split_[t], e = split_[t + 1];
    const std::int64_t outer = outer_begin_[t], boundary = boundary_end_[t];
    TopWall wall = wall_;
    std::uint32_t s = 1;
    for (;; ++s) {
      // pass A(s)
      pair_pass(b, outer);
      if (outer < e) {
        for (int u = t + 1; u < T; ++u) waited += tm.wait_at_least(lanes[u].gather_done, s - 1);
        pair_pass(outer, e);
      }
      detail::Team::publish(me.pairs_done, s);
      // pass B(s)
      if (s > 1) {
        for (int u = 0; u < T; ++u)
          if (u != t) waited += tm.wait_at_least(lanes[u].gather_done, s - 1);
        advance_top_wall(wall, total_top_force(s - 1));
      }
      GatherResult r;
      gather_and_integrate(boundary, e, wall, r);
      if (boundary > b) {
        for (int u = 0; u < t; ++u) waited += tm.wait_at_least(lanes[u].pairs_done, s);
        gather_and_integrate(b, boundary, wall, r);
      }
      me.top_force[s & 1u] = r.top_force;
      if (r.moved && me.moved_first.load(std::memory_order_relaxed) == 0)
        me.moved_first.store(s, std::memory_order_relaxed);
      if (r.skin_exceeded && me.skin_exceeded_first.load(std::memory_order_relaxed) == 0)
        me.skin_exceeded_first.store(s, std::memory_order_relaxed);
      detail::Team::publish(me.gather_done, s);
      // End of the region: its length, or a rebuild trigger in step s-1 (every B(s-1) is done,
      // so all threads see the same flags and stop at the same step).
      if (s >= K || single_step) break;
      bool trigger = false;
      for (int u = 0; u < T; ++u) {
        const std::uint32_t m = lanes[u].moved_first.load(std::memory_order_relaxed);
        trigger = trigger || (m != 0 && m < s);
      }
      if (trigger) break;
    }
    me.busy += std::chrono::duration<double>(clock::now() - t_begin).count() - waited;
    if (t == 0) {
      region_steps_ = s;
      region_wall_ = wall;
    }
  };
  tm.run(job);

  const auto steps = static_cast<std::uint32_t>(region_steps_);
  wall_ = region_wall_;
  advance_top_wall(wall_, total_top_force(steps));
  for (std::uint32_t k = 0; k < steps; ++k) time_ += params_.dt;
  steps_ += steps;
  std::uint32_t first_move = 0;
  bool exceeded = false;
  for (int u = 0; u < T; ++u) {
    const std::uint32_t m = lanes[u].moved_first.load(std::memory_order_relaxed);
    if (m != 0 && (first_move == 0 || m < first_move)) first_move = m;
  }
  for (int u = 0; u < T; ++u)
    exceeded = exceeded || (first_move != 0 && lanes[u].skin_exceeded_first.load(
                                                   std::memory_order_relaxed) == first_move);
  if (single_step) {
    // The step after a trigger: its own flags do not matter, the list is rebuilt now.
    rebuild_after_step_ = false;
    need_rebuild_ = true;
  } else if (first_move != 0) {
    if (exceeded) {
      std::ostringstream m;
      m << "dem: when the neighbour-list rebuild trigger (" << kRebuildTrigger
        << " skin) was first passed, a particle was already more than " << kSkinLimit
        << " skin from where it was at the last build, so the step after it (t = " << time_
        << " s) may have missed contacts: the time step is too large for the velocities, or "
           "the run blew up";
      throw InstabilityError(m.str());
    }
    if (first_move < steps)
      need_rebuild_ = true;
    else
      rebuild_after_step_ = true;
  }
  return steps;
}

void Engine::prepare_region_bounds() {
  const int T = static_cast<int>(split_.size()) - 1;
  outer_begin_.assign(static_cast<std::size_t>(T), 0);
  boundary_end_.assign(static_cast<std::size_t>(T), 0);
  for (int t = 0; t < T; ++t) {
    const std::int64_t b = split_[t], e = split_[t + 1];
    std::int64_t outer = e, boundary = b;
    for (std::int64_t i = b; i < e; ++i) {
      if (outer == e && row_max_neighbour_[i] >= e) outer = i;
      if (min_reverse_owner_[i] < b) boundary = i + 1;
    }
    outer_begin_[t] = outer;
    boundary_end_[t] = boundary;
  }
  region_bounds_dirty_ = false;
}

// ---- threads and load balance ----------------------------------------------------------------

detail::Team& Engine::team() {
  if (!team_.team || team_.team->size() != params_.threads) {
    team_.team = std::make_unique<detail::Team>(params_.threads);
    team_.lanes = std::make_unique<detail::Lane[]>(static_cast<std::size_t>(params_.threads));
  }
  const auto n = static_cast<std::int64_t>(p_.size());
  const auto blocks = static_cast<std::size_t>(params_.threads) + 1;
  if (split_.size() != blocks || split_.back() != n) reset_partition(params_.threads, n);
  return *team_.team;
}

void Engine::reset_partition(int threads, std::int64_t n) {
  const auto t_count = static_cast<std::size_t>(threads);
  split_.assign(t_count + 1, 0);
  for (int t = 0; t < threads; ++t) {
    std::int64_t b = 0, e = 0;
    detail::Team::split(n, t, threads, b, e);
    split_[static_cast<std::size_t>(t) + 1] = e;
  }
  for (std::size_t t = 0; t < t_count; ++t) team_.lanes[t].busy = 0.0;
  steps_since_rebalance_ = 0;
  region_bounds_dirty_ = true;
}

void Engine::rebalance() {
  const std::size_t t_count = split_.size() - 1;
  std::vector<double>& busy = scratch_busy_;  // no allocation once grown
  busy.resize(t_count);
  for (std::size_t t = 0; t < t_count; ++t) {
    busy[t] = team_.lanes[t].busy;
    team_.lanes[t].busy = 0.0;
  }
  detail::rebalance_blocks(split_, busy);
  steps_since_rebalance_ = 0;
  region_bounds_dirty_ = true;
}

// ---- forces and integration ----------------------------------------------------------------

void Engine::pair_pass(std::int64_t begin, std::int64_t end) {
  const ContactCoefficients c = coef_;
  const double dt = params_.dt;
  const double* __restrict X = p_.x.data();
  const double* __restrict Y = p_.y.data();
  const double* __restrict Z = p_.z.data();
  const double* __restrict VX = p_.vx.data();
  const double* __restrict VY = p_.vy.data();
  const double* __restrict VZ = p_.vz.data();
  const double* __restrict WX = p_.wx.data();
  const double* __restrict WY = p_.wy.data();
  const double* __restrict WZ = p_.wz.data();
  const double* __restrict R = p_.radius.data();
  const double* __restrict M = p_.mass.data();
  const std::int64_t* __restrict OFF = list_.offset.data();
  const std::int32_t* __restrict NB = list_.neighbour.data();
  Vec3* __restrict SP = list_.spring.data();
  PairForce* __restrict PF = list_.pair.data();

  for (std::int64_t i = begin; i < end; ++i) {
    const double xi = X[i], yi = Y[i], zi = Z[i];
    const double ri = R[i], mi = M[i];
    for (std::int64_t k = OFF[i]; k < OFF[i + 1]; ++k) {
      const std::int32_t j = NB[k];
      const double dx = wrap_dx(xi - X[j]);
      const double dy = yi - Y[j];
      const double dz = wrap_dz(zi - Z[j]);
      const double rs = ri + R[j];
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 >= rs * rs) {
        PF[k] = PairForce{};
        if (SP[k].x != 0.0 || SP[k].y != 0.0 || SP[k].z != 0.0) SP[k] = Vec3{};
        continue;
      }
      const double d = std::sqrt(d2);
      const double inv_d = 1.0 / d;
      const Vec3 nrm{dx * inv_d, dy * inv_d, dz * inv_d};
      const Vec3 vrel = contact_velocity({VX[i], VY[i], VZ[i]}, {WX[i], WY[i], WZ[i]}, ri,
                                         {VX[j], VY[j], VZ[j]}, {WX[j], WY[j], WZ[j]}, R[j], nrm);
      const double meff = effective_mass(mi, M[j]);
      const ContactForce cf = contact_force(c, rs - d, nrm, vrel, meff, dt, SP[k]);
      PF[k] = PairForce{cf.force, cross(nrm, cf.tangential)};
    }
  }
}

void Engine::gather_and_integrate(std::int64_t begin, std::int64_t end, const TopWall& wall,
                                  GatherResult& out) {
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
  const Stabiliser st = stab_;
  const double stab_scale = st.active ? st.gain / (st.shear_rate * st.d_bar) : 0.0;
  const double p_ref = st.p_top + st.rho_B_g * st.height;

  double* __restrict X = p_.x.data();
  double* __restrict Y = p_.y.data();
  double* __restrict Z = p_.z.data();
  double* __restrict VX = p_.vx.data();
  double* __restrict VY = p_.vy.data();
  double* __restrict VZ = p_.vz.data();
  double* __restrict WX = p_.wx.data();
  double* __restrict WY = p_.wy.data();
  double* __restrict WZ = p_.wz.data();
  const double* __restrict R = p_.radius.data();
  const double* __restrict M = p_.mass.data();
  const double* __restrict IM = p_.inv_mass.data();
  const double* __restrict II = p_.inv_inertia.data();
  const double* __restrict XR = p_.x_ref.data();
  const double* __restrict YR = p_.y_ref.data();
  const double* __restrict ZR = p_.z_ref.data();
  std::int32_t* __restrict IX = p_.image_x.data();
  std::int32_t* __restrict IZ = p_.image_z.data();
  double* __restrict TOPF = p_.top_force.data();
  double* __restrict BOTF = p_.bottom_force.data();
  const std::int64_t* __restrict OFF = list_.offset.data();
  const std::int64_t* __restrict ROFF = list_.rev_offset.data();
  const std::int64_t* __restrict RENT = list_.rev_entry.data();
  const PairForce* __restrict PF = list_.pair.data();
  std::uint8_t* __restrict WALL = wall_springs_.data();
  double max_disp2 = 0.0;
  FixedForce top_force = out.top_force;

  for (std::int64_t i = begin; i < end; ++i) {
    const double ri = R[i], mi = M[i];
    const double yi = Y[i];
    Vec3 f{0.0, 0.0, 0.0};
    Vec3 arm{0.0, 0.0, 0.0};  // sum of n x F_t with i's orientation; torque = -r_i arm
    for (std::int64_t k = OFF[i]; k < OFF[i + 1]; ++k) {
      f += PF[k].force;
      arm += PF[k].arm;
    }
    for (std::int64_t q = ROFF[i]; q < ROFF[i + 1]; ++q) {
      // i is the j of entry k: force -F, and n x F_t is unchanged under n -> -n, F_t -> -F_t
      const PairForce& pf = PF[RENT[q]];
      f -= pf.force;
      arm += pf.arm;
    }
    Vec3 t = (-ri) * arm;
    f.y -= mi * g;
    const Vec3 vi{VX[i], VY[i], VZ[i]};
    const Vec3 wi{WX[i], WY[i], WZ[i]};
    // Walls: flat frictional planes, same law with m_eff = m_i, r_wall = 0.
    double fb = 0.0;
    if (bottom) {
      const double delta = ri - yi;
      if (delta > 0.0) {
        const Vec3 nrm{0.0, 1.0, 0.0};
        const Vec3 vrel = contact_velocity(vi, wi, ri, Vec3{}, Vec3{}, 0.0, nrm);
        Vec3 s{p_.sbx[i], p_.sby[i], p_.sbz[i]};
        const ContactForce cf = contact_force(c, delta, nrm, vrel, mi, dt, s);
        p_.sbx[i] = s.x;
        p_.sby[i] = s.y;
        p_.sbz[i] = s.z;
        f += cf.force;
        t += contact_torque(ri, nrm, cf.tangential);
        fb = cf.force.y;  // load carried by the bottom wall (upward on the particle)
        WALL[i] |= kBottomSpring;
      } else if (WALL[i] & kBottomSpring) {  // the contact just ended: its spring goes
        p_.sbx[i] = p_.sby[i] = p_.sbz[i] = 0.0;
        WALL[i] &= static_cast<std::uint8_t>(~kBottomSpring);
      }
    }
    BOTF[i] = fb;
    double ft = 0.0;
    if (top) {
      const double delta = ri - (y_top - yi);
      if (delta > 0.0) {
        const Vec3 nrm{0.0, -1.0, 0.0};
        const Vec3 vrel = contact_velocity(vi, wi, ri, v_top, Vec3{}, 0.0, nrm);
        Vec3 s{p_.stx[i], p_.sty[i], p_.stz[i]};
        const ContactForce cf = contact_force(c, delta, nrm, vrel, mi, dt, s);
        p_.stx[i] = s.x;
        p_.sty[i] = s.y;
        p_.stz[i] = s.z;
        f += cf.force;
        t += contact_torque(ri, nrm, cf.tangential);
        ft = -cf.force.y;  // push of the particle on the top wall (upward)
        top_force += to_fixed(ft);
        WALL[i] |= kTopSpring;
      } else if (WALL[i] & kTopSpring) {
        p_.stx[i] = p_.sty[i] = p_.stz[i] = 0.0;
        WALL[i] &= static_cast<std::uint8_t>(~kTopSpring);
      }
    }
    TOPF[i] = ft;
    // Symplectic Euler: v(n+1) = v(n) + F(x(n), v(n)) dt / m, x(n+1) = x(n) + v(n+1) dt.
    // The stabilising drag F_x = A (gdot y - u_x) is taken implicitly in u_x (u_x at n+1), so
    // it is stable for any gain: A dt / m reaches 3 k_A at the manuscript's highest
    // overburden and lowest shear rate, where the explicit update would diverge for k_A > 2/3.
    const double a = IM[i] * dt;
    double vx;
    if (st.active) {
      // A_i = k_A P(y) d_i^2 / (gdot d_bar) with d_i = 2 r_i.
      const double A = stab_scale * (p_ref - st.rho_B_g * yi) * (4.0 * ri * ri);
      vx = (vi.x + (f.x + A * st.shear_rate * yi) * a) / (1.0 + A * a);
      f.x += stabilising_force(A, st.shear_rate, yi, vx);
    } else {
      vx = vi.x + f.x * a;
    }
    const double vy = vi.y + f.y * a, vz = vi.z + f.z * a;
    VX[i] = vx;
    VY[i] = vy;
    VZ[i] = vz;
    const double b = II[i] * dt;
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
    const double ddx = wrap_dx(x - XR[i]);
    const double ddy = y - YR[i];
    const double ddz = wrap_dz(z - ZR[i]);
    max_disp2 = std::max(max_disp2, ddx * ddx + ddy * ddy + ddz * ddz);
  }
  out.moved = out.moved || max_disp2 > trigger2;
  out.skin_exceeded = out.skin_exceeded || max_disp2 > limit2;
  out.top_force = top_force;
}

void Engine::advance_top_wall(TopWall& wall, FixedForce top_force) const {
  // The top wall: its weight against the particles' push (summed exactly, see to_fixed).
  if (!params_.top_wall) return;
  wall.force = static_cast<double>(top_force) / kTopForceScale;
  if (wall.mass > 0.0 && !wall.fixed) {
    const double fy = wall.force - wall.mass * params_.gravity;
    const double dt = params_.dt;
    // Symplectic Euler; the optional settling drag -M damping vy is taken implicitly.
    wall.vy = (wall.vy + fy / wall.mass * dt) / (1.0 + wall.damping * dt);
    wall.y += wall.vy * dt;
  }
}

void Engine::rebuild_reverse_index() {
  const std::size_t n = p_.size();
  const std::size_t m = list_.neighbour.size();
  list_.rev_offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < m; ++k)
    ++list_.rev_offset[static_cast<std::size_t>(list_.neighbour[k]) + 1];
  for (std::size_t j = 0; j < n; ++j) list_.rev_offset[j + 1] += list_.rev_offset[j];
  list_.rev_entry.resize(m);
  scratch_rev_.assign(list_.rev_offset.begin(), list_.rev_offset.end() - 1);
  for (std::size_t k = 0; k < m; ++k)
    list_.rev_entry[static_cast<std::size_t>(scratch_rev_[list_.neighbour[k]]++)] =
        static_cast<std::int64_t>(k);
  list_.pair.resize(m);
  // Region bookkeeping (see run_region): the reach of each row and of each particle's
  // reverse entries in index order.
  row_max_neighbour_.assign(n, -1);
  min_reverse_owner_.resize(n);
  for (std::size_t j = 0; j < n; ++j) min_reverse_owner_[j] = static_cast<std::int32_t>(j);
  for (std::size_t i = 0; i < n; ++i)
    for (std::int64_t k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const std::int32_t j = list_.neighbour[k];
      row_max_neighbour_[i] = std::max(row_max_neighbour_[i], j);
      min_reverse_owner_[j] = std::min(min_reverse_owner_[j], static_cast<std::int32_t>(i));
    }
  region_bounds_dirty_ = true;
  wall_springs_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool bottom = p_.sbx[i] != 0.0 || p_.sby[i] != 0.0 || p_.sbz[i] != 0.0;
    const bool top = p_.stx[i] != 0.0 || p_.sty[i] != 0.0 || p_.stz[i] != 0.0;
    wall_springs_[i] =
        static_cast<std::uint8_t>((bottom ? kBottomSpring : 0) | (top ? kTopSpring : 0));
  }
}

// ---- neighbour list --------------------------------------------------------------------------

void Engine::rebuild() {
  const std::size_t n = p_.size();
  need_rebuild_ = false;
  rebuild_after_step_ = false;
  ++rebuilds_;
  if (n == 0) {
    list_.offset.assign(1, 0);
    return;
  }
  detail::Team& tm = team();
  const double rmax = *std::max_element(p_.radius.begin(), p_.radius.end());
  const double skin = params_.skin;
  const double cs = 2.0 * rmax + skin;
  const int nx = static_cast<int>(std::floor(params_.length / cs));
  const int nz = static_cast<int>(std::floor(params_.width / cs));
  if (nx < 3 || nz < 3) {
    std::ostringstream m;
    m << "dem: the periodic box (" << params_.length << " x " << params_.width
      << " m) must be at least 3 cells of 2 r_max + skin = " << cs << " m in x and z";
    throw std::invalid_argument(m.str());
  }
  const double csx = params_.length / nx, csz = params_.width / nz;
  const auto [ymin_it, ymax_it] = std::minmax_element(p_.y.begin(), p_.y.end());
  const double ymin = *ymin_it;
  const int ny = std::max(1, static_cast<int>(std::floor((*ymax_it - ymin) / cs)) + 1);
  const int ncell = nx * ny * nz;

  // Cell index = (iy nz + iz) nx + ix: y slowest. (Measured: ordering the long axis slowest,
  // which shortens the index distance to the neighbours on the manuscript's long cell, ran
  // 25 % slower there, although callgrind's cache model counted fewer misses.)
  const int sx = 1, sz = nx, sy = nx * nz;
  auto cell_index = [&](std::size_t i) {
    const int ix = std::min(nx - 1, std::max(0, static_cast<int>(p_.x[i] / csx)));
    const int iz = std::min(nz - 1, std::max(0, static_cast<int>(p_.z[i] / csz)));
    const int iy = std::min(ny - 1, std::max(0, static_cast<int>((p_.y[i] - ymin) / cs)));
    return ix * sx + iy * sy + iz * sz;
  };

  // Counting sort of the particles by cell.
  cell_of_.resize(n);
  cell_start_.assign(static_cast<std::size_t>(ncell) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cell = cell_index(i);
    cell_of_[i] = cell;
    ++cell_start_[cell + 1];
  }
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  order_.resize(n);
  {
    // stable placement: scratch_i_ used as the running cursor per cell
    scratch_i_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      order_[scratch_i_[cell_of_[i]]++] = static_cast<std::int32_t>(i);
  }
  // Reorder the particles by cell; the old list keeps old indices, order_ maps new -> old.
  p_.permute(order_, scratch_d_, scratch_i_);
  for (std::size_t i = 0; i < n; ++i) cell_of_[i] = cell_index(i);
  std::swap(old_list_, list_);
  const bool have_old = old_list_.offset.size() == n + 1;

  // Candidate pairs: every j != i in the 27 surrounding cells closer than r_i + r_j + skin.
  bool overflow = true;
  while (overflow) {
    overflow = false;
    tmp_neigh_.resize(n * capacity_);
    tmp_count_.assign(n, 0);
    const std::size_t cap = capacity_;
    std::atomic<int> over{0};
    auto find_candidates = [&](int t) {
      int o = 0;
      for (std::int64_t ii = split_[t]; ii < split_[t + 1]; ++ii) {
        const std::size_t i = static_cast<std::size_t>(ii);
        const int cell = cell_of_[i];
        const int ix = (cell / sx) % nx;
        const int iy = (cell / sy) % ny;
        const int iz = (cell / sz) % nz;
        const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], ri = p_.radius[i];
        std::int32_t cnt = 0;
        for (int oy = -1; oy <= 1; ++oy) {
          const int jy = iy + oy;
          if (jy < 0 || jy >= ny) continue;
          for (int oz = -1; oz <= 1; ++oz) {
            const int jz = (iz + oz + nz) % nz;
            for (int ox = -1; ox <= 1; ++ox) {
              const int jx = (ix + ox + nx) % nx;
              const int c2 = jx * sx + jy * sy + jz * sz;
              for (std::int32_t jj = cell_start_[c2]; jj < cell_start_[c2 + 1]; ++jj) {
                const std::size_t j = static_cast<std::size_t>(jj);
                if (j <= i) continue;  // half list: each pair under its lower index
                const double dx = wrap_dx(xi - p_.x[j]);
                const double dy = yi - p_.y[j];
                const double dz = wrap_dz(zi - p_.z[j]);
                const double cut = ri + p_.radius[j] + skin;
                if (dx * dx + dy * dy + dz * dz < cut * cut) {
                  if (static_cast<std::size_t>(cnt) < cap) tmp_neigh_[i * cap + cnt] = jj;
                  ++cnt;
                }
              }
            }
          }
        }
        tmp_count_[i] = cnt;
        if (static_cast<std::size_t>(cnt) > cap) o = 1;
      }
      if (o) over.store(1, std::memory_order_relaxed);
    };
    tm.run(find_candidates);
    if (over.load(std::memory_order_relaxed)) {
      capacity_ *= 2;
      overflow = true;
    }
  }
  // Cell-sorted order above placed particles of one cell contiguously: recompute the cell
  // ranges in the new order (needed only for the next pass, done).
  list_.offset.resize(n + 1);
  list_.offset[0] = 0;
  for (std::size_t i = 0; i < n; ++i) list_.offset[i + 1] = list_.offset[i] + tmp_count_[i];
  const std::size_t total = static_cast<std::size_t>(list_.offset[n]);
  list_.neighbour.resize(total);
  list_.spring.resize(total);
  const std::size_t cap = capacity_;
  auto carry_springs = [&](int t) {
    for (std::int64_t ii = split_[t]; ii < split_[t + 1]; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const std::int64_t base = list_.offset[i];
      const std::int32_t oi = order_[i];
      for (std::int32_t k = 0; k < tmp_count_[i]; ++k) {
        const std::int32_t j = tmp_neigh_[i * cap + k];
        list_.neighbour[base + k] = j;
        Vec3 s{};
        if (have_old) {
          // Carry the spring of the same pair from the old list (old indices). The pair was
          // stored under the lower OLD index: under oi with the same orientation, or under oj
          // with n reversed (spring negated).
          const std::int32_t oj = order_[j];
          bool found = false;
          for (std::int64_t q = old_list_.offset[oi]; q < old_list_.offset[oi + 1]; ++q) {
            if (old_list_.neighbour[q] == oj) {
              s = old_list_.spring[q];
              found = true;
              break;
            }
          }
          for (std::int64_t q = old_list_.offset[oj]; q < old_list_.offset[oj + 1] && !found; ++q) {
            if (old_list_.neighbour[q] == oi) {
              s = -old_list_.spring[q];
              found = true;
            }
          }
        }
        list_.spring[base + k] = s;
      }
    }
  };
  tm.run(carry_springs);
  for (std::size_t i = 0; i < n; ++i) {
    p_.x_ref[i] = p_.x[i];
    p_.y_ref[i] = p_.y[i];
    p_.z_ref[i] = p_.z[i];
  }
  rebuild_reverse_index();
}

// ---- diagnostics -----------------------------------------------------------------------------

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
    if ((params_.bottom_wall && p_.y[i] < 0.0) || (params_.top_wall && p_.y[i] > wall_.y)) {
      m << "dem: particle " << p_.id[i] << " passed through a wall (y = " << p_.y[i]
        << " m, top wall at " << wall_.y << " m) at t = " << time_ << " s";
      throw InstabilityError(m.str());
    }
    for (std::int64_t k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(list_.neighbour[k]);
      const double dx = wrap_dx(p_.x[i] - p_.x[j]);
      const double dy = p_.y[i] - p_.y[j];
      const double dz = wrap_dz(p_.z[i] - p_.z[j]);
      const double delta = p_.radius[i] + p_.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz);
      const double rmin = std::min(p_.radius[i], p_.radius[j]);
      if (delta > params_.max_overlap * rmin) {
        m << "dem: overlap of particles " << p_.id[i] << " and " << p_.id[j] << " is "
          << delta / rmin << " of the smaller radius (limit " << params_.max_overlap
          << ") at t = " << time_ << " s";
        throw InstabilityError(m.str());
      }
    }
  }
}

double Engine::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    e += 0.5 * p_.mass[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
  return e;
}

std::size_t Engine::memory_bytes() const {
  std::size_t b = 0;
  auto& pp = const_cast<Particles&>(p_);
  pp.for_each_array(
      [&](std::vector<double>& a) { b += a.capacity() * sizeof(double); },
      [&](std::vector<std::int32_t>& a) { b += a.capacity() * sizeof(std::int32_t); });
  b += list_.offset.capacity() * sizeof(std::int64_t) +
       list_.neighbour.capacity() * sizeof(std::int32_t) + list_.spring.capacity() * sizeof(Vec3);
  b += list_.rev_offset.capacity() * sizeof(std::int64_t) +
       list_.rev_entry.capacity() * sizeof(std::int64_t) +
       list_.pair.capacity() * sizeof(PairForce) + wall_springs_.capacity() +
       (row_max_neighbour_.capacity() + min_reverse_owner_.capacity()) * sizeof(std::int32_t) +
       scratch_rev_.capacity() * sizeof(std::int64_t);
  b += old_list_.offset.capacity() * sizeof(std::int64_t) +
       old_list_.neighbour.capacity() * sizeof(std::int32_t) +
       old_list_.spring.capacity() * sizeof(Vec3);
  b += (tmp_neigh_.capacity() + tmp_count_.capacity() + cell_of_.capacity() +
        cell_start_.capacity() + order_.capacity() + scratch_i_.capacity()) *
           sizeof(std::int32_t) +
       scratch_d_.capacity() * sizeof(double);
  return b;
}

}  // namespace segmix::dem
