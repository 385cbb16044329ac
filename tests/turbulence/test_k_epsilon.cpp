// k-epsilon algebra: the source update converges to the exact decaying solution at first
// order in dt, stays positive for any dt, and the wall function reproduces the log law.
#include <gtest/gtest.h>

#include <cmath>

#include "ffsi/fluid/k_epsilon.hpp"

using namespace ffsi::fluid;

namespace {
double decay_error(double dt_fraction) {
  KEpsilonConstants<double> c;
  const double k0 = 0.01, eps0 = 0.002, t_end = 2 * k0 / eps0;
  const int steps = static_cast<int>(std::lround(1.0 / dt_fraction));
  const double dt = t_end / steps;
  KEpsilonState<double> s{k0, eps0};
  for (int i = 0; i < steps; ++i) k_epsilon_source_step(c, dt, 0.0, 0.0, 0.0, s);
  const auto ex = decaying_turbulence_exact(c, k0, eps0, t_end);
  return std::max(std::fabs(s.k / ex.k - 1), std::fabs(s.eps / ex.eps - 1));
}
}  // namespace

TEST(KEpsilon, DecayConvergesAtFirstOrder) {
  const double e1 = decay_error(1.0 / 200), e2 = decay_error(1.0 / 400),
               e3 = decay_error(1.0 / 800);
  EXPECT_LT(e3, 5e-3);  // the required 0.5% at t = 2 k0/eps0 needs ~800 steps over that time
  const double order = std::log2(e2 / e3);
  EXPECT_NEAR(order, 1.0, 0.1) << e1 << " " << e2 << " " << e3;
}

TEST(KEpsilon, SourceStepStaysPositiveForHugeSteps) {
  KEpsilonConstants<double> c;
  // dt = 1e4 turnover times: an explicit update would make k negative at once.
  KEpsilonState<double> s{1e-3, 10.0};
  for (int i = 0; i < 3; ++i) {
    const double k_old = s.k;
    const bool floored = k_epsilon_source_step(c, 1.0, 0.0, 0.0, 0.0, s);
    ASSERT_FALSE(floored);
    ASSERT_GT(s.k, 0.0);
    ASSERT_GT(s.eps, 0.0);
    ASSERT_LT(s.k, k_old);  // and it still decays
  }
}

TEST(KEpsilon, ZeroTurbulenceStaysZeroAndHasNoEddyViscosity) {
  KEpsilonConstants<double> c;
  KEpsilonState<double> s{0.0, 0.0};
  k_epsilon_source_step(c, 0.1, 0.0, 0.0, 0.0, s);
  EXPECT_LE(s.k, c.k_floor);
  EXPECT_NEAR(eddy_viscosity(c, s.k, s.eps), 0.0, 1e-18);
}

TEST(KEpsilon, WallFunctionSatisfiesLogLaw) {
  KEpsilonConstants<double> c;
  const double nu = 1e-6, y = 1e-3;
  for (double u : {0.05, 0.5, 5.0}) {
    const auto w = wall_friction_velocity(c, u, y, nu);
    if (w.log_layer) {
      EXPECT_GT(w.y_plus, 11.0);
      EXPECT_NEAR(u / w.u_tau, std::log(c.E * w.y_plus) / c.kappa, 1e-5 * u / w.u_tau);
    } else {
      EXPECT_NEAR(u / w.u_tau, w.y_plus, 1e-9 * w.y_plus);
    }
  }
  // Deep in the sublayer the linear law holds.
  EXPECT_FALSE(wall_friction_velocity(c, 1e-4, 1e-4, nu).log_layer);
  EXPECT_TRUE(wall_friction_velocity(c, 5.0, 1e-3, nu).log_layer);
}

TEST(KEpsilon, PaperInflowValuesGiveTheStatedViscosityRatio) {
  KEpsilonConstants<double> c;
  const double U0 = 1, nu = 1.0 / 200;
  const auto s = inflow_from_ratio(c, U0, 0.00489, 57.0, nu);
  EXPECT_NEAR(eddy_viscosity(c, s.k, s.eps) / nu, 57.0, 1e-9);
  // paper-notes: k/eps ~ 650 L/U0 for these values.
  EXPECT_NEAR(s.k / s.eps, 647.6, 1.0);
}

