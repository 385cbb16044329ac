// Parameters of the WCSPH fluid core: plain data, copied by value into every kernel.
#pragma once

#include "ffsi/core/config.hpp"
#include "ffsi/core/kernels.hpp"
#include "ffsi/core/vec.hpp"
#include "ffsi/fluid/k_epsilon.hpp"

namespace ffsi::fluid {

// How the pressure gradient is symmetrised. Both are consistent thanks to the identity
// sum_b grad W V_b - sum_m W n_m S_m = 0 (see physics.hpp).
enum class PressureForm : int {
  // (p_b + p_a) where p_a >= 0, (p_b - p_a) where p_a < 0: the tensile-instability control of
  // Sun et al. (2018): momentum-conserving wherever the pressure is positive.
  kTensileControl = 0,
  // (p_b + p_a) everywhere: exactly momentum conserving, tensile-unstable at p < 0.
  kSymmetric = 1,
  // (p_b - p_a) everywhere: first-order consistent, no momentum conservation.
  kDifference = 2,
};

// The case schema's default shifting coefficient (fluid.shifting), for code that builds
// FluidParams without a case (tests, benchmarks).
constexpr Real kDefaultShifting = 30;

// 4/e: the Gaussian's largest k^2 exp(-k^2 h^2 / 4), times h^2 (FluidParams::shift_number).
constexpr double kShiftFastestMode = 1.4715177646857693;

template <int D>
struct FluidParams {
  using V = Vec<D, Real>;
  Real rho0 = 1;   // reference density [kg/m^D]
  Real c = 10;     // artificial sound speed [m/s]
  Real B = 0;      // Tait coefficient rho0 c^2 / gamma [Pa]
  Real nu = 0;     // kinematic viscosity [m^2/s]
  Real dx = 0;     // initial particle spacing [m]
  Real h = 0;      // smoothing length [m]
  Real mass = 0;   // particle mass rho0 dx^D (all particles equal) [kg]
  Real delta = 0;  // delta-SPH coefficient (Antuono 2010; 0.1 usual, 0 = off) [1]
  // Shifting dr = -A U dt h grad C (update.hpp): a shift velocity -A U h grad C, the same per
  // unit time whatever the step. A = 0 is off; shift_cap caps |dr| / dt at shift_cap U.
  Real shift_A = 0;    // shifting coefficient A [1]
  Real shift_cap = 4;  // cap on the shift velocity, in units of u_ref [1]
  Real u_ref = 1;      // reference velocity U of the case (fluid.reference_velocity) [m/s]
  Real cfl = 0.25;     // acoustic CFL number on h / (c + |u|max) [1]
  V g = V::zero();     // body acceleration [m/s^2]
  Real resist = 0;     // beta / rho0 of f = rho g - beta u (beta u0 = rho0 |g|) [1/s]
  Real guard = 0.2;    // minimum wall distance kept by the penetration guard [dx]
  // Acoustic bulk viscosity zeta = bulk_alpha h c in the momentum equation, zeta grad(div u):
  // damps compression waves only and vanishes with div u in the incompressible limit (k-eps
  // path: it shares the bulk term's prepass divergence). 0 = off [1]
  Real bulk_alpha = 0;
  Real rho_lo = 0.7, rho_hi = 1.3;  // sane density range, in units of rho0 [1]
  // Eq. 5's wall terms (normal flux + quadrature endpoint + Shepard normalisation) in the
  // density rate, pressure gradient and shifting gradient. false: plain fluid sums there (a
  // stability study's switch); the no-slip viscous wall term and the guard stay.
  bool normal_flux = true;
  PressureForm pressure_form = PressureForm::kDifference;
  bool periodic[D] = {};
  V lo = V::zero(), hi = V::zero();  // domain box [m]
  KEpsilonParams<Real> ke;           // k-epsilon closure (ke.on = false: laminar)

  FFSI_INLINE GaussianKernel<D, Real> kernel() const { return GaussianKernel<D, Real>(h); }
  // The shift dr = -A U dt h grad C is an explicit (forward Euler) diffusion of the particle
  // positions. For the Gaussian, grad C of a longitudinal displacement xi of wavenumber k is
  // k^2 exp(-k^2 h^2 / 4) xi, largest at k = 2/h: (4/e) xi / h^2 (the 4-spacing mode at
  // h/dx = 1.2; tests/fluid/test_shift_number.cpp measures it on the solver). One step
  // multiplies that mode by 1 - s with s = (4/e) A U dt / h, the shift number: the shift acts
  // per unit time only while s is well below 1; at s > 2 it over-corrects that mode every step
  // (held by shift_cap and the pressure), and its effect then depends on the step
  // (docs/filament.md, "The shifting's own step limit").
  FFSI_INLINE Real shift_number(Real dt) const {
    return Real(kShiftFastestMode) * shift_A * u_ref * dt / h;
  }
  // The step the shift may take: s = shift_number(dt) <= 1 keeps its fastest mode damped
  // monotonically (no overshoot), so its effect per unit time does not depend on the step.
  FFSI_INLINE Real shift_dt_limit() const {
    return shift_A > Real(0) ? h / (Real(kShiftFastestMode) * shift_A * u_ref) : Real(1e30);
  }
  // Tait EOS (Eq. 8) with gamma = 7, written out because powf is slow on both backends.
  FFSI_INLINE Real pressure(Real rho) const {
    const Real r = rho / rho0, r2 = r * r, r4 = r2 * r2;
    return B * (r4 * r2 * r - Real(1));
  }
};

}  // namespace ffsi::fluid
