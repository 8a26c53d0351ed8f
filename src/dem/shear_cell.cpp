#include "segmix/dem/shear_cell.hpp"

#include <thread>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "segmix/config/input_error.hpp"
#include "segmix/io/hdf5_group.hpp"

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
  // A validated case (validate_for_dem: a box of 3 x 3 x 2 largest diameters at least, phi >=
  // 0.5) holds particles: one that reaches here empty was not validated.
  if (spec.empty()) throw std::logic_error("dem: fill_box: the case gives no particles");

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
    p.reserve(order.size());
    for (std::size_t q = 0; q < order.size(); ++q) {
      const Spec& s = spec[order[q]];
      p.add(px[q], py[q], pz[q], s.radius, s.rho, s.species, static_cast<std::int32_t>(q));
    }
    fill_height = H;
    return p;
  }
  // Bad input, not a numerical failure: at this fill fraction the particles do not fit.
  throw config::InputError(
      c.source, "dem.fill_fraction",
      fmt::format("= {}: the random insertion of {} particles failed up to a fill height of {} m "
                  "(12 attempts); lower it",
                  config::format_value(d.fill_fraction), spec.size(),
                  config::format_value(H / 1.15)));
}

namespace {
// One wall's grains: random sequential placement of discs of radius r in the periodic l x w
// plane at height y, until they cover `coverage` of it (no two overlapping); appended to p.
std::size_t place_wall_grains(Particles& p, std::mt19937_64& rng, double l, double w, double y,
                              double r, double coverage, std::int32_t first_id) {
  const double disc = std::numbers::pi * r * r;
  const auto target = static_cast<std::size_t>(std::floor(coverage * l * w / disc));
  const PeriodicBox box(l, w);
  const CellGrid grid(l, w, y, y, 2.0 * r);
  std::vector<std::vector<std::size_t>> in_cell(static_cast<std::size_t>(grid.cells()));
  std::vector<double> gx, gz;
  // at coverage 0.5 a few hundred grains need some ten thousand tries; the cap only ends a
  // placement that has jammed (the count placed is what the run uses, and is reported)
  for (std::size_t tries = 0; gx.size() < target && tries < 1000 * (target + 1); ++tries) {
    const double x = l * u01(rng), z = w * u01(rng);
    const int cell = grid.index(x, y, z);
    bool free = true;
    grid.for_each_adjacent(cell, [&](int c2) {
      for (std::size_t k : in_cell[static_cast<std::size_t>(c2)])
        free = free && !spheres_touch(box.branch(x, y, z, gx[k], y, gz[k]), 2.0 * r);
    });
    if (!free) continue;
    in_cell[static_cast<std::size_t>(cell)].push_back(gx.size());
    gx.push_back(x);
    gz.push_back(z);
  }
  const double rho = kWallGrainMass / (4.0 / 3.0 * std::numbers::pi * r * r * r);
  for (std::size_t k = 0; k < gx.size(); ++k)
    p.add(gx[k], y, gz[k], r, rho, 0, first_id + static_cast<std::int32_t>(k));
  return gx.size();
}
}  // namespace

