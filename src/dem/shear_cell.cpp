#include "segmix/dem/shear_cell.hpp"

#include <thread>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

namespace segmix::dem {

namespace {

/// Uniform double in [0, 1) from a 64-bit engine (bit-exact on every platform, unlike
/// std::uniform_real_distribution whose algorithm is implementation-defined).
double u01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

struct Spec {
  double radius;
  double rho;
  std::int32_t species;
};

/// 1/s, drag rate on the top wall while it settles onto the bed (see check_settled).
constexpr double kSettleWallDamping = 200.0;

std::int64_t steps_for(double seconds, double dt) {
  return std::max<std::int64_t>(1, std::llround(seconds / dt));
}

}  // namespace

EngineParams engine_params(const config::Case& c, const DemParams& d) {
  EngineParams e;
  e.law = d.law;
  e.dt = d.law.collision_time / d.timestep_fraction;
  e.gravity = c.flow.gravity;
  e.length = box_length(c);
  e.width = box_width(c);
  e.skin = d.skin * c.mixture.d_bar();
  e.bottom_wall = true;
  e.top_wall = true;
  e.threads = d.threads > 0 ? d.threads
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  e.max_overlap = d.max_overlap;
  e.pair_kernel = d.pair_kernel;
  return e;
}

Schedule schedule_of(const config::Case& c, const DemParams& d) {
  Schedule s;
  s.dt = engine_params(c, d).dt;
  s.shear_steps = steps_for(c.run.t_end, s.dt);
  s.sample_every = steps_for(d.sample_interval, s.dt);
  s.output_every = std::max(s.sample_every, steps_for(c.run.output_interval, s.dt));
  return s;
}

Bins profile_bins(const config::Case& c, const DemParams& d) {
  Bins b;
  b.width = d.bin_width > 0.0 ? d.bin_width : 0.5 * c.mixture.d_bar();
  b.count = static_cast<int>(std::ceil(1.15 * c.flow.height / b.width));
  return b;
}

Particles fill_box(const config::Case& c, const DemParams& d, double& fill_height) {
  const auto& m = c.mixture;
  const double l = box_length(c), w = box_width(c), h = c.flow.height;
  const double poly = d.effective_polydispersity(m.kind);
  std::mt19937_64 rng(d.seed);

  // Species: rising = large (size) or light (density), index 1; sinking index 0.
  const bool size_mix = m.kind == config::MixtureKind::Size;
  const double d_sink = size_mix ? m.d_S : m.d, d_rise = size_mix ? m.d_L : m.d;
  const double rho_sink = size_mix ? m.rho : m.rho_H, rho_rise = size_mix ? m.rho : m.rho_L;
  const double v_total = m.phi * l * w * h;
  const double c0 = c.initial.c0;
  std::vector<Spec> spec;
  auto generate = [&](double d_nom, double rho, std::int32_t species, double target) {
    double acc = 0.0;
    while (true) {
      const double dia = d_nom * (1.0 + poly * (2.0 * u01(rng) - 1.0));
      const double v = std::numbers::pi / 6.0 * dia * dia * dia;
      if (acc + 0.5 * v > target) break;
      acc += v;
      spec.push_back({0.5 * dia, rho, species});
    }
  };
  generate(d_sink, rho_sink, 0, (1.0 - c0) * v_total);
  generate(d_rise, rho_rise, 1, c0 * v_total);

  // Insertion order: by region (arrangement), largest first inside a region.
  const auto kind = c.initial.kind;
  auto region_of = [&](const Spec& s) -> int {
    if (kind == config::InitialKind::RisingTop) return s.species == 1 ? 1 : 0;
    if (kind == config::InitialKind::RisingBottom) return s.species == 1 ? 0 : 1;
    return 0;
  };
  std::vector<std::size_t> order(spec.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (region_of(spec[a]) != region_of(spec[b])) return region_of(spec[a]) < region_of(spec[b]);
    return spec[a].radius > spec[b].radius;
  });
  double vol_region0 = 0.0, vol_all = 0.0;
  for (const auto& s : spec) {
    const double v = 4.0 / 3.0 * std::numbers::pi * s.radius * s.radius * s.radius;
    vol_all += v;
    if (region_of(s) == 0) vol_region0 += v;
  }
  const bool layered = kind != config::InitialKind::Mixed;
  const double r_max = std::max_element(spec.begin(), spec.end(), [](auto& a, auto& b) {
                         return a.radius < b.radius;
                       })->radius;

