// A fluid column driven against a single-layer wall: the water-hammer problem of linear
// acoustics. A uniform column moving at V onto a rigid wall is stopped by a compression wave
// that leaves the wall at the sound speed c; behind it the fluid is at rest and the pressure is
// rho0 c V (Joukowsky), until the wave comes back from the column's far end at t = 2H/c. The
// wall terms alone must do this: they must stop the column (no particle reaches the penetration
// guard's 0.2 dx, none crosses) and carry the pressure to the wall's load. The thin (two-sided)
// wall is crossed by the column: the side it runs onto is compressed to +rho0 c V, the side it
// leaves rarefied to -rho0 c V, so the wall carries 2 rho0 c V per unit length.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ffsi/fluid/scene.hpp"

using namespace ffsi;
using namespace ffsi::fluid;

namespace {

constexpr int kN = 40;          // spacings per unit length
constexpr Real kV = Real(0.1);  // impact speed, 1 % of c: the wave is linear to 2 %

FluidParams<2> impact_params() {
  FluidParams<2> P;
  P.rho0 = 1, P.c = 10, P.B = P.rho0 * P.c * P.c / 7;
  P.dx = Real(1) / kN, P.h = Real(1.2) * P.dx, P.mass = P.rho0 * P.dx * P.dx;
  P.nu = Real(1e-3), P.delta = Real(0.1), P.shift_A = kDefaultShifting;
  P.periodic[0] = true;
  P.lo[0] = 0, P.hi[0] = Real(0.5);
  P.lo[1] = Real(-1.2), P.hi[1] = Real(1.2);
  return P;
}

struct ImpactResult {
  double load = 0;           // mean wall load per unit length over the plateau, along -y
  double first_layer_p = 0;  // mean pressure of the particles within dx of the wall (y > 0)
  double min_gap = 1e30;     // smallest distance of a fluid particle to the wall [dx]
  long guard_hits = 0, crossings = 0;
};

// Runs the column [0, 0.5) x [ylo, 1) moving at -V onto the wall y = 0 to t = 0.15 (the wave
// returns from y = 1 at t = 0.2); the plateau is averaged over t = 0.05 .. 0.15.
ImpactResult run_impact(bool two_sided) {
  const auto P = impact_params();
  FluidSolver<Cpu, 2> s(P);
  V<2> lo = V<2>::zero(), hi;
  lo[1] = two_sided ? Real(-1) : Real(0);
  hi[0] = Real(0.5), hi[1] = 1;
  V<2> u0 = V<2>::zero();
  u0[1] = -kV;
  s.set_fluid(lattice<2>(lo, hi, P.dx, P.rho0, {}, [&](const V<2>&) { return u0; }));
  V<2> p0 = V<2>::zero(), p1 = V<2>::zero();
  p1[0] = Real(0.5);
  s.add_wall_set(wall_segment("wall", p0, p1, P.dx, Real(1), V<2>::zero(), true, two_sided));
  s.compute_wall_loads = true;
  ImpactResult r;
  int samples = 0;
  double t = 0;
  while (t < 0.15) {
    const Real dt = s.estimate_dt();
    s.predict(dt);
    s.correct(dt);
    s.commit();
    t += dt;
    r.min_gap = std::min(r.min_gap, s.wall_stats().step_min_gap);
    r.guard_hits += s.wall_stats().step_guard_hits;
    r.crossings += s.wall_stats().step_crossings;
    if (t < 0.05) continue;
    std::vector<V<2>> force, ap, am;
    s.wall_loads("wall", force, ap, am);
    double fy = 0;
    for (const auto& f : force) fy += f[1];
    r.load += -fy / 0.5;
    const auto h = s.fluid_host();
    double p = 0;
    int n = 0;
    for (std::size_t i = 0; i < h.x.size(); ++i)
      if (h.x[i][1] > 0 && h.x[i][1] < P.dx) p += P.pressure(h.rho[i]), ++n;
    r.first_layer_p += n ? p / n : 0;
    ++samples;
  }
  r.load /= samples, r.first_layer_p /= samples;
  std::printf(
      "%s wall: load %.4f, first-layer p %.4f (rho c V = %.4f), min gap %.3f dx, guard "
      "hits %ld, crossings %ld\n",
      two_sided ? "two-sided" : "one-sided", r.load, r.first_layer_p, double(P.rho0 * P.c * kV),
      r.min_gap, r.guard_hits, r.crossings);
  return r;
}

// Lone particles (no column to build a pressure, so their density is not the point) beside a
// two-sided wall of 20 particles along y = 0, from x = 0 to 20 dx, for one step.
FluidParams<2> lone_particle_params() {
  auto P = impact_params();
  P.delta = 0, P.shift_A = 0;
  P.rho_lo = Real(0.01), P.rho_hi = Real(100);
  return P;
}

void one_step_beside_the_wall(FluidSolver<Cpu, 2>& s, const FluidHost<2>& f, Real dx, Real dt) {
  s.set_fluid(f);
  V<2> p0 = V<2>::zero(), p1 = V<2>::zero();
  p1[0] = 20 * dx;
  s.add_wall_set(wall_segment("wall", p0, p1, dx, Real(1), V<2>::zero(), true, true));
  s.predict(dt);
  s.correct(dt);
  s.commit();
}

}  // namespace

