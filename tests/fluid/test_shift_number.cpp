// The shifting is an explicit diffusion of the particle positions (update.hpp, ShiftFn): one
// step multiplies a longitudinal displacement mode of wavenumber k by 1 - s_k with
// s_k = A U dt h k^2 exp(-k^2 h^2 / 4). Its fastest mode (k = 2/h, about the 4-spacing mode at
// h/dx = 1.2) has s = (4/e) A U dt / h, FluidParams::shift_number. Measured here on the solver:
// a lattice at rest whose columns are displaced by a small sine, one step (no pressure, no
// velocity), the displacement projected back onto the sine.
#include <gtest/gtest.h>

#include <cmath>

#include "tgv_common.hpp"

using namespace ffsi;
using namespace ffsi::fluid;

namespace {

// Fraction of a displacement xi sin(k x) removed by one step dt.
double measured_factor(const FluidParams<2>& P, int wavelength_in_dx, Real dt) {
  const double k = 2 * M_PI / (wavelength_in_dx * double(P.dx)), amp = 1e-3 * double(P.dx);
  FluidSolver<Cpu, 2> s(P);
  V<2> lo = V<2>::zero(), hi;
  hi[0] = hi[1] = 1;
  auto f = lattice<2>(lo, hi, P.dx, P.rho0);
  std::vector<double> xi(f.x.size());
  for (std::size_t a = 0; a < f.x.size(); ++a) {
    xi[a] = amp * std::sin(k * double(f.x[a][0]));
    f.x[a][0] += Real(xi[a]);
  }
  const auto x0 = f.x;
  s.set_fluid(f);
  s.predict(dt);
  s.correct(dt);
  s.commit();
  const auto g = s.fluid_host();
  double num = 0, den = 0;
  for (std::size_t i = 0; i < g.x.size(); ++i) {
    const auto a = g.id[i];
    double d = double(g.x[i][0]) - double(x0[a][0]);
    d -= std::round(d) * 1.0;  // periodic unit box
    num += d * xi[a];
    den += xi[a] * xi[a];
    EXPECT_EQ(g.u[i][0], Real(0)) << "the step moved particle " << a << " by pressure";
  }
  return -num / den;
}

FluidParams<2> params() {
  FluidParams<2> P = tgv::tgv_params(40);
  P.nu = 0;
  P.shift_A = kDefaultShifting;
  P.shift_cap = 1e6;  // the cap would bound larger displacements only; keep it out of the way
  return P;
}

}  // namespace

TEST(ShiftNumber, TheFastestModeLosesTheShiftNumberPerStep) {
  const FluidParams<2> P = params();
  const Real dt = Real(0.5) / P.shift_number(Real(1));  // s = 0.5
  const double s = measured_factor(P, 4, dt);
  EXPECT_NEAR(s, double(P.shift_number(dt)), 0.01 * double(P.shift_number(dt)));
}

TEST(ShiftNumber, ALongerModeLosesLessAsTheKernelSays) {
  const FluidParams<2> P = params();
  const Real dt = Real(0.5) / P.shift_number(Real(1));
  const double k = 2 * M_PI / (8 * double(P.dx)), kh2 = k * k * double(P.h) * double(P.h);
  const double want =
      double(P.shift_A) * double(P.u_ref) * double(dt) / double(P.h) * kh2 * std::exp(-kh2 / 4);
  EXPECT_NEAR(measured_factor(P, 8, dt), want, 0.02 * want);
}

// The solver's step keeps the shift at or below its limit (shift number 1): with a shifting
// four times the default's the acoustic step would give s ~ 4.4, and estimate_dt takes the
// shift's own step instead; with the shifting off the acoustic step is untouched.
TEST(ShiftNumber, TheStepKeepsTheShiftWithinItsLimit) {
  FluidParams<2> P = params();
  P.shift_A = 4 * kDefaultShifting;
  V<2> lo = V<2>::zero(), hi;
  hi[0] = hi[1] = 1;
  FluidSolver<Cpu, 2> strong(P);
  strong.set_fluid(lattice<2>(lo, hi, P.dx, P.rho0));
  const Real acoustic = P.cfl * P.h / P.c;  // the fluid is at rest
  ASSERT_GT(P.shift_number(acoustic), Real(2));
  EXPECT_NEAR(double(P.shift_number(strong.estimate_dt())), 1.0, 1e-5);
  P.shift_A = 0;
  FluidSolver<Cpu, 2> off(P);
  off.set_fluid(lattice<2>(lo, hi, P.dx, P.rho0));
  EXPECT_NEAR(double(off.estimate_dt()), double(acoustic), 1e-6 * double(acoustic));
}