  const PeriodicBox box(l, w);
  double H = h * m.phi / d.fill_fraction;
  for (int attempt = 0; attempt < 12; ++attempt, H *= 1.15) {
    const double split = layered ? H * vol_region0 / vol_all : H;
    // The neighbour search's cell grid with cells of 2 r_max: two overlapping spheres are in
    // adjacent cells. Each cell chains the particles placed in it (head, then next).
    const CellGrid grid(l, w, 0.0, H, 2.0 * r_max);
    std::vector<std::int32_t> head(static_cast<std::size_t>(grid.cells()), -1), next;
    next.reserve(spec.size());
    std::vector<double> px, py, pz;
    px.reserve(spec.size());
    py.reserve(spec.size());
    pz.reserve(spec.size());
    bool ok_all = true;
    for (std::size_t q = 0; q < order.size() && ok_all; ++q) {
      const Spec& s = spec[order[q]];
      const double y_lo = (layered && region_of(s) == 1) ? split : 0.0;
      const double y_hi = (layered && region_of(s) == 0) ? split : H;
      if (y_hi - y_lo < 2.0 * s.radius) {
        ok_all = false;
        break;
      }
      bool placed = false;
      for (int t = 0; t < 20000 && !placed; ++t) {
        const double x = l * u01(rng), z = w * u01(rng);
        const double y = y_lo + s.radius + (y_hi - y_lo - 2.0 * s.radius) * u01(rng);
        const int cell = grid.index(x, y, z);
        bool free = true;
        grid.for_each_adjacent(cell, [&](int c2) {
          if (!free) return;
          for (std::int32_t k = head[c2]; k >= 0 && free; k = next[k])
            free = !spheres_touch(box.branch(x, y, z, px[k], py[k], pz[k]),
                                  s.radius + spec[order[k]].radius);
        });
        if (!free) continue;
        next.push_back(head[cell]);
        head[cell] = static_cast<std::int32_t>(px.size());
        px.push_back(x);
        py.push_back(y);
        pz.push_back(z);
        placed = true;
      }
      if (!placed) ok_all = false;
    }
    if (!ok_all) continue;  // retry taller
    Particles p;
    for (std::size_t q = 0; q < order.size(); ++q) {
      const Spec& s = spec[order[q]];
      p.add(px[q], py[q], pz[q], s.radius, s.rho, s.species, static_cast<std::int32_t>(q));
    }
    fill_height = H;
    return p;
  }
  throw std::runtime_error("dem: random insertion failed; lower dem.fill_fraction");
}

ShearCell::ShearCell(const config::Case& c, const DemParams& d)
    : ShearCell(c, d, Particles{}, 0.0, true) {}

ShearCell::ShearCell(const config::Case& c, const DemParams& d, Particles particles)
    : ShearCell(c, d, std::move(particles), 0.0, false) {}

ShearCell::ShearCell(const config::Case& c, const DemParams& d, Particles particles,
                     double fill_height, bool fill)
    : case_(c),
      dem_(d),
      length_(box_length(c)),
      width_(box_width(c)),
      fill_height_(fill_height),
      engine_(engine_params(c, d), fill ? fill_box(c, d, fill_height_) : std::move(particles)) {
  const double dt = engine_.params().dt;
  TopWall& wall = engine_.top_wall();
  wall.y = fill_height_;
  wall.mass = c.overburden() * area() / c.flow.gravity;
  wall.vy = 0.0;
  wall.ux = 0.0;
  wall.fixed = true;  // settling stage 1
  recompute_totals();
  const Schedule schedule = schedule_of(c, d);
  shear_steps_total_ = schedule.shear_steps;
  sample_every_ = schedule.sample_every;
  output_every_ = schedule.output_every;
  settle_check_every_ = steps_for(0.01, dt);
  meas_.bins = profile_bins(c, d);
  const std::size_t nb = static_cast<std::size_t>(meas_.bins.count);
  for (auto* v : {&meas_.w_vol_rising, &meas_.w_vol_total, &meas_.w_mass, &meas_.w_mom,
                  &meas_.w_force, &meas_.dev_mass, &meas_.dev_mom, &meas_.dev_mass_y})
    v->assign(nb, 0.0);
}

