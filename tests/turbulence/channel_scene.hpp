// The k-epsilon channel of channel_kepsilon as a fluid-core scene for the turbulence tests: fluid
// on [0, 1.2) x (0, 2) between no-slip single-layer walls at y = 0 and y = 2 (periodic in x),
// given the exact log-law profile u+ = ln(E y+) / kappa at the wall distance.
#pragma once

#include <algorithm>
#include <cmath>

#include "ffsi/fluid/scene.hpp"

namespace ffsi::fluid::channel {

inline FluidHost<2> log_law_fluid(const FluidParams<2>& P, Real u_tau) {
  V<2> lo = V<2>::zero(), hi;
  hi[0] = Real(1.2), hi[1] = Real(2);
  return lattice<2>(
      lo, hi, P.dx, P.rho0, [](const V<2>&) { return true; },
      [&](const V<2>& x) {
        const Real yw = std::min(x[1], Real(2) - x[1]);
        return V<2>{u_tau / Real(0.41) * std::log(Real(9.8) * yw * u_tau / P.nu), Real(0)};
      });
}

template <class Solver>
void add_walls(Solver& s, Real dx) {
  V<2> a = V<2>::zero(), b = V<2>::zero();
  b[0] = Real(1.2);
  s.add_wall_set(wall_segment("bottom", a, b, dx, Real(1), V<2>::zero(), true, false));
  a[1] = b[1] = Real(2);
  s.add_wall_set(wall_segment("top", a, b, dx, Real(-1), V<2>::zero(), true, false));
}

}  // namespace ffsi::fluid::channel