TEST(WallImpact, ColumnOnAOneSidedWallStopsWithTheJoukowskyPressure) {
  const auto r = run_impact(false);
  const double pj = 1.0 * 10 * kV;
  EXPECT_NEAR(r.load, pj, 0.05 * pj);
  EXPECT_NEAR(r.first_layer_p, pj, 0.05 * pj);
  EXPECT_EQ(r.guard_hits, 0);
  EXPECT_GT(r.min_gap, 0.3);
}

TEST(WallImpact, ColumnThroughATwoSidedWallLoadsItWithTwiceTheJoukowskyPressure) {
  const auto r = run_impact(true);
  const double pj = 1.0 * 10 * kV;
  EXPECT_NEAR(r.load, 2 * pj, 0.05 * 2 * pj);
  EXPECT_NEAR(r.first_layer_p, pj, 0.05 * pj);
  EXPECT_EQ(r.guard_hits, 0);
  EXPECT_EQ(r.crossings, 0);
  EXPECT_GT(r.min_gap, 0.3);
}

// Where the guard acts: two lone particles shot at the two-sided wall, one onto the patch of wall
// particle 5 (it stops short of the wall and is put back at 0.2 dx), one through the patch of wall
// particle 14 (a crossing, put back on its own side). wall_event_counts must name those two wall
// particles and no other.
TEST(WallEvents, TheGuardsCorrectionsAreCountedAtTheWallParticleThatMadeThem) {
  const auto P = lone_particle_params();
  FluidSolver<Cpu, 2> s(P);
  FluidHost<2> f;
  auto at = [&](double x, double y, double v) {
    V<2> p, u = V<2>::zero();
    p[0] = Real(x), p[1] = Real(y), u[1] = Real(v);
    f.x.push_back(p), f.u.push_back(u), f.rho.push_back(P.rho0);
  };
  const double dx = P.dx;
  const Real dt = Real(0.002);
  at(5.5 * dx, 0.35 * dx, -0.25 * dx / 0.002);  // ends at 0.1 dx: put back at 0.2 dx
  at(14.5 * dx, 0.3 * dx, -0.6 * dx / 0.002);   // ends at -0.3 dx: through the wall
  one_step_beside_the_wall(s, f, P.dx, dt);
  EXPECT_EQ(s.wall_stats().step_guard_hits, 2);
  EXPECT_EQ(s.wall_stats().step_crossings, 1);
  std::vector<long long> hits, crossings;
  s.wall_event_counts("wall", hits, crossings);
  ASSERT_EQ(hits.size(), 20u);
  for (int m = 0; m < 20; ++m) {
    EXPECT_EQ(hits[m], m == 5 || m == 14 ? 1 : 0) << "wall particle " << m;
    EXPECT_EQ(crossings[m], m == 14 ? 1 : 0) << "wall particle " << m;
  }
  for (const auto& x : s.fluid_host().x) EXPECT_NEAR(double(x[1]), 0.2 * dx, 1e-6);
}

// A particle that goes round the free end of a two-sided wall ends the step on the wall's other
// side, over the end particle's patch, without having passed through the wall: its path meets
// the wall's line beyond the end. It is not a crossing, and the guard leaves it where it is
// (put back on the side it started from, it would be moved through the wall).
TEST(WallEvents, AParticleGoingRoundTheWallsEndIsNotPutBackAcrossIt) {
  const auto P = lone_particle_params();
  FluidSolver<Cpu, 2> s(P);
  const double dx = P.dx;
  const Real dt = Real(0.002);
  FluidHost<2> f;
  V<2> x = V<2>::zero(), u = V<2>::zero();
  x[0] = Real(20.3 * dx), x[1] = Real(0.3 * dx);  // beyond the end at 20 dx, above the line
  u[0] = Real(-0.5 * dx / dt), u[1] = Real(-0.6 * dx / dt);  // to (19.8, -0.3) dx
  f.x.push_back(x), f.u.push_back(u), f.rho.push_back(P.rho0);
  one_step_beside_the_wall(s, f, P.dx, dt);
  EXPECT_EQ(s.wall_stats().step_crossings, 0);
  EXPECT_EQ(s.wall_stats().step_guard_hits, 0);
  const auto end = s.fluid_host().x[0];
  EXPECT_LT(double(end[0]), 20 * dx);                // over the end particle's patch
  EXPECT_NEAR(double(end[1]), -0.3 * dx, 0.1 * dx);  // put back, it would be at +0.2 dx
}