// The three production forms: equal in simple shear; Kato-Launder and the vorticity form give
// no k from pure compression; only the vorticity form ignores a compression superposed on a
// shear (the channel's acoustic mode, docs/kepsilon.md).
TEST(KEpsilon, ProductionFormsInShearAndCompression) {
  const double nut = 0.01, shear = 0.3, comp = 0.9;
  const double simple[2][2] = {{0, shear}, {0, 0}};  // du/dy
  const double pure[2][2] = {{0, 0}, {0, comp}};     // dv/dy
  const double both[2][2] = {{0, shear}, {0, comp}};
  const double ps = nut * shear * shear;
  EXPECT_NEAR(production<2>(nut, simple), ps, 1e-15);
  EXPECT_NEAR(production_kl<2>(nut, simple), ps, 1e-15);
  EXPECT_NEAR(production_vorticity<2>(nut, simple), ps, 1e-15);
  EXPECT_NEAR(production<2>(nut, pure), 2 * nut * comp * comp, 1e-15);
  EXPECT_EQ(production_kl<2>(nut, pure), 0.0);
  EXPECT_EQ(production_vorticity<2>(nut, pure), 0.0);
  // S = sqrt(shear^2 + 2 comp^2), Omega = shear.
  EXPECT_NEAR(production_kl<2>(nut, both), nut * shear * std::sqrt(shear * shear + 2 * comp * comp),
              1e-15);
  EXPECT_NEAR(production_vorticity<2>(nut, both), ps, 1e-15);
  // limited_production dispatches on the switches and caps at production_limit * eps.
  KEpsilonConstants<double> c;
  EXPECT_NEAR(limited_production<2>(c, nut, both, 1.0), ps, 1e-15);
  c.vorticity_production = false;
  EXPECT_NEAR(limited_production<2>(c, nut, both, 1.0), production_kl<2>(nut, both), 1e-15);
  c.kato_launder = false;
  EXPECT_NEAR(limited_production<2>(c, nut, both, 1.0), production<2>(nut, both), 1e-15);
  EXPECT_NEAR(limited_production<2>(c, nut, both, 1e-4), c.production_limit * 1e-4, 1e-15);
}

// The pair diffusivity of the diffusion operators: for D varying linearly from a to b over a
// pair's distance r, the steady 1D flux is q = L(a, b) (f_a - f_b) / r with L the logarithmic
// mean. Checked against a fine quadrature of df/dx = -q / D(x) (the jump across the pair for a
// unit flux is int_0^r dx / D(x)); the arithmetic mean (the earlier form) misses it by 10 % at
// the ratio 3 of the first two layers beside a wall (nu_t ~ y at y = dx/2, 3 dx/2).
TEST(KEpsilon, LogMeanPairDiffusivityIsTheExactFluxOfALinearDiffusivity) {
  for (double ratio : {1.0, 1.001, 1.02, 3.0, 5.0, 100.0}) {
    for (float a : {1e-4f, 0.37f}) {
      const float b = static_cast<float>(a * ratio);
      double jump = 0;  // int_0^1 dx / (a + (b - a) x), midpoint rule
      const int n = 200000;
      for (int i = 0; i < n; ++i) jump += 1.0 / (a + (b - a) * ((i + 0.5) / n)) / n;
      const double exact = 1.0 / jump;
      const float L = pair_diffusivity(a, b, true);
      EXPECT_NEAR(L / exact, 1.0, 2e-6) << a << " " << ratio;
      EXPECT_EQ(L, pair_diffusivity(b, a, true));  // symmetric: the pair sums stay conservative
      EXPECT_LE(L, 0.5f * (a + b) * (1 + 1e-6f));
      EXPECT_GE(L, std::sqrt(a * b) * (1 - 1e-6f));
    }
  }
  EXPECT_EQ(pair_diffusivity(0.25f, 0.25f, true), 0.25f);  // a = b: exactly a
  EXPECT_EQ(pair_diffusivity(0.0f, 0.0f, true), 0.0f);     // no diffusivity at all: no flux
  EXPECT_EQ(pair_diffusivity(0.0f, 1.0f, true), 0.0f);     // L(0, b) = 0
  EXPECT_EQ(pair_diffusivity(1.0f, 3.0f, false), 2.0f);    // the arithmetic form
  EXPECT_NEAR(pair_diffusivity(1.0, 3.0, false) / pair_diffusivity(1.0, 3.0, true), 1.0986, 1e-4);
  // Either side of the series switch (z^2 = 1e-4, ratio 1.0202) the value is the quotient's
  // (series error 4 z^4 / 45 < 1e-9 relative), in double and in float.
  for (double b : {1.0201, 1.0203}) {
    const double exact = (b - 1) / std::log(b);
    EXPECT_NEAR(pair_diffusivity(1.0, b, true) / exact, 1.0, 1e-9) << b;
    EXPECT_NEAR(pair_diffusivity(1.0f, float(b), true) / exact, 1.0, 1e-6) << b;
  }
}
