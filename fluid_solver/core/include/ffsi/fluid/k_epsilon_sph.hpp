// The k-epsilon closure's neighbour pre-pass and per-particle update (paper Eqs. 9-12). Only
// the turbulent path runs these; the laminar path is RatesFn<D, false> and nothing else.
//
// One stage with the model: KEpsPrepassFn (velocity gradient with the Eq. 5 wall term, nu_t,
// p_t, production, wall function) -> RatesFn<D, true> (momentum with Eq. 9, diffusion of k and
// eps) -> KEpsUpdateFn (sources, implicit in the sinks) beside PredictFn / CorrectFn.
#pragma once

#include "ffsi/fluid/update.hpp"

namespace ffsi::fluid {

template <int D>
struct KEpsPrepassFn {
  FluidParams<D> P;
  CellGrid<D, Real> grid;
  FluidView<D> f;
  WallView<D> w;
  bool has_thin;
  const Real* k;
  const Real* eps;
  Grad<D>* grad_u;
  Real* nut;
  Real* pt;
  Real* prod;
  Real* nu_w;
  Real* wf_k;  // wall-function k, eps of a first-layer particle in the log layer; -1: none
  Real* wf_eps;

  FFSI_INLINE void operator()(int a) const {
    const auto K = P.kernel();
    const auto& c = P.ke.c;
    const V<D> xa = f.x[a], ua = f.u[a];
    const int thin_a = has_thin ? f.near_thin[a] : -1;
    Real G[D][D] = {};
    Real shep = 0;
    // grad u_a = sum_b (u_b - u_a) (x) grad_a W V_b - sum_m (u_m - u_a) (x) n_m W S_m, divided
    // by the kernel mass near a wall: Eq. 5 as in RatesFn's divergence (same pair skipping).
    for_each_neighbor(
        grid, f.cell_start, f.x, xa, K.support(), [&](int b, const V<D>& dx, Real r2) {
          const Real vb = f.vol[b];
          const auto kk = gauss(K, r2);
          shep += kk.w * vb;
          if (b == a) return;
          if (has_thin && pair_crosses_thin_wall(w, grid, thin_a, f.near_thin[b], xa, dx)) return;
          const V<D> du = f.u[b] - ua, gw = (kk.gf * vb) * dx;
          for (int i = 0; i < D; ++i)
            for (int j = 0; j < D; ++j) G[i][j] += du[i] * gw[j];
        });
    bool near_wall = false;
    int nearest = -1;
    Real best_r2 = Real(1e30);
    for_each_neighbor(grid, w.cell_start, w.x, xa, K.support(),
                      [&](int m, const V<D>& am, Real r2) {
                        near_wall = true;
                        const V<D> n = side_normal(w, m, am);
                        const Real wm = gauss(K, r2).w;
                        shep -= wall_quad(P, wm, am, n, w.area[m]).dnw;
                        const V<D> du = w.u[m] - ua;
                        for (int i = 0; i < D; ++i)
                          for (int j = 0; j < D; ++j) G[i][j] -= wm * w.area[m] * du[i] * n[j];
                        if ((w.flags[m] & kNoSlip) && r2 < best_r2) best_r2 = r2, nearest = m;
                      });
    if (near_wall)
      for (int i = 0; i < D; ++i)
        for (int j = 0; j < D; ++j) G[i][j] /= shep;
    const Real ka = k[a] > c.k_floor ? k[a] : Real(0);
    Real nw = P.nu, fk = Real(-1), fe = Real(-1);
    if (P.ke.wall_functions && nearest >= 0 && P.nu > Real(0)) {
      const V<D> am = grid.separation(xa, w.x[nearest]);
      const V<D> n = side_normal(w, nearest, am);
      Real d = dot(am, n);
      const Real dmin = Real(0.25) * P.dx;  // as the no-slip wall term
      d = d > dmin ? d : dmin;
      const V<D> rel = ua - w.u[nearest];
      const Real speed = norm(rel - dot(rel, n) * n);
      const auto wf = wall_friction_velocity(c, speed, d, P.nu);
      if (c.wall_gradient && wf.log_layer) {
        // Wall-function zone: the Eq. 5 wall term sees the no-slip value u_m = 0 across the
        // unresolved log-law slip, so du_t/dn is overestimated by ~1.6x in the first two
        // layers (measured); replace that one component by the log law's u_tau / (kappa y).
        const V<D> tv = (Real(1) / speed) * (rel - dot(rel, n) * n);
        Real gtn = 0;
        for (int i = 0; i < D; ++i)
          for (int j = 0; j < D; ++j) gtn += tv[i] * G[i][j] * n[j];
        const Real dlt = wf.u_tau / (c.kappa * d) - gtn;
        for (int i = 0; i < D; ++i)
          for (int j = 0; j < D; ++j) G[i][j] += dlt * tv[i] * n[j];
      }
      // y+ switch: the log law only above y+ = 11.2; below it the laminar wall shear stays.
      if (wf.log_layer) {
        if (!c.wall_shear_first_layer || d < P.dx) nw = wf.u_tau * wf.u_tau * d / speed;
        if (d < P.dx) {  // first particle layer: local equilibrium values
          const auto eq = wall_equilibrium(c, wf.u_tau, d);
          fk = eq.k, fe = eq.eps;
        }
      }
    }
    Grad<D> g;
    Real div = 0;
    for (int i = 0; i < D; ++i) {
      div += G[i][i];
      for (int j = 0; j < D; ++j) g.g[i][j] = G[i][j];
    }
    grad_u[a] = g;
    // Below the floors there is no turbulence: nu_t = 0 and p_t = 0 exactly, so a case with
    // k0 = 0 reproduces the laminar result (poiseuille_laminar_guard).
    const Real nt = eddy_viscosity(c, ka, eps[a]);
    nut[a] = nt;
    pt[a] = Real(2) / Real(3) * (ka + nt * div);
    prod[a] = limited_production<D>(c, nt, G, eps[a]);
    nu_w[a] = nw;
    wf_k[a] = fk;
    wf_eps[a] = fe;
  }
};

// Production from the Shepard-smoothed velocity gradient (second pass after KEpsPrepassFn):
//   <grad u>_a = sum_b grad u_b W_ab V_b / sum_b W_ab V_b   (fluid neighbours, self included)
// The particle-scale noise of the SPH gradient is uncorrelated between neighbours and averages
// out, the mean shear (smooth on the scale h) survives.
template <int D>
struct KEpsSmoothProdFn {
  FluidParams<D> P;
  CellGrid<D, Real> grid;
  FluidView<D> f;
  WallView<D> w;
  bool has_thin;
  const Real* eps;
  const Grad<D>* grad_u;
  const Real* nut;
  const Real* nu_w;
  Real* prod;
  FFSI_INLINE void operator()(int a) const {
    const auto K = P.kernel();
    const auto& c = P.ke.c;
    // In the log-law wall zone (nu_w != nu: KEpsPrepassFn found a no-slip wall within the
    // support and the particle above y+ = 11.2) the prepass's production already uses the log
    // law's du_t/dn = u_tau/(kappa y) at the particle's own distance: averaging it with the
    // neighbours' 1/y values (convex in y) would overstate it next to the wall.
    if (c.log_zone_own_gradient && c.wall_gradient && nu_w[a] != P.nu) return;
    const V<D> xa = f.x[a];
    const int thin_a = has_thin ? f.near_thin[a] : -1;
    Real G[D][D] = {};
    Real shep = 0;
    for_each_neighbor(
        grid, f.cell_start, f.x, xa, K.support(), [&](int b, const V<D>& dx, Real r2) {
          if (b != a && has_thin && pair_crosses_thin_wall(w, grid, thin_a, f.near_thin[b], xa, dx))
            return;
          const Real wv = gauss(K, r2).w * f.vol[b];
          shep += wv;
          for (int i = 0; i < D; ++i)
            for (int j = 0; j < D; ++j) G[i][j] += wv * grad_u[b].g[i][j];
        });
    for (int i = 0; i < D; ++i)
      for (int j = 0; j < D; ++j) G[i][j] /= shep;
    prod[a] = limited_production<D>(c, nut[a], G, eps[a]);
  }
};

// Sources of Eqs. 11-12 with the diffusion rates of the last RatesFn, predictor (half step from
// the state at t^n, which it saves) or corrector (full step from the saved state, rates at the
// half step). k_epsilon_source_step takes the sinks implicitly, so they cannot make k or eps
// negative; `floored` counts the (diffusion-driven) steps that still hit the floor.
template <int D>
struct KEpsUpdateFn {
  KEpsilonParams<Real> kp;
  Real dt;
  bool predictor;
  const std::uint8_t* kind;
  const Real* prod;
  const Real* dk;
  const Real* deps;
  const Real* wf_k;
  const Real* wf_eps;
  Real* k0;
  Real* eps0;
  Real* k;
  Real* eps;
  int* floored;
  FFSI_INLINE void operator()(int a) const {
    if (predictor) k0[a] = k[a], eps0[a] = eps[a];
    KEpsilonState<Real> s{k0[a], eps0[a]};
    const bool was_turbulent = s.k > kp.c.k_floor && s.eps > kp.c.eps_floor;
    const bool hit =
        k_epsilon_source_step(kp.c, predictor ? Real(0.5) * dt : dt, prod[a], dk[a], deps[a], s);
    if (wf_k[a] >= Real(0)) s.k = wf_k[a], s.eps = wf_eps[a];
    if (kind[a] != kFluid) s.k = kp.k_in, s.eps = kp.eps_in;
    k[a] = s.k;
    eps[a] = s.eps;
    floored[a] = hit && was_turbulent && wf_k[a] < Real(0) ? 1 : 0;
  }
};

// Index of a particle whose k or eps is not finite, or -1.
struct KEpsBadFn {
  const Real* k;
  const Real* eps;
  FFSI_INLINE int operator()(int a) const {
    return (k[a] - k[a] == Real(0) && eps[a] - eps[a] == Real(0)) ? -1 : a;
  }
};

}  // namespace ffsi::fluid