double ShearCell::sheared_time() const {
  if (shear_start_step_ < 0) return 0.0;
  return static_cast<double>(engine_.steps() - shear_start_step_) * engine_.params().dt;
}

double ShearCell::progress_fraction() const {
  if (phase_ == Phase::Done) return 1.0;
  if (shear_start_step_ < 0) return 0.0;
  return static_cast<double>(engine_.steps() - shear_start_step_) /
         static_cast<double>(shear_steps_total_);
}

std::int64_t ShearCell::advance(std::int64_t max_steps) {
  if (phase_ == Phase::Done || max_steps < 1) return 0;
  // Steps to the next event: a multiple of the settling check while settling; of the sample
  // or output interval, or the end, while shearing.
  auto to_next_multiple = [](std::int64_t s, std::int64_t every) { return every - s % every; };
  std::int64_t n = max_steps;
  const std::int64_t s0 = engine_.steps() - shear_start_step_;
  if (phase_ == Phase::Settling) {
    n = std::min(n, to_next_multiple(engine_.steps(), settle_check_every_));
  } else {
    n = std::min({n, to_next_multiple(s0, sample_every_), to_next_multiple(s0, output_every_),
                  shear_steps_total_ - s0});
  }
  n = std::max<std::int64_t>(n, 1);
  engine_.run(n);
  if (phase_ == Phase::Settling) {
    if (engine_.steps() % settle_check_every_ == 0) check_settled();
    return n;
  }
  const std::int64_t s = engine_.steps() - shear_start_step_;
  if (s % sample_every_ == 0 || s == shear_steps_total_) sample();
  if (s % output_every_ == 0 || s == shear_steps_total_) flush_window();
  if (s >= shear_steps_total_) phase_ = Phase::Done;
  return n;
}

void ShearCell::check_settled() {
  const double t = engine_.time();
  const Particles& p = engine_.particles();
  const TopWall& wall = engine_.top_wall();
  const double n = static_cast<double>(p.size());
  const double ke = engine_.kinetic_energy() + 0.5 * wall.mass * wall.vy * wall.vy;
  const double scale = (particle_mass_ / n) * case_.flow.gravity * case_.mixture.d_bar();
  const bool calm = ke / n < dem_.settle_tolerance * scale;
  if (settle_stage_ == 0 && t >= 0.05 && calm) {
    // Stage 2: lower the wall onto the highest particle, at rest, and release it.
    double top = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.y[i] + p.radius[i]);
    TopWall& w = engine_.top_wall();
    w.y = top;
    w.vy = 0.0;
    w.fixed = false;
    // The wall on the bed is a heavy mass on soft springs (the wall contacts' stiffness scales
    // with the particles' mass): a lightly damped oscillation of period ~20 ms at
    // P = 20 rho_B g h that would take seconds to decay. A drag of rate 1/(5 ms) on the wall,
    // while settling only, removes it within a few periods.
    w.damping = kSettleWallDamping;
    settle_stage_ = 1;
    release_time_ = t;
    return;
  }
  if (settle_stage_ == 1 && t >= release_time_ + 0.02 && calm) {
    meas_.settle_time = t;
    double fb = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) fb += p.bottom_force[i];
    meas_.settled_bottom_pressure = fb / area();
    meas_.settled_height = wall.y;
    start_shear();
    return;
  }
  if (t > dem_.settle_max_time) {
    std::ostringstream m;
    m << "dem: the bed did not settle within dem.settle_max_time = " << dem_.settle_max_time
      << " s (kinetic energy per particle " << ke / n / scale
      << " m g d_bar, tolerance dem.settle_tolerance = " << dem_.settle_tolerance << ")";
    throw InstabilityError(m.str());
  }
}