Particles fill_cell(const config::Case& c, const DemParams& d, double& fill_height,
                    WallGrains& grains) {
  Particles free = fill_box(c, d, fill_height);
  grains = {};
  if (d.wall_roughness == WallRoughness::flat) return free;
  const double r = 0.5 * d.effective_wall_grain_diameter(c.mixture);
  const double l = box_length(c), w = box_width(c);
  // the grains' own stream, so that the free particles are those of the flat-wall fill
  std::mt19937_64 rng(d.seed ^ 0x5eed'9a11'0f'9a1eULL);
  const auto n_free = static_cast<std::int32_t>(free.size());
  Particles p;
  p.reserve(
      free.size() +
      static_cast<std::size_t>(2.0 * d.wall_grain_coverage * l * w / (std::numbers::pi * r * r)) +
      2);
  grains.bottom = place_wall_grains(p, rng, l, w, 0.0, r, d.wall_grain_coverage, n_free);
  // the species' densities as fill_box gave them, so that each mass is bitwise the fill's
  const auto& m = c.mixture;
  const bool size_mix = m.kind == config::MixtureKind::Size;
  const double rho_of[2] = {size_mix ? m.rho : m.rho_H, size_mix ? m.rho : m.rho_L};
  for (std::size_t i = 0; i < free.size(); ++i)
    p.add(free.x[i], free.y[i] + r, free.z[i], free.radius[i],
          rho_of[static_cast<std::size_t>(free.species[i])], free.species[i], free.id[i]);
  fill_height += 2.0 * r;
  grains.top = place_wall_grains(p, rng, l, w, fill_height, r, d.wall_grain_coverage,
                                 n_free + static_cast<std::int32_t>(grains.bottom));
  return p;
}

ShearCell::ShearCell(const config::Case& c, const DemParams& d)
    : ShearCell(c, d, Particles{}, 0.0, true) {}

ShearCell::ShearCell(const config::Case& c, const DemParams& d, const io::H5Group& checkpoint)
    : ShearCell(c, d, Particles{}, 0.0, false) {
  read_checkpoint(checkpoint);
}

ShearCell::ShearCell(const config::Case& c, const DemParams& d, Particles particles,
                     double fill_height, bool fill)
    : case_(c),
      dem_(d),
      length_(box_length(c)),
      width_(box_width(c)),
      fill_height_(fill_height),
      engine_(engine_params(c, d),
              fill ? fill_cell(c, d, fill_height_, fill_grains_) : std::move(particles)) {
  const double dt = engine_.params().dt;
  engine_.set_wall_grains(fill_grains_);
  // the cell's body forcing: the stabilising drag, inactive until the shear starts
  engine_.forcing().add(Stabiliser{});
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
  meas_.gradient.lag_samples = GradientWindows::samples_per_lag(
      d.msd_y_lag_strain, c.flow.shear_rate, static_cast<double>(sample_every_) * dt);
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
  const Rows free = free_rows();
  const double n = static_cast<double>(free.end - free.begin);
  const double ke = engine_.kinetic_energy() + 0.5 * wall.mass * wall.vy * wall.vy;
  const double scale = (particle_mass_ / n) * case_.flow.gravity * case_.mixture.d_bar();
  const bool calm = ke / n < dem_.settle_tolerance * scale;
  if (settle_stage_ == 0 && t >= 0.05 && calm) {
    // Stage 2: lower the wall onto the highest particle, at rest, and release it (with wall
    // grains, the grains' lowest points onto it: the engine moves them with the wall).
    double top = 0.0;
    for (std::size_t i = free.begin; i < free.end; ++i) top = std::max(top, p.y[i] + p.radius[i]);
    engine_.place_top_wall(top + (engine_.wall_grains().top > 0 ? p.radius[p.size() - 1] : 0.0));
    TopWall& w = engine_.top_wall();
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
  const Rows free = free_rows();
  for (std::size_t i = free.begin; i < free.end; ++i) {
    // start from the imposed simple shear: u = gdot y, spin = vorticity / 2 = -gdot/2 about z
    p.vx[i] = gdot * p.y[i];
    p.wz[i] = -0.5 * gdot;
    p.z_origin[i] = p.z[i] + p.image_z[i] * width_;
  }
  // the top wall's grains move with it from the first sheared step on
  for (std::size_t i = free.end; i < p.size(); ++i) p.vx[i] = wall.ux;
  Stabiliser& st = *engine_.forcing().find<Stabiliser>();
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
  const Rows free = free_rows();
  accumulate_volumes(p, meas_.bins, vr, vt, free);
  accumulate_velocity(p, meas_.bins, ms, mo, my, free);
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
  meas_.msd.push_back(msd_z(p, width_, free));
  meas_.gradient.sample(engine_.particles(), t, wall.y, free);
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
    // A bin the window's particles never reached (above the bed) has no c or u_x: window_bin
    // gives kEmptyBin, and phi = 0 or mass = 0 beside it says so (docs/output.md).
    const WindowBin v = window_bin(meas_.w_vol_rising[b], meas_.w_vol_total[b], meas_.w_mass[b],
                                   meas_.w_mom[b], ns, area(), meas_.bins.width);
    meas_.c.push_back(v.c);
    meas_.ux.push_back(v.ux);
    meas_.profile_mass.push_back(meas_.w_mass[b] / ns);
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
  s.particles = free_rows().end - free_rows().begin;
  s.wall_grains = engine_.wall_grains();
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
  const GradientDiffusivity dy =
      fit_gradient_diffusivity(meas_.gradient, dem_.fit_start, dem_.fit_end);
  s.D_y = dy.value;
  s.D_y_error = dy.error;
  s.D_y_windows = dy.windows;
  s.C_D_y = s.D_y / (gdot * dbar * dbar);
  const GradientProfile profile =
      fit_gradient_profile(meas_.gradient, dem_.fit_start, dem_.fit_end);
  s.D_y_band_windows = profile.bands.front().windows;
  if (s.D_y_band_windows > 0) {
    for (std::size_t b = 0; b < profile.bands.size(); ++b) {
      s.D_y_band.push_back(profile.bands[b].value);
      s.D_y_band_error.push_back(profile.bands[b].error);
      s.D_y_band_y.push_back(profile.y[b]);
    }
  }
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
    // a bin no particle visited: u_x kEmptyBin at the bin centre (as the profiles)
    const double mass = meas_.dev_mass[b], centre = meas_.bins.centre(b);
    s.profile_y.push_back(centre);
    s.profile_y_particles.push_back(mass > 0.0 ? meas_.dev_mass_y[b] / mass : centre);
    s.profile_ux.push_back(mass > 0.0 ? meas_.dev_mom[b] / mass : kEmptyBin);
  }
  // NaN before the first counted sample (every bin's mass is still 0)
  const ProfileDeviation d = velocity_profile_deviation(meas_.bins, meas_.dev_mass, meas_.dev_mom,
                                                        meas_.dev_mass_y, gdot, h_shear_, dbar);
  s.velocity_profile_max_dev = d.of_top_speed;
  s.velocity_profile_max_dev_local = d.local;
  const ContactOverlaps overlaps = engine_.contact_overlaps();
  s.contacts = overlaps.contacts;
  s.contact_overlap_mean = overlaps.mean;
  s.contact_overlap_max = overlaps.max;
  return s;
}

void ShearCell::recompute_totals() {
  // Summed in identity order, so the totals do not depend on the cell sorting (a restored
  // run computes bitwise the same numbers).
  // The free particles' identities are 0 .. n-1 (the wall grains' follow them).
  const Particles& p = engine_.particles();
  const Rows free = free_rows();
  std::vector<std::int32_t> by_id(free.end - free.begin);
  for (std::size_t i = free.begin; i < free.end; ++i)
    by_id[static_cast<std::size_t>(p.id[i])] = static_cast<std::int32_t>(i);
  particle_volume_ = 0.0;
  particle_mass_ = 0.0;
  for (const std::int32_t i : by_id) {
    particle_volume_ += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3);
    particle_mass_ += p.mass[i];
  }
}

