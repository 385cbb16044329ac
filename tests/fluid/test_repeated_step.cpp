// Implicit coupling repeats the fluid's step with new wall data (FluidSolver::repredict, then
// correct): the k-th repeat must equal a first predict + correct run with the k-th walls, bit for
// bit, and commit and take the next step as that run does.
#include <gtest/gtest.h>

#include "tgv_common.hpp"

using namespace ffsi;
using namespace ffsi::fluid;

namespace {

// Fluid flowing over a single-layer wall y = 0 that moves with `wall_u` (shifting and delta-SPH
// on, so their state is part of what a repeat must restore).
FluidSolver<Cpu, 2> scene(bool repeats) {
  FluidParams<2> P = tgv::tgv_params(40);
  P.periodic[1] = false;
  P.lo[1] = Real(-0.2);
  P.hi[1] = Real(1);
  V<2> lo = V<2>::zero(), hi;
  hi[0] = 1;
  hi[1] = Real(0.5);
  FluidSolver<Cpu, 2> s(P);
  auto f = lattice<2>(lo, hi, P.dx, P.rho0);
  for (auto& u : f.u) u[0] = Real(0.3);
  s.set_fluid(f);
  V<2> p0 = V<2>::zero(), p1 = V<2>::zero();
  p1[0] = 1;
  s.add_wall_set(wall_segment("wall", p0, p1, P.dx, Real(1), V<2>::zero(), true, false));
  s.compute_wall_loads = true;
  s.set_step_repeats(repeats);
  return s;
}

// The wall of `base` displaced normal to itself by dy and moving with vy.
void move_wall(FluidSolver<Cpu, 2>& s, const std::vector<V<2>>& x0, const std::vector<V<2>>& n,
               Real dy, Real vy) {
  std::vector<V<2>> x = x0, u(x0.size(), V<2>::zero());
  for (std::size_t i = 0; i < x.size(); ++i) x[i][1] += dy, u[i][1] = vy;
  s.set_wall_state("wall", x, u, n);
}

struct Snapshot {
  FluidHost<2> f;
  std::vector<V<2>> force, ap, am;
};
Snapshot snap(const FluidSolver<Cpu, 2>& s) {
  Snapshot r{s.fluid_host(), {}, {}, {}};
  s.wall_loads("wall", r.force, r.ap, r.am);
  return r;
}
void expect_same(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.f.x.size(), b.f.x.size());
  for (std::size_t i = 0; i < a.f.x.size(); ++i) {
    ASSERT_EQ(a.f.x[i][0], b.f.x[i][0]) << i;
    ASSERT_EQ(a.f.x[i][1], b.f.x[i][1]) << i;
    ASSERT_EQ(a.f.u[i][1], b.f.u[i][1]) << i;
    ASSERT_EQ(a.f.rho[i], b.f.rho[i]) << i;
  }
  for (std::size_t m = 0; m < a.force.size(); ++m) ASSERT_EQ(a.force[m][1], b.force[m][1]) << m;
}

// Both commit the step alike (next dt, guard count) and take the next step bit-identically.
void expect_same_commit_and_next_step(FluidSolver<Cpu, 2>& ref, FluidSolver<Cpu, 2>& it, Real dt) {
  ref.commit(), it.commit();
  EXPECT_EQ(ref.estimate_dt(), it.estimate_dt());
  EXPECT_EQ(ref.guard_hits(), it.guard_hits());
  for (auto* s : {&ref, &it}) {
    s->predict(dt);
    s->correct(dt);
    s->commit();
  }
  expect_same(snap(ref), snap(it));
}

// The wall's normals, all +y.
std::vector<V<2>> up_normals(int n) {
  std::vector<V<2>> up(n, V<2>::zero());
  for (auto& v : up) v[1] = 1;
  return up;
}

std::vector<V<2>> wall_x(int n, Real dx) {
  std::vector<V<2>> x(n);
  for (int i = 0; i < n; ++i) x[i][0] = (Real(i) + Real(0.5)) * dx, x[i][1] = 0;
  return x;
}

}  // namespace

TEST(RepeatedStep, KthRepeatEqualsAFirstStepWithTheKthWalls) {
  const Real dt = Real(2e-4);
  auto ref = scene(false), it = scene(true);
  const auto x0 = wall_x(it.num_walls(), it.params().dx);
  const std::vector<V<2>> n = up_normals(it.num_walls());
  // `it` runs its step with other walls (at the start and midway) twice first, then the
  // reference's; the wall velocity at the start differs from the committed one, as in a repeat.
  move_wall(it, x0, n, 0, Real(0.3));
  it.predict(dt);
  move_wall(it, x0, n, Real(0.02), Real(0.5));
  it.correct(dt);
  const Snapshot other = snap(it);
  move_wall(it, x0, n, 0, Real(-0.4));
  it.repredict(dt);
  move_wall(it, x0, n, Real(-0.01), Real(-0.4));
  it.correct(dt);
  move_wall(it, x0, n, 0, Real(0.05));
  it.repredict(dt);
  move_wall(it, x0, n, Real(0.001), Real(0.05));
  it.correct(dt);
  move_wall(ref, x0, n, 0, Real(0.05));
  ref.predict(dt);
  move_wall(ref, x0, n, Real(0.001), Real(0.05));
  ref.correct(dt);
  const Snapshot a = snap(ref), b = snap(it);
  expect_same(a, b);
  // The walls did make a difference (the test would pass vacuously otherwise).
  double diff = 0;
  for (std::size_t i = 0; i < a.f.rho.size(); ++i)
    diff = std::max(diff, double(std::abs(a.f.rho[i] - other.f.rho[i])));
  EXPECT_GT(diff, 1e-4);
  // The step then commits the same and the next step is the same.
  expect_same_commit_and_next_step(ref, it, dt);
}

TEST(RepeatedStep, RepredictWithoutRepeatsIsRefused) {
  auto s = scene(false);
  s.predict(Real(1e-4));
  EXPECT_THROW(s.repredict(Real(1e-4)), std::logic_error);
}