void ShearCell::start_shear() {
  phase_ = Phase::Shearing;
  shear_start_step_ = engine_.steps();
  TopWall& wall = engine_.top_wall();
  h_shear_ = wall.y;
  wall.damping = 0.0;  // the sheared wall is free in y
  rho_B_ = particle_mass_ / (area() * h_shear_);
  const double gdot = case_.flow.shear_rate;
  wall.ux = gdot * h_shear_;
  Particles& p = engine_.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    // start from the imposed simple shear: u = gdot y, spin = vorticity / 2 = -gdot/2 about z
    p.vx[i] = gdot * p.y[i];
    p.wz[i] = -0.5 * gdot;
    p.z_origin[i] = p.z[i] + p.image_z[i] * width_;
  }
  Stabiliser& st = engine_.stabiliser();
  st.active = dem_.gain > 0.0;
  st.gain = dem_.gain;
  st.shear_rate = gdot;
  st.d_bar = case_.mixture.d_bar();
  st.p_top = case_.overburden();
  st.rho_B_g = rho_B_ * case_.flow.gravity;
  st.height = h_shear_;
  sample();  // t = 0
}

void ShearCell::sample() {
  const Particles& p = engine_.particles();
  const TopWall& wall = engine_.top_wall();
  const double t = sheared_time();
  const std::size_t nb = static_cast<std::size_t>(meas_.bins.count);
  // scratch rows reused between samples (no allocation in the time loop)
  auto& vr = scratch_[0];
  auto& vt = scratch_[1];
  auto& ms = scratch_[2];
  auto& mo = scratch_[3];
  auto& fy = scratch_[4];
  auto& my = scratch_[5];
  for (auto& v : scratch_) v.assign(nb, 0.0);
  accumulate_volumes(p, meas_.bins, vr, vt);
  accumulate_velocity(p, meas_.bins, ms, mo, my);
  accumulate_plane_forces(p, engine_.neighbours(), meas_.bins, fy);
  double fb = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) fb += p.bottom_force[i];
  meas_.t.push_back(t);
  meas_.yR.push_back(segregation_index(meas_.bins, vr, vt, wall.y));
  meas_.wall_y.push_back(wall.y);
  meas_.wall_pressure.push_back(wall.force / area());
  meas_.bottom_pressure.push_back(fb / area());
  meas_.phi.push_back(particle_volume_ / (area() * wall.y));
  meas_.kinetic_energy.push_back(engine_.kinetic_energy());
  meas_.msd.push_back(msd_z(p, width_));
  for (std::size_t b = 0; b < nb; ++b) {
    meas_.w_vol_rising[b] += vr[b];
    meas_.w_vol_total[b] += vt[b];
    meas_.w_mass[b] += ms[b];
    meas_.w_mom[b] += mo[b];
    meas_.w_force[b] += fy[b];
  }
  ++meas_.w_samples;
  if (t >= dem_.fit_start - 1e-12) {
    for (std::size_t b = 0; b < nb; ++b) {
      meas_.dev_mass[b] += ms[b];
      meas_.dev_mom[b] += mo[b];
      meas_.dev_mass_y[b] += my[b];
    }
    ++meas_.dev_samples;
  }
}

void ShearCell::flush_window() {
  if (meas_.w_samples == 0) return;
  const std::size_t nb = static_cast<std::size_t>(meas_.bins.count);
  const double ns = static_cast<double>(meas_.w_samples);
  meas_.profile_t.push_back(sheared_time());
  for (std::size_t b = 0; b < nb; ++b) {
    const WindowBin v = window_bin(meas_.w_vol_rising[b], meas_.w_vol_total[b], meas_.w_mass[b],
                                   meas_.w_mom[b], ns, area(), meas_.bins.width);
    meas_.c.push_back(v.c);
    meas_.ux.push_back(v.ux);
    meas_.pressure.push_back(meas_.w_force[b] / ns / area());
    meas_.phi_y.push_back(v.phi);
  }
  for (auto* v :
       {&meas_.w_vol_rising, &meas_.w_vol_total, &meas_.w_mass, &meas_.w_mom, &meas_.w_force})
    std::fill(v->begin(), v->end(), 0.0);
  meas_.w_samples = 0;
}