// ---- checkpoint (docs/dem.md section 5) ------------------------------------------------------

namespace {

constexpr const char* kPhaseNames[] = {"settling", "shearing", "done"};

// The arrays of Measurements in a checkpoint: dataset name, member, units, and what sets their
// length (one per sample, per output window, per window and bin, or per bin).
enum class Extent { Samples, Windows, WindowBins, Bins };
struct MeasurementArray {
  const char* name;
  std::vector<double> Measurements::*array;
  const char* unit;
  Extent extent;
};
constexpr MeasurementArray kMeasurementArrays[] = {
    {"t", &Measurements::t, "s", Extent::Samples},
    {"yR", &Measurements::yR, "1", Extent::Samples},
    {"wall_y", &Measurements::wall_y, "m", Extent::Samples},
    {"wall_pressure", &Measurements::wall_pressure, "Pa", Extent::Samples},
    {"bottom_pressure", &Measurements::bottom_pressure, "Pa", Extent::Samples},
    {"phi", &Measurements::phi, "1", Extent::Samples},
    {"kinetic_energy", &Measurements::kinetic_energy, "J", Extent::Samples},
    {"msd_z", &Measurements::msd, "m^2", Extent::Samples},
    {"profile_t", &Measurements::profile_t, "s", Extent::Windows},
    {"profile_c", &Measurements::c, "1", Extent::WindowBins},
    {"profile_u_x", &Measurements::ux, "m/s", Extent::WindowBins},
    {"profile_mass", &Measurements::profile_mass, "kg", Extent::WindowBins},
    {"profile_pressure", &Measurements::pressure, "Pa", Extent::WindowBins},
    {"profile_phi", &Measurements::phi_y, "1", Extent::WindowBins},
    {"window_volume_rising", &Measurements::w_vol_rising, "m^3", Extent::Bins},
    {"window_volume", &Measurements::w_vol_total, "m^3", Extent::Bins},
    {"window_mass", &Measurements::w_mass, "kg", Extent::Bins},
    {"window_momentum_x", &Measurements::w_mom, "kg m/s", Extent::Bins},
    {"window_force_y", &Measurements::w_force, "N", Extent::Bins},
    {"fit_mass", &Measurements::dev_mass, "kg", Extent::Bins},
    {"fit_momentum_x", &Measurements::dev_mom, "kg m/s", Extent::Bins},
    {"fit_mass_y", &Measurements::dev_mass_y, "kg m", Extent::Bins},
};

// The closed MSD_y windows, one entry per window.
struct GradientArray {
  const char* name;
  std::vector<double> GradientWindows::*array;
  const char* unit;
};
constexpr GradientArray kGradientArrays[] = {
    {"msd_y_t_origin", &GradientWindows::t_origin, "s"},
    {"msd_y_t_lag", &GradientWindows::t_lag, "s"},
    {"msd_y_t_end", &GradientWindows::t_end, "s"},
    {"msd_y_lag", &GradientWindows::msd_lag, "m^2"},
    {"msd_y_end", &GradientWindows::msd_end, "m^2"},
};

}  // namespace

