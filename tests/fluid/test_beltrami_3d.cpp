// The 3D fluid against an exact solution of the Navier-Stokes equations: the Arnold-Beltrami-
// Childress (ABC) flow in a periodic cube,
//   u = a (sin kz + cos ky),  v = a (sin kx + cos kz),  w = a (sin ky + cos kx),
// is a Beltrami field (curl u = k u), so (u.grad)u = grad(|u|^2 / 2) is balanced by the pressure
// p = -rho (|u|^2 - 3 a^2) / 2 and viscosity only scales it: u(t) = u(0) exp(-nu k^2 t), the
// kinetic energy decays as exp(-2 nu k^2 t). Unlike the 2D Taylor-Green vortex it varies along
// all three axes, so every 3D path of the fluid core is in it: the 3D kernel's normalisation, the
// 27-cell neighbour search, the 3D renormalisation of delta-SPH, the shift.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ffsi/fluid/scene.hpp"

using namespace ffsi;
using namespace ffsi::fluid;

namespace {

constexpr Real kA = Real(0.3);  // |u| <= 2 sqrt(3) a ~ 1.04: c = 10 keeps Ma ~ 0.1
constexpr Real kK = Real(2 * M_PI);

FluidParams<3> beltrami_params(int n) {
  FluidParams<3> P;
  P.rho0 = 1, P.c = 10, P.B = P.rho0 * P.c * P.c / 7;
  P.dx = Real(1) / n, P.h = Real(1.2) * P.dx, P.mass = P.rho0 * P.dx * P.dx * P.dx;
  P.nu = Real(0.01);  // Re = a / (nu k) ~ 4.8
  P.delta = Real(0.1), P.shift_A = kDefaultShifting, P.u_ref = 1;
  for (int a = 0; a < 3; ++a) P.periodic[a] = true, P.lo[a] = 0, P.hi[a] = 1;
  return P;
}

V<3> abc_velocity(const V<3>& x) {
  V<3> u;
  u[0] = kA * (std::sin(kK * x[2]) + std::cos(kK * x[1]));
  u[1] = kA * (std::sin(kK * x[0]) + std::cos(kK * x[2]));
  u[2] = kA * (std::sin(kK * x[1]) + std::cos(kK * x[0]));
  return u;
}

double kinetic_energy(const FluidHost<3>& f, Real mass) {
  double e = 0;
  for (const auto& u : f.u) e += 0.5 * double(mass) * double(dot(u, u));
  return e;
}

}  // namespace

TEST(Beltrami3D, KineticEnergyDecaysAsTheExactSolution) {
  const int n = 20;
  const double t_end = 0.2;
  const auto P = beltrami_params(n);
  auto f = lattice<3>(P.lo, P.hi, P.dx, P.rho0, {}, abc_velocity);
  for (std::size_t i = 0; i < f.x.size(); ++i) {  // the exact pressure, through the EOS
    const Real p = Real(-0.5) * P.rho0 * (dot(f.u[i], f.u[i]) - 3 * kA * kA);
    f.rho[i] = P.rho0 * std::pow(p / P.B + Real(1), Real(1) / Real(7));
  }
  FluidSolver<Cpu, 3> s(P);
  s.set_fluid(f);
  const double e0 = kinetic_energy(f, P.mass);
  while (s.time() < t_end - 1e-12) {
    const Real dt = std::min<Real>(s.estimate_dt(), Real(t_end - s.time()));
    s.predict(dt);
    s.correct(dt);
    s.commit();
  }
  const auto g = s.fluid_host();
  const double exact = e0 * std::exp(-2 * double(P.nu) * kK * kK * s.time());
  const double err = std::abs(kinetic_energy(g, P.mass) - exact) / exact;
  // The field's shape, not only its energy: the velocity against the decayed exact field.
  double num = 0, den = 0;
  const double decay = std::exp(-double(P.nu) * kK * kK * s.time());
  for (std::size_t i = 0; i < g.x.size(); ++i) {
    const V<3> d = g.u[i] - Real(decay) * abc_velocity(g.x[i]);
    num += double(dot(d, d)),
        den += decay * decay * double(dot(abc_velocity(g.x[i]), abc_velocity(g.x[i])));
  }
  const double l2 = std::sqrt(num / den);
  std::printf("n=%d^3 t=%g steps=%ld ke_error=%.4g velocity l2=%.4g (decay %.4f)\n", n, s.time(),
              s.step(), err, l2, decay * decay);
  EXPECT_LT(err, 0.02);
  EXPECT_LT(l2, 0.02);
}
