// Rough walls (dem.wall_roughness = "grains", docs/dem.md section 2) on a small bed (about 200
// particles, l = w = 15 mm, h = 12 mm, grains of d_L = 4 mm at coverage 0.4):
//  - the fill: each wall carries a random monolayer of grains centred on its plane, no two
//    overlapping, covering the requested area fraction to within one grain (N pi r^2 / (l w)
//    in (coverage - pi r^2 / (l w), coverage]); the free particles are the flat-wall fill
//    lifted by a grain radius, none overlapping a grain, with identities 0 .. n-1;
//  - settled: the bottom grains have not moved (bitwise), and the bottom wall, plane and
//    grains together, carries P + m_free g / (l w) within 3 % (the flat-wall test's bound);
//  - sheared: each top grain moves with the wall, x(t) = x(0) + U t (to round-off over the
//    steps, 1e-12 m) and y = y_wall one step behind (|y - y_wall| <= |v_wall| dt), and the top
//    grains carry most of the bed's push on the top wall (the plane meets only the grains
//    that reach between them).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "small_cell.hpp"

using namespace segmix;

namespace {

// the small cell with rough walls, sheared for 0.02 s
dem::test::Loaded load() {
  return dem::test::load(dem::test::kSmallCell, {"dem.wall_roughness=grains", "run.t_end=0.02",
                                                 "run.output_interval=0.01"});
}

double periodic_gap(double a, double b, double period) {
  double d = std::fabs(a - b);
  return std::min(d, period - d);
}

}  // namespace

TEST(DemRoughWalls, FillGluesARandomMonolayerToEachWall) {
  const auto [c, d] = load();
  double h_rough = 0.0, h_flat = 0.0;
  dem::WallGrains g;
  const dem::Particles p = dem::fill_cell(c, d, h_rough, g);
  const dem::Particles flat = dem::fill_box(c, d, h_flat);
  const double l = 0.015, w = 0.015, r = 0.002;
  const double disc = std::numbers::pi * r * r / (l * w);
  ASSERT_EQ(p.size(), flat.size() + g.bottom + g.top);
  EXPECT_DOUBLE_EQ(h_rough, h_flat + 2.0 * r);
  for (std::size_t n : {g.bottom, g.top}) {
    EXPECT_LE(static_cast<double>(n) * disc, 0.4);
    EXPECT_GT(static_cast<double>(n) * disc, 0.4 - disc);
  }
  auto overlap = [&](const dem::Particles& a, std::size_t i, const dem::Particles& b,
                     std::size_t j) {
    const double dx = periodic_gap(a.x[i], b.x[j], l), dz = periodic_gap(a.z[i], b.z[j], w);
    const double dy = a.y[i] - b.y[j];
    return std::sqrt(dx * dx + dy * dy + dz * dz) < a.radius[i] + b.radius[j];
  };
  const std::size_t top0 = p.size() - g.top;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool bottom = i < g.bottom, top = i >= top0;
    if (bottom || top) {
      EXPECT_EQ(p.y[i], bottom ? 0.0 : h_rough);
      EXPECT_EQ(p.radius[i], r);
      EXPECT_DOUBLE_EQ(p.mass[i], dem::kWallGrainMass);
      EXPECT_GE(p.id[i], static_cast<std::int32_t>(flat.size()));
    } else {
      // the flat fill's particle, lifted by a grain radius
      const std::size_t k = i - g.bottom;
      EXPECT_EQ(p.id[i], flat.id[k]);
      EXPECT_EQ(p.x[i], flat.x[k]);
      EXPECT_EQ(p.z[i], flat.z[k]);
      EXPECT_EQ(p.y[i], flat.y[k] + r);
      EXPECT_EQ(p.mass[i], flat.mass[k]);
    }
    for (std::size_t j = i + 1; j < p.size(); ++j)
      EXPECT_FALSE(overlap(p, i, p, j)) << "rows " << i << " and " << j;
  }
}

TEST(DemRoughWalls, SettledBedOnGrainsCarriesItsWeightAndBottomGrainsStayPut) {
  const auto [c, d] = load();
  dem::ShearCell cell(c, d);
  const dem::WallGrains g = cell.engine().wall_grains();
  ASSERT_GT(g.bottom, 0u);
  ASSERT_GT(g.top, 0u);
  // the bottom grains by identity at the fill
  std::map<std::int32_t, std::array<double, 3>> at_fill;
  const dem::Particles& p = cell.engine().particles();
  for (std::size_t i = 0; i < g.bottom; ++i) at_fill[p.id[i]] = {p.x[i], p.y[i], p.z[i]};
  while (cell.phase() == dem::Phase::Settling) cell.step();
  ASSERT_EQ(cell.engine().wall_grains().bottom, g.bottom);
  for (std::size_t i = 0; i < g.bottom; ++i) {
    ASSERT_EQ(at_fill.count(p.id[i]), 1u) << "row " << i << " is not a bottom grain";
    const auto& x0 = at_fill[p.id[i]];
    EXPECT_EQ(p.x[i], x0[0]);
    EXPECT_EQ(p.y[i], x0[1]);
    EXPECT_EQ(p.z[i], x0[2]);
  }
  const dem::Rows free = cell.engine().free_rows();
  double mass = 0.0;
  for (std::size_t i = free.begin; i < free.end; ++i) mass += p.mass[i];
  const double area = 0.015 * 0.015;
  const double expected = c.overburden() + mass * 9.8 / area;
  EXPECT_NEAR(cell.measurements().settled_bottom_pressure, expected, 0.03 * expected);
  EXPECT_EQ(cell.summary().particles, free.end - free.begin);
}

TEST(DemRoughWalls, TopGrainsMoveWithTheWallAndCarryItsLoad) {
  const auto [c, d] = load();
  dem::ShearCell cell(c, d);
  while (cell.phase() == dem::Phase::Settling) cell.step();
  const dem::Engine& e = cell.engine();
  const dem::Particles& p = e.particles();
  const dem::WallGrains g = e.wall_grains();
  const double l = 0.015, dt = e.params().dt;
  std::map<std::int32_t, double> x0;  // unwrapped x at the start of shear, by identity
  for (std::size_t i = p.size() - g.top; i < p.size(); ++i) x0[p.id[i]] = p.x[i] + p.image_x[i] * l;
  const std::int64_t s0 = e.steps();
  double grains_push = 0.0, plane_push = 0.0;
  while (!cell.done()) {
    cell.step();
    for (std::size_t i = 0; i < p.size(); ++i)
      (i >= p.size() - g.top ? grains_push : plane_push) += p.top_force[i];
  }
  const double U = e.top_wall().ux, t = static_cast<double>(e.steps() - s0) * dt;
  ASSERT_GT(U, 0.0);
  for (std::size_t i = p.size() - g.top; i < p.size(); ++i) {
    ASSERT_EQ(x0.count(p.id[i]), 1u) << "row " << i << " is not a top grain";
    EXPECT_NEAR(p.x[i] + p.image_x[i] * l - x0[p.id[i]], U * t, 1e-12);
    EXPECT_EQ(p.vx[i], U);
    EXPECT_LE(std::fabs(p.y[i] - e.top_wall().y), std::fabs(e.top_wall().vy) * dt + 1e-15);
  }
  std::printf("push on the top wall: grains %.4g, plane %.4g (N summed over steps)\n", grains_push,
              plane_push);
  EXPECT_GT(grains_push, plane_push);
}