void Measurements::write_checkpoint(const io::H5Group& g) const {
  g.write_scalar("bin_width", bins.width, "m");
  g.write_scalar("bin_count", static_cast<std::int64_t>(bins.count), "1");
  const auto rows = static_cast<hsize_t>(profile_t.size());
  const auto nb = static_cast<hsize_t>(bins.count);
  for (const auto& a : kMeasurementArrays) {
    const std::vector<double>& v = this->*a.array;
    g.write(
        a.name, v, a.unit,
        a.extent == Extent::WindowBins ? std::vector<hsize_t>{rows, nb} : std::vector<hsize_t>{});
  }
  g.describe("window_volume", "sums over the samples of the current output window");
  g.describe("fit_mass", "sums over the samples with t >= dem.fit_start");
  g.write_scalar("window_samples", w_samples, "1");
  g.write_scalar("fit_samples", dev_samples, "1");
  for (const auto& a : kGradientArrays) g.write(a.name, gradient.*a.array, a.unit);
  g.describe("msd_y_t_origin", "closed MSD_y windows: origin time (measurements.hpp)");
  g.write_scalar("msd_y_lag_samples", gradient.lag_samples, "1");
  g.write_scalar("msd_y_position", gradient.position, "1");
  g.describe("msd_y_position", "samples since the open window's origin, 0 = none open");
  g.write_scalar("msd_y_band_low", gradient.band_low, "m");
  g.write_scalar("msd_y_band_high", gradient.band_high, "m");
  g.write_scalar("msd_y_open_t_origin", gradient.open_t_origin, "s");
  g.write_scalar("msd_y_open_t_lag", gradient.open_t_lag, "s");
  g.write_scalar("msd_y_open_lag", gradient.open_msd_lag, "m^2");
  g.write("msd_y_band_t_origin", gradient.band_t_origin, "s");
  g.describe("msd_y_band_t_origin", "closed MSD_y windows with band data: origin time");
  g.write("msd_y_band_height", gradient.band_height, "m");
  const auto band_shape = [&](std::size_t windows) {
    return std::vector<hsize_t>{static_cast<hsize_t>(windows),
                                static_cast<hsize_t>(GradientWindows::kBands)};
  };
  g.write("msd_y_band_lag", gradient.band_lag, "m^2", band_shape(gradient.band_t_origin.size()));
  g.write("msd_y_band_end", gradient.band_end, "m^2", band_shape(gradient.band_t_origin.size()));
  g.write_scalar("msd_y_open_height", gradient.open_height, "m");
  g.write_flag("msd_y_open_has_bands", gradient.open_has_bands);
  g.write("msd_y_open_band_lag", gradient.open_band_lag, "m^2");
  g.write_scalar("settle_time", settle_time, "s");
  g.write_scalar("settled_bottom_pressure", settled_bottom_pressure, "Pa");
  g.write_scalar("settled_height", settled_height, "m");
}

