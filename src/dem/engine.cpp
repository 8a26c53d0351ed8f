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

void Engine::run(std::int64_t n) {
  for (std::int64_t k = 0; k < n; ++k) step();
}

void Engine::step() {
  if (need_rebuild_) rebuild();
  if (list_.rev_offset.size() != p_.size() + 1 ||
      list_.rev_entry.size() != list_.neighbour.size() || wall_springs_.size() != p_.size())
    rebuild_reverse_index();
  detail::Team& tm = team();
  // Pass A on every thread's block, a barrier, pass B. Each thread's busy time in each pass
  // (not its wait at the barrier) feeds the rebalancing of the blocks.
  using clock = std::chrono::steady_clock;
  std::atomic<int> moved{0};
  auto job = [&](int t) {
    const auto t0 = clock::now();
    pair_pass(split_pairs_[t], split_pairs_[t + 1]);
    const auto t1 = clock::now();
    tm.barrier();
    const auto t2 = clock::now();
    int m = 0;
    gather_and_integrate(split_gather_[t], split_gather_[t + 1], m);
    const auto t3 = clock::now();
    busy_[t].pairs += std::chrono::duration<double>(t1 - t0).count();
    busy_[t].gather += std::chrono::duration<double>(t3 - t2).count();
    if (m) moved.store(1, std::memory_order_relaxed);
  };
  tm.run(job);
  if (tm.size() > 1 && ++steps_since_rebalance_ >= kRebalanceInterval) rebalance();
  update_top_wall();
  if (moved.load(std::memory_order_relaxed)) need_rebuild_ = true;
  time_ += params_.dt;
  ++steps_;
  if (params_.check_interval > 0 && steps_ % params_.check_interval == 0) check_stability();
}

// ---- threads and load balance ----------------------------------------------------------------

detail::Team& Engine::team() {
  if (!team_.team || team_.team->size() != params_.threads)
    team_.team = std::make_unique<detail::Team>(params_.threads);
  const auto n = static_cast<std::int64_t>(p_.size());
  const auto blocks = static_cast<std::size_t>(params_.threads) + 1;
  if (split_pairs_.size() != blocks || split_pairs_.back() != n)
    reset_partition(params_.threads, n);
  return *team_.team;
}

void Engine::reset_partition(int threads, std::int64_t n) {
  const auto t_count = static_cast<std::size_t>(threads);
  split_pairs_.assign(t_count + 1, 0);
  for (int t = 0; t < threads; ++t) {
    std::int64_t b = 0, e = 0;
    detail::Team::split(n, t, threads, b, e);
    split_pairs_[static_cast<std::size_t>(t) + 1] = e;
  }
  split_gather_ = split_pairs_;
  busy_.assign(t_count, BusyTime{});
  steps_since_rebalance_ = 0;
}

void Engine::rebalance() {
  const std::size_t t_count = busy_.size();
  std::vector<double>& busy = scratch_busy_;  // no allocation once grown
  busy.resize(2 * t_count);
  for (std::size_t t = 0; t < t_count; ++t) {
    busy[t] = busy_[t].pairs;
    busy[t_count + t] = busy_[t].gather;
    busy_[t] = BusyTime{};
  }
  detail::rebalance_blocks(split_pairs_, std::span<const double>(busy.data(), t_count));
  detail::rebalance_blocks(split_gather_, std::span<const double>(busy.data() + t_count, t_count));
  steps_since_rebalance_ = 0;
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

void Engine::gather_and_integrate(std::int64_t begin, std::int64_t end, int& moved_out) {
  const ContactCoefficients c = coef_;
  const double dt = params_.dt;
  const double g = params_.gravity;
  const double l = params_.length, w = params_.width;
  const double lim2 = 0.25 * params_.skin * params_.skin;
  const bool bottom = params_.bottom_wall;
  const bool top = params_.top_wall;
  const double y_top = wall_.y;
  const Vec3 v_top{wall_.ux, wall_.vy, 0.0};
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
  int moved = 0;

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
    moved |= (ddx * ddx + ddy * ddy + ddz * ddz > lim2) ? 1 : 0;
  }
  moved_out = moved;
}

void Engine::update_top_wall() {
  // The top wall: its weight against the particles' push (index-order sum: deterministic).
  if (!params_.top_wall) return;
  const std::size_t n = p_.size();
  const double* __restrict TOPF = p_.top_force.data();
  // Only the top layer touches the wall: skipping the exact zeros leaves the same sum (adding
  // +0 changes nothing but the sign of an exactly zero total) and turns a 4-cycle dependent
  // add per particle, 2.4 us per step of serial time on the standard cell, into a
  // well-predicted test.
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (TOPF[i] != 0.0) s += TOPF[i];
  wall_.force = s;
  if (wall_.mass > 0.0 && !wall_.fixed) {
    const double fy = wall_.force - wall_.mass * params_.gravity;
    const double dt = params_.dt;
    // Symplectic Euler; the optional settling drag -M damping vy is taken implicitly.
    wall_.vy = (wall_.vy + fy / wall_.mass * dt) / (1.0 + wall_.damping * dt);
    wall_.y += wall_.vy * dt;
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
      for (std::int64_t ii = split_pairs_[t]; ii < split_pairs_[t + 1]; ++ii) {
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
    for (std::int64_t ii = split_pairs_[t]; ii < split_pairs_[t + 1]; ++ii) {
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