Summary ShearCell::summary() const {
  Summary s;
  const Particles& p = engine_.particles();
  s.particles = p.size();
  s.steps = engine_.steps();
  s.shear_steps = shear_start_step_ >= 0 ? engine_.steps() - shear_start_step_ : 0;
  s.settle_time = meas_.settle_time;
  s.settled_bottom_pressure = meas_.settled_bottom_pressure;
  s.settled_expected_bottom_pressure =
      case_.overburden() + particle_mass_ * case_.flow.gravity / area();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double gdot = case_.flow.shear_rate, dbar = case_.mixture.d_bar();
  s.D_z = fit_diffusivity(meas_.t, meas_.msd, dem_.fit_start, dem_.fit_end);
  s.C_D = s.D_z / (gdot * dbar * dbar);
  s.yR_final = meas_.yR.empty() ? nan : meas_.yR.back();
  auto mean_of = [&](const std::vector<double>& v) {
    if (v.empty()) return nan;
    double a = 0.0;
    for (double x : v) a += x;
    return a / static_cast<double>(v.size());
  };
  s.phi = mean_of(meas_.phi);
  s.height = mean_of(meas_.wall_y);
  s.rho_B = particle_mass_ / (area() * s.height);
  s.top_wall_pressure_mean = mean_of(meas_.wall_pressure);
  s.bottom_pressure_mean = mean_of(meas_.bottom_pressure);
  // Velocity-profile deviation over the interior (bins whose centre is at least d_bar from
  // either wall), each bin compared at the mean height of its particles: next to a flat wall
  // the grains stack in layers, and a bin d_bar/2 wide holding mostly one layer has that mean
  // up to a quarter bin from its centre (15-20 % of gdot y at the first interior bin), a bias
  // of the binning, not a deviation of the flow.
  for (int b = 0; b < meas_.bins.count; ++b) {
    const double mass = meas_.dev_mass[b];
    s.profile_y.push_back(meas_.bins.centre(b));
    s.profile_y_particles.push_back(mass > 0.0 ? meas_.dev_mass_y[b] / mass : nan);
    s.profile_ux.push_back(mass > 0.0 ? meas_.dev_mom[b] / mass : nan);
  }
  // NaN before the first counted sample (every bin's mass is still 0)
  const ProfileDeviation d = velocity_profile_deviation(meas_.bins, meas_.dev_mass, meas_.dev_mom,
                                                        meas_.dev_mass_y, gdot, h_shear_, dbar);
  s.velocity_profile_max_dev = d.of_top_speed;
  s.velocity_profile_max_dev_local = d.local;
  return s;
}

void ShearCell::recompute_totals() {
  // Summed in identity order, so the totals do not depend on the cell sorting (a restored
  // run computes bitwise the same numbers).
  const Particles& p = engine_.particles();
  std::vector<std::int32_t> by_id(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    by_id[static_cast<std::size_t>(p.id[i])] = static_cast<std::int32_t>(i);
  particle_volume_ = 0.0;
  particle_mass_ = 0.0;
  for (const std::int32_t i : by_id) {
    particle_volume_ += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3);
    particle_mass_ += p.mass[i];
  }
}

ShearCell::State ShearCell::state() const {
  return {static_cast<std::int32_t>(phase_),
          shear_start_step_,
          h_shear_,
          rho_B_,
          fill_height_,
          settle_stage_,
          release_time_};
}

void ShearCell::restore(const State& s) {
  phase_ = static_cast<Phase>(s.phase);
  shear_start_step_ = s.shear_start_step;
  h_shear_ = s.h_shear;
  rho_B_ = s.rho_B;
  fill_height_ = s.fill_height;
  settle_stage_ = s.settle_stage;
  release_time_ = s.release_time;
  recompute_totals();
  // A restart with a longer run.t_end continues shearing a finished run.
  if (phase_ == Phase::Done && engine_.steps() - shear_start_step_ < shear_steps_total_)
    phase_ = Phase::Shearing;
}

}  // namespace segmix::dem