Measurements Measurements::read_checkpoint(const io::H5Group& g) {
  Measurements m;
  m.bins.width = g.read_scalar_double("bin_width", "m");
  const std::int64_t nb = g.read_scalar_int64("bin_count", "1");
  if (!(m.bins.width > 0.0)) g.fail("bin_width", "is not > 0");
  if (nb < 1 || nb > (std::int64_t{1} << 30)) g.fail("bin_count", "is not a count of bins");
  m.bins.count = static_cast<int>(nb);
  const std::size_t samples = g.read_doubles("t", "s").size();
  const std::size_t windows = g.read_doubles("profile_t", "s").size();
  const auto bins = static_cast<std::size_t>(nb);
  for (const auto& a : kMeasurementArrays) {
    const std::size_t n = a.extent == Extent::Samples   ? samples
                          : a.extent == Extent::Windows ? windows
                          : a.extent == Extent::Bins    ? bins
                                                        : windows * bins;
    m.*a.array = g.read_doubles(a.name, a.unit, n);
  }
  m.w_samples = g.read_scalar_int64("window_samples", "1");
  m.dev_samples = g.read_scalar_int64("fit_samples", "1");
  if (m.w_samples < 0) g.fail("window_samples", "is negative");
  if (m.dev_samples < 0) g.fail("fit_samples", "is negative");
  m.settle_time = g.read_scalar_double("settle_time", "s");
  m.settled_bottom_pressure = g.read_scalar_double("settled_bottom_pressure", "Pa");
  m.settled_height = g.read_scalar_double("settled_height", "m");
  GradientWindows& w = m.gradient;
  // checkpoint version 6 has no MSD_y windows: none is open or closed, and the samples per lag
  // are the cell's (lag_samples = 0 says so to ShearCell::read_checkpoint)
  if (!g.has("msd_y_t_origin")) {
    w.lag_samples = 0;
    return m;
  }
  const std::size_t closed = g.read_doubles("msd_y_t_origin", "s").size();
  for (const auto& a : kGradientArrays) w.*a.array = g.read_doubles(a.name, a.unit, closed);
  w.lag_samples = g.read_scalar_int64("msd_y_lag_samples", "1");
  w.position = g.read_scalar_int64("msd_y_position", "1");
  if (w.lag_samples < 1) g.fail("msd_y_lag_samples", "is not >= 1");
  if (w.position < 0 || w.position > 2 * w.lag_samples)
    g.fail("msd_y_position", "is not in 0 .. 2 msd_y_lag_samples");
  w.band_low = g.read_scalar_double("msd_y_band_low", "m");
  w.band_high = g.read_scalar_double("msd_y_band_high", "m");
  w.open_t_origin = g.read_scalar_double("msd_y_open_t_origin", "s");
  w.open_t_lag = g.read_scalar_double("msd_y_open_t_lag", "s");
  w.open_msd_lag = g.read_scalar_double("msd_y_open_lag", "m^2");
  // checkpoint version 7 has no band data: the bands start with the next window opened
  if (!g.has("msd_y_band_t_origin")) {
    w.open_has_bands = false;
    return m;
  }
  const std::size_t banded = g.read_doubles("msd_y_band_t_origin", "s").size();
  if (banded > closed) g.fail("msd_y_band_t_origin", "holds more windows than msd_y_t_origin");
  w.band_t_origin = g.read_doubles("msd_y_band_t_origin", "s", banded);
  w.band_height = g.read_doubles("msd_y_band_height", "m", banded);
  const auto per_band = static_cast<std::size_t>(GradientWindows::kBands);
  w.band_lag = g.read_doubles("msd_y_band_lag", "m^2", banded * per_band);
  w.band_end = g.read_doubles("msd_y_band_end", "m^2", banded * per_band);
  w.open_height = g.read_scalar_double("msd_y_open_height", "m");
  w.open_has_bands = g.read_flag("msd_y_open_has_bands");
  w.open_band_lag = g.read_doubles("msd_y_open_band_lag", "m^2");
  if (!w.open_band_lag.empty() && w.open_band_lag.size() != per_band)
    g.fail("msd_y_open_band_lag", "holds neither 0 nor kBands values");
  return m;
}

