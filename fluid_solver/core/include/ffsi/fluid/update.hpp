// Per-particle update functors of the predictor-corrector step, shifting and the wall guard.
#pragma once

#include <cstdint>

#include "ffsi/fluid/physics.hpp"

namespace ffsi::fluid {

// Particle kinds. Buffer particles (inflow emitter, outflow removal zone; open_boundary.hpp)
// take part in every sum, but their velocity and density are set by the open boundary each
// stage instead of being integrated: they only move, with the velocity they were given.
enum Kind : std::uint8_t { kFluid = 0, kBuffer = 1, kOutflow = 2 };

template <int D>
struct PredictFn {
  CellGrid<D, Real> grid;
  Real half_dt;
  const std::uint8_t* kind;
  const Real* drho;
  const V<D>* acc;
  V<D>*x, *u, *x0, *u0;
  Real *rho, *rho0;
  FFSI_INLINE void operator()(int a) const {
    x0[a] = x[a];
    u0[a] = u[a];
    rho0[a] = rho[a];
    x[a] = grid.wrap(x[a] + half_dt * u[a]);
    if (kind[a] != kFluid) return;
    u[a] += half_dt * acc[a];
    rho[a] += half_dt * drho[a];
  }
};

template <int D>
struct CorrectFn {
  CellGrid<D, Real> grid;
  Real dt;
  const std::uint8_t* kind;
  const Real* drho;
  const V<D>* acc;
  const V<D>*x0, *u0;
  const Real* rho0;
  V<D>*x, *u;
  Real* rho;
  FFSI_INLINE void operator()(int a) const {
    if (kind[a] != kFluid) {
      // Buffer: u (and rho) were set for the half step; the midpoint rule moves it.
      x[a] = grid.wrap(x0[a] + dt * u[a]);
      return;
    }
    const V<D> un = u0[a] + dt * acc[a];
    u[a] = un;
    rho[a] = rho0[a] + dt * drho[a];
    x[a] = grid.wrap(x0[a] + (Real(0.5) * dt) * (u0[a] + un));
  }
};

// Particle shifting, Fickian form of Xu et al. (2009) / Lind et al. (2012) scaled as in Sun et
// al.'s (2017) delta+-SPH, dr = -CFL Ma (2h)^2 grad C = -4 U dt h grad C: here
// dr = -A U dt h grad C, i.e. a shift velocity -A U h grad C, so the regularisation per unit
// time does not depend on the step (a shift of -A h^2 grad C per step, as before, doubled it per
// unit time when the step halved). grad C includes the wall term, so a uniform distribution next
// to a wall is not pulled into it and a particle closer to the wall than its lattice place is
// pushed back. The shift velocity is capped at shift_cap U. A's default and why it exceeds Sun
// et al.'s 4: docs/validation/fluid-method.md, "Shifting".
template <int D>
struct ShiftFn {
  FluidParams<D> P;
  CellGrid<D, Real> grid;
  Real dt;
  const std::uint8_t* kind;
  const V<D>* grad_c;
  V<D>* x;
  const V<D>* u;
  FFSI_INLINE void operator()(int a) const {
    if (kind[a] != kFluid) return;
    const Real step = P.u_ref * dt;
    V<D> dr = (-P.shift_A * step * P.h) * grad_c[a];
    const Real len = norm(dr), cap = P.shift_cap * step;
    if (len > cap) dr *= cap / len;
    x[a] = grid.wrap(x[a] + dr);
  }
};

// Penetration guard: a particle that ends a step closer than guard*dx to the wall patch it
// lies over (or on its far side) is put back at guard*dx on its own side, and its normal
// velocity relative to the wall, if inward, is removed. The side of a two-sided wall is the
// one the particle started the step on (x0), unless its path went round the wall's end. Counts
// activations in `hits`; `gap` gets the particle's smallest signed distance (in dx, before any
// correction) to a patch it lies over (1e30 over none) and `crossed` whether it ended the step on
// the far side of a two-sided one: the diagnostics of how close the fluid comes to a single-layer
// wall. `last_wall` gets the (cell-sorted) wall particle of the last correction, -1 for none:
// WallEventsFn counts them.
template <int D>
struct GuardFn {
  FluidParams<D> P;
  CellGrid<D, Real> grid;
  WallView<D> w;
  const std::uint8_t* kind;
  const V<D>* x0;
  V<D>*x, *u;
  int* hits;
  Real* gap;
  int* crossed;
  int* last_wall;
  FFSI_INLINE void operator()(int a) const {
    hits[a] = 0;
    gap[a] = Real(1e30);
    crossed[a] = 0;
    last_wall[a] = -1;
    if (kind[a] != kFluid) return;
    const Real dmin = P.guard * P.dx;
    // Where a corrected particle is put: never onto the wall's plane, where its side is undefined.
    const Real back = dmin > Real(0.01) * P.dx ? dmin : Real(0.01) * P.dx;
    V<D> xa = x[a], ua = u[a];
    const V<D> xa0 = x0[a];
    int count = 0, across = 0, corrected_by = -1;
    Real nearest = Real(1e30);
    for_each_neighbor(
        grid, w.cell_start, w.x, xa, P.kernel().support(), [&](int m, const V<D>& am, Real) {
          const V<D> n = w.nrm[m];
          const Real s = dot(am, n);
          // Half-width of the patch: S/2 on a line (2D), sqrt(S)/2 on a surface (3D).
          const Real half = D == 2 ? Real(0.5) * w.area[m] : Real(0.5) * sqrt(w.area[m]);
          const V<D> tang = am - s * n;
          if (norm2(tang) > half * half * Real(1.0001)) return;
          Real side = Real(1);
          if (w.flags[m] & kTwoSided) {
            side = dot(grid.separation(xa0, w.x[m]), n) >= Real(0) ? Real(1) : Real(-1);
            // On the other side now, but the step's path passed the wall's plane beyond the
            // wall's end: the particle went round the end, not through the wall, and its side
            // is the one it is on (put back across, it would be moved through the wall).
            if (side * s < Real(0) && !crosses_thin_wall(w, grid, m, xa0, grid.separation(xa0, xa)))
              side = -side;
          }
          nearest = side * s < nearest ? side * s : nearest;
          if (side * s < Real(0) && (w.flags[m] & kTwoSided)) across = 1;
          if (side * s >= dmin) return;
          xa += (side * back - s) * n;
          const Real un = side * dot(ua - w.u[m], n);
          if (un < Real(0)) ua -= (side * un) * n;
          ++count;
          corrected_by = m;
        });
    if (count) {
      x[a] = grid.wrap(xa);
      u[a] = ua;
    }
    hits[a] = count;
    gap[a] = nearest < Real(1e29) ? nearest / P.dx : nearest;
    crossed[a] = across;
    last_wall[a] = corrected_by;
  }
};

// Where along the walls the guard acts: per wall particle m (cell-sorted; `order` maps it to
// the set's own order), the fluid particles the guard corrected last at m in the committed
// step, and of those the ones that had crossed a two-sided wall, added to per-particle totals
// in the original order. A corrected particle lies within guard*dx of m's patch, well inside
// the kernel support the neighbour search spans.
template <int D>
struct WallEventsFn {
  FluidParams<D> P;
  CellGrid<D, Real> grid;
  FluidView<D> f;
  WallView<D> w;
  const std::uint32_t* order;
  const int* last_wall;
  const int* crossed;
  long long* hits_total;
  long long* crossings_total;
  FFSI_INLINE void operator()(int m) const {
    long long hits = 0, crossings = 0;
    for_each_neighbor(grid, f.cell_start, f.x, w.x[m], P.kernel().support(),
                      [&](int a, const V<D>&, Real) {
                        if (last_wall[a] != m) return;
                        ++hits;
                        crossings += crossed[a];
                      });
    hits_total[order[m]] += hits;
    crossings_total[order[m]] += crossings;
  }
};

// Index of a particle whose state is not finite or whose density left the sane range.
template <int D>
struct BadStateFn {
  FluidParams<D> P;
  const V<D>* x;
  const V<D>* u;
  const Real* rho;
  FFSI_INLINE int operator()(int a) const {
    const Real r = rho[a] / P.rho0;
    bool bad = !(r >= P.rho_lo && r <= P.rho_hi);
    for (int i = 0; i < D; ++i)
      bad = bad || !(x[a][i] == x[a][i]) || !(u[a][i] - u[a][i] == Real(0));
    return bad ? a : -1;
  }
};

}  // namespace ffsi::fluid