void ShearCell::write_checkpoint(const io::H5Group& root) const {
  engine_.write_checkpoint(root);
  const io::H5Group g = root.create_group("shear_cell");
  g.write_text("phase", kPhaseNames[static_cast<int>(phase_)]);
  g.write_scalar("shear_start_step", shear_start_step_, "1");
  g.describe("shear_start_step", "engine step at which shear started, -1 before");
  g.write_scalar("sheared_time", sheared_time(), "s");
  g.describe("sheared_time", "(steps - shear_start_step) dt, for the reader: not read back");
  g.write_scalar("h_shear", h_shear_, "m");
  g.describe("h_shear", "top-wall height when shear started");
  g.write_scalar("rho_B", rho_B_, "kg/m^3");
  g.describe("rho_B", "bulk density when shear started");
  g.write_scalar("fill_height", fill_height_, "m");
  g.write_scalar("settle_stage", static_cast<std::int64_t>(settle_stage_), "1");
  g.describe("settle_stage", "0: top wall held above the bed, 1: released onto it");
  g.write_scalar("release_time", release_time_, "s");
  meas_.write_checkpoint(root.create_group("measurements"));
}

void ShearCell::read_checkpoint(const io::H5Group& root) {
  const io::H5Group g = root.group("shear_cell");
  const std::string phase = g.read_text("phase");
  const auto* name = std::find(std::begin(kPhaseNames), std::end(kPhaseNames), phase);
  if (name == std::end(kPhaseNames))
    g.fail("phase", "is \"" + phase + "\", expected settling, shearing or done");
  const std::int64_t shear_start = g.read_scalar_int64("shear_start_step", "1");
  const double h_shear = g.read_scalar_double("h_shear", "m");
  const double rho_B = g.read_scalar_double("rho_B", "kg/m^3");
  const double fill_height = g.read_scalar_double("fill_height", "m");
  const std::int64_t settle_stage = g.read_scalar_int64("settle_stage", "1");
  if (settle_stage != 0 && settle_stage != 1) g.fail("settle_stage", "is not 0 or 1");
  const double release_time = g.read_scalar_double("release_time", "s");
  if (name != std::begin(kPhaseNames) && shear_start < 0)
    g.fail("shear_start_step", "is negative although shear has started");
  Measurements m = Measurements::read_checkpoint(root.group("measurements"));
  // last: a refused checkpoint leaves the cell as it was
  engine_.read_checkpoint(root);
  phase_ = static_cast<Phase>(name - std::begin(kPhaseNames));
  shear_start_step_ = shear_start;
  h_shear_ = h_shear;
  rho_B_ = rho_B;
  fill_height_ = fill_height;
  settle_stage_ = static_cast<std::int32_t>(settle_stage);
  release_time_ = release_time;
  if (m.gradient.lag_samples == 0) m.gradient.lag_samples = meas_.gradient.lag_samples;
  meas_ = std::move(m);
  recompute_totals();
  // A restart with a longer run.t_end continues shearing a finished run.
  if (phase_ == Phase::Done && engine_.steps() - shear_start_step_ < shear_steps_total_)
    phase_ = Phase::Shearing;
}

}  // namespace segmix::dem
