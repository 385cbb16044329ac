// Implementation of ShellModel<Dim>; included from shell_model.hpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "ffsi/core/kernels.hpp"

namespace ffsi::shell {

template <int Dim>
ShellModel<Dim>::ShellModel(ShellSetup<Dim> setup) : s_(std::move(setup)) {
  const int n = static_cast<int>(s_.position.size());
  auto bad = [](const std::string& what) { throw std::invalid_argument("shell: " + what); };
  if (n == 0) bad("no particles");
  if (!(s_.thickness > 0)) bad("thickness must be > 0 (got " + std::to_string(s_.thickness) + ")");
  if (!(s_.density > 0)) bad("density must be > 0 (got " + std::to_string(s_.density) + ")");
  if (!(s_.material.E > 0))
    bad("Young's modulus must be > 0 (got " + std::to_string(s_.material.E) + ")");
  if (!(s_.spacing > 0)) bad("particle spacing must be > 0");
  if (s_.normal.size() != s_.position.size() || s_.area.size() != s_.position.size() ||
      s_.constraint.size() != s_.position.size() ||
      (!s_.pinned_rotation_free.empty() && s_.pinned_rotation_free.size() != s_.position.size()))
    bad("position, normal, area, constraint and pinned-rotation arrays differ in length");
  if (s_.damping_time > 0 && std::none_of(s_.constraint.begin(), s_.constraint.end(),
                                          [](Constraint c) { return c != Constraint::kFree; }))
    bad("a damped static solve needs a supported structure (no particle is clamped, pinned "
        "or prescribed: the equilibrium is not unique)");
  h_ = s_.smoothing_ratio * s_.spacing;
  X0_ = s_.position;
  if (!s_.share.empty() && static_cast<int>(s_.share.size()) != n)
    bad("share array differs in length from the particles");
  carries_ = s_.share.empty() ? std::vector<double>(n, 1.0) : s_.share;
  for (const auto& g : s_.mirror) {
    if (g.ghost < 0 || g.ghost >= n || s_.constraint[g.ghost] == Constraint::kFree)
      bad("mirror ghost " + std::to_string(g.ghost) + " is not a supported particle");
    carries_[g.ghost] = 0;
  }
  for (const auto& g : s_.mirror)  // images are taken in one pass: of structure particles only
    if (g.source < 0 || g.source >= n ||
        std::any_of(s_.mirror.begin(), s_.mirror.end(),
                    [&](const auto& o) { return o.ghost == g.source; }))
      bad("mirror ghost " + std::to_string(g.ghost) + " has no structure particle as source");
  for (const auto& g : s_.extrapolation) {
    if (g.ghost < 0 || g.ghost >= n || s_.constraint[g.ghost] == Constraint::kFree)
      bad("extrapolated ghost " + std::to_string(g.ghost) + " is not a supported particle");
    carries_[g.ghost] = 0;
  }
  Q0_.resize(n);
  for (int i = 0; i < n; ++i) Q0_[i] = frame_from_normal<Dim>(s_.normal[i]);
  build_neighbors();

  // Stable step: the fastest of the axial/bending waves at the particle scale and the
  // transverse-shear rotation mode omega_s^2 = 12 kappa G / (rho d^2 s_I) of the director.
  const double c = std::sqrt(s_.material.in_plane_modulus(Dim) / s_.density);
  const double w_t = 2.0 * c / s_.spacing;
  const double w_s2 = 12.0 * s_.material.kappa * s_.material.G() /
                      (s_.density * s_.thickness * s_.thickness * s_.rotational_inertia_scale);
  // The hourglass penalties are springs of their own on the particle-scale zig-zags of the
  // position and of the director, which the SPH gradients do not see: with
  // C = max_i sum_j W_ij V_j / r0_ij^2, a zig-zag of amplitude e stretches every odd pair by
  // 2e, so the penalties give omega_x^2 = 2 k_x C / (rho d) and omega_n^2 = 2 k_n C / I,
  // I = rho d^3 / 12. For a thin structure resolved finely (d ~ dx) omega_n outruns the shear
  // mode: at the filament's L/dx = 106.7 (d = 0.01 L) it is 7.9e3 rad/s against 2.1e3, and
  // a step set by the other two waves alone let the director's zig-zag grow.
  double csum = 0;
  for (int i = 0; i < n; ++i) {
    double c = 0;
    for (const Neighbor& q : nbr_[i]) c += q.W * s_.area[q.j] / (q.r0 * q.r0);
    csum = std::max(csum, c);
  }
  const auto [k_x, k_n] = hourglass_stiffness();
  const double inertia =
      s_.density * std::pow(s_.thickness, 3) / 12.0 * s_.rotational_inertia_scale;
  const double w_x2 = 2.0 * k_x * csum / (s_.density * s_.thickness);
  const double w_n2 = 2.0 * k_n * csum / inertia;
  dt_stable_ = s_.cfl * 2.0 / std::sqrt(w_t * w_t + w_s2 + w_x2 + w_n2);

  f_ext_.assign(n, Vec::Zero());
  for (State* st : {&work_}) {
    st->time = 0;
    st->x = X0_;
    st->v.assign(n, Vec::Zero());
    st->a.assign(n, Vec::Zero());
    st->rot.assign(n, VecR::Zero());
    st->omega.assign(n, VecR::Zero());
    st->alpha.assign(n, VecR::Zero());
  }
  refresh();
  committed_ = work_;
}

template <int Dim>
void ShellModel<Dim>::build_neighbors() {
  const int n = size();
  const WendlandC2Kernel<Dim - 1, double> kernel(h_);
  const double rc = kernel.support();
  nbr_.assign(n, {});
  BQ_.resize(n);
  // Uniform cell hash of the reference configuration (built once: total Lagrangian).
  Vec lo = X0_[0];
  for (const Vec& p : X0_) lo = lo.cwiseMin(p);
  auto cell = [&](const Vec& p, int k) {
    return static_cast<long>(std::floor((p(k) - lo(k)) / rc));
  };
  auto key = [](long cx, long cy, long cz) {
    return (cx * 73856093L) ^ (cy * 19349663L) ^ (cz * 83492791L);
  };
  std::unordered_multimap<long, int> grid;
  for (int i = 0; i < n; ++i)
    grid.emplace(key(cell(X0_[i], 0), cell(X0_[i], 1), Dim == 3 ? cell(X0_[i], Dim - 1) : 0), i);
  for (int i = 0; i < n; ++i) {
    const long cx = cell(X0_[i], 0), cy = cell(X0_[i], 1),
               cz = Dim == 3 ? cell(X0_[i], Dim - 1) : 0;
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = (Dim == 3 ? -1 : 0); dz <= (Dim == 3 ? 1 : 0); ++dz) {
          auto range = grid.equal_range(key(cx + dx, cy + dy, cz + dz));
          for (auto it = range.first; it != range.second; ++it) {
            const int j = it->second;
            if (j == i) continue;
            const Vec xij = X0_[i] - X0_[j];
            const double r = xij.norm();
            if (r >= rc) continue;
            if (std::any_of(nbr_[i].begin(), nbr_[i].end(),
                            [&](const Neighbor& q) { return q.j == j; }))
              continue;  // hash collision visited the same cell twice
            nbr_[i].push_back({j, kernel.grad_factor(r) * xij, Vec::Zero(), kernel.value(r), r});
          }
        }
    if (nbr_[i].empty()) {
      std::ostringstream m;
      m << "shell: particle " << i << " at (" << X0_[i].transpose()
        << ") has no neighbour within 2h = " << rc
        << " m (spacing or smoothing_ratio too small for this geometry)";
      throw std::invalid_argument(m.str());
    }
    // Correction matrix in the tangent plane of i's initial local frame: B^-1 =
    // sum_j (X_j - X_i)_t (gradW)_t^T V_j, so that corrected gradients of linear fields are exact.
    Mat A = Mat::Zero();
    for (const Neighbor& q : nbr_[i]) {
      Vec dx = Q0_[i] * (X0_[q.j] - X0_[i]), g = Q0_[i] * q.gradW;
      dx(Dim - 1) = 0;
      g(Dim - 1) = 0;
      A += dx * g.transpose() * s_.area[q.j];
    }
    A(Dim - 1, Dim - 1) = 1;
    Eigen::FullPivLU<Mat> lu(A);
    if (!lu.isInvertible() || std::abs(A.determinant()) < 1e-8) {
      std::ostringstream m;
      m << "shell: particle " << i << " at (" << X0_[i].transpose()
        << ") has a singular kernel-gradient correction matrix (neighbours on a line?)";
      throw std::invalid_argument(m.str());
    }
    Mat B = lu.inverse();
    B.row(Dim - 1).setZero();
    B.col(Dim - 1).setZero();
    BQ_[i] = B * Q0_[i];
    for (Neighbor& q : nbr_[i]) q.Bgrad = BQ_[i] * q.gradW;
  }
}

template <int Dim>
typename ShellModel<Dim>::Vec ShellModel<Dim>::normal_of(int i, const VecR& rot) const {
  Vec nl;  // in the initial local frame
  if constexpr (Dim == 2) {
    nl << -std::sin(rot(0)), std::cos(rot(0));
  } else {
    const double th = rot(0), ph = rot(1);
    nl << std::sin(ph), -std::sin(th) * std::cos(ph), std::cos(th) * std::cos(ph);
  }
  return Q0_[i].transpose() * nl;
}

template <int Dim>
template <class F>
typename ShellModel<Dim>::Vec ShellModel<Dim>::local_gradient(int i, F&& field) const {
  Vec g = Vec::Zero();
  for (const Neighbor& q : nbr_[i]) g += (field(q.j) - field(i)) * q.Bgrad * s_.area[q.j];
  return g;
}

template <int Dim>
void ShellModel<Dim>::compute_rates(State& s) {
  const int n = size();
  // Supported (and extrapolated ghost) particles first take their imposed values, so a state
  // edited from outside (initial conditions) is consistent before its rates are computed.
  apply_constraints(s);
  std::vector<Vec> nrm(n);
  for (int i = 0; i < n; ++i) nrm[i] = normal_of(i, s.rot[i]);
  compute_deformation_gradients(s, nrm);
  // Hourglass control as a penalty energy (so the force is its exact negative gradient and
  // the scheme stays conservative):
  //   E_hg = sum_i sum_{j in N(i)} 1/4 k V_i V_j W_ij / r_ij^2 |jx_ij|^2  (+ the same in n),
  //   jx_ij = (x_i - x_j) - 1/2 (F_i + F_j) (X_i - X_j),
  // the part of x_i - x_j that the average of the two particles' linear predictions does not
  // explain (zero for any linear field, so it leaves smooth deformations alone and acts on
  // particle-scale zig-zags). jx depends on x directly and through F_i, F_j; the second
  // dependence is folded into the stress resultants (N_hg = dE_hg/dF_m / V_i, likewise M_hg)
  // so it reaches the particles along the same path as the elastic stress. Dropping it (the
  // direct term alone) gives a non-symmetric stiffness and a drifting energy.
  //
  // The legacy PAIRWISE form (the default until the static cases are re-tuned, see
  // docs/validation.md) applies the direct term only, with the director penalty G/rho per
  // unit area: no energy, non-symmetric stiffness.
  //
  // VARIATIONAL: k_x = f G d (a stiffness per area), the director jump weighted like a position
  // jump at the kernel scale h (k_n = k_x h^2). PAIRWISE keeps its historical coefficients
  // (f G / rho for both, numerically, whatever the units) so the tuned cases do not move.
  const auto [k_x, k_n] = hourglass_stiffness();
  compute_stress_resultants(s, nrm, k_x, k_n);
  const double d = s_.thickness;
  const double inertia = s_.density * d * d * d / 12.0 * s_.rotational_inertia_scale;
  // Internal accelerations and generalized rotational accelerations (before the rotation
  // metric) of every particle.
  std::vector<Vec> acc_int(n);
  std::vector<VecR> gen(n);
  compute_internal_accelerations(s, nrm, k_x, k_n, inertia, acc_int, gen);
  if constexpr (Dim == 3) add_point_load_director_forces(s, nrm, inertia, gen);
  set_accelerations(s, nrm, acc_int, gen);
  add_point_loads(s, inertia);
  apply_constraints(s);
}

template <int Dim>
void ShellModel<Dim>::compute_deformation_gradients(const State& s, const std::vector<Vec>& nrm) {
  const int n = size();
  Fm_.resize(n), Fn_.resize(n);
#pragma omp parallel for schedule(static) if (n > 4000)
  for (int i = 0; i < n; ++i) {
    Mat Fm = Mat::Zero(), Fn = Mat::Zero();
    for (const Neighbor& q : nbr_[i]) {
      Fm += (s.x[q.j] - s.x[i]) * q.Bgrad.transpose() * s_.area[q.j];
      Fn += (nrm[q.j] - nrm[i]) * q.Bgrad.transpose() * s_.area[q.j];
    }
    Fm.col(Dim - 1) = nrm[i];
    Fm_[i] = Fm, Fn_[i] = Fn;
  }
}

template <int Dim>
void ShellModel<Dim>::compute_stress_resultants(const State& s, const std::vector<Vec>& nrm,
                                                double k_x, double k_n) {
  const int n = size();
  NB_.resize(n), MB_.resize(n), Nz_.resize(n);
  energy_density_.resize(n), max_stress_.resize(n);
  const double d = s_.thickness;
  // Only the VARIATIONAL form folds the hourglass energy's dependence through F_i, F_j into the
  // resultants (see compute_rates).
  const bool variational = s_.hourglass_variational;
  hg_energy_.assign(n, 0.0);
#pragma omp parallel for schedule(static) if (n > 4000)
  for (int i = 0; i < n; ++i) {
    Resultants<Dim> r = stress_resultants<Dim>(Fm_[i], Fn_[i], d, s_.material);
    energy_density_[i] = r.energy_density;
    max_stress_[i] = r.max_stress;
    if (k_x > 0 && variational) {
      const Mat Fi = Fm_[i] * Q0_[i], Fni = Fn_[i] * Q0_[i];
      Mat Nh = Mat::Zero(), Mh = Mat::Zero();
      double e = 0;
      for (const Neighbor& q : nbr_[i]) {
        const int j = q.j;
        const Vec X = X0_[i] - X0_[j];
        const Vec jx = (s.x[i] - s.x[j]) - 0.5 * (Fi + Fm_[j] * Q0_[j]) * X;
        const Vec jn = (nrm[i] - nrm[j]) - 0.5 * (Fni + Fn_[j] * Q0_[j]) * X;
        const double c = q.W * s_.area[j] / (q.r0 * q.r0);
        const Vec XL = Q0_[i] * X;  // X in i's initial local frame (F_m's column space)
        Nh -= 0.5 * k_x * c * jx * XL.transpose();
        Mh -= 0.5 * k_n * c * jn * XL.transpose();
        e += 0.25 * c * (k_x * jx.squaredNorm() + k_n * jn.squaredNorm());
      }
      r.N += Nh;
      r.M += Mh;
      hg_energy_[i] = e;  // per unit area of i
    }
    NB_[i] = r.N * BQ_[i];
    MB_[i] = r.M * BQ_[i];
    Nz_[i] = r.N.col(Dim - 1);
  }
}

template <int Dim>
void ShellModel<Dim>::compute_internal_accelerations(const State& s, const std::vector<Vec>& nrm,
                                                     double k_x, double k_n, double inertia,
                                                     std::vector<Vec>& acc_int,
                                                     std::vector<VecR>& gen) const {
  const int n = size();
  const double d = s_.thickness, rho = s_.density;
#pragma omp parallel for schedule(static) if (n > 4000)
  for (int i = 0; i < n; ++i) {
    Vec acc = Vec::Zero(), nacc = Vec::Zero();
    const Mat Fi = Fm_[i] * Q0_[i], Fni = Fn_[i] * Q0_[i];
    for (const Neighbor& q : nbr_[i]) {
      const int j = q.j;
      const double Vj = s_.area[j];
      acc += (NB_[i] + NB_[j]) * q.gradW * Vj;
      nacc += (MB_[i] + MB_[j]) * q.gradW * Vj;
      if (k_x > 0) {
        // Direct part of -dE_hg/dx_i and -dE_hg/dn_i (per unit area of i).
        const Vec X = X0_[i] - X0_[j];
        const Vec jx = (s.x[i] - s.x[j]) - 0.5 * (Fi + Fm_[j] * Q0_[j]) * X;
        const Vec jn = (nrm[i] - nrm[j]) - 0.5 * (Fni + Fn_[j] * Q0_[j]) * X;
        const double c = q.W * Vj / (q.r0 * q.r0);
        acc -= k_x * c * jx;
        nacc -= k_n * c * jn;
      }
    }
    acc_int[i] = acc / (rho * d);
    nacc = (nacc - Nz_[i]) / inertia;
    // Project the director equation onto the rotation angles (n stays a unit vector).
    if constexpr (Dim == 2) {
      const Vec t(-nrm[i](1), nrm[i](0));  // dn/dtheta
      gen[i](0) = nacc.dot(t);
    } else {
      const double th = s.rot[i](0), ph = s.rot[i](1), cp = std::cos(ph), sp = std::sin(ph);
      const Vec n_th = Q0_[i].transpose() * Vec(0, -std::cos(th) * cp, -std::sin(th) * cp);
      const Vec n_ph = Q0_[i].transpose() * Vec(cp, std::sin(th) * sp, -std::cos(th) * sp);
      gen[i] << nacc.dot(n_th), nacc.dot(n_ph);
    }
  }
}

template <int Dim>
void ShellModel<Dim>::add_point_load_director_forces(const State& s, const std::vector<Vec>& nrm,
                                                     double inertia, std::vector<VecR>& gen) const {
  // Point loads' offset moments M = arm x F (arm deformed with the particle, F_m Q0 offset).
  // Their virtual work M . (n x dn) = (M x n) . dn makes M x n a force on the director;
  // the drilling part (M along n) has no degree of freedom to act on and is dropped.
  for (size_t k = 0; k < pl_index_.size(); ++k) {
    const int i = pl_index_[k];
    const Vec arm = Fm_[i] * Q0_[i] * pl_offset_[k];
    const Vec fn = arm.cross(pl_force_[k]).cross(nrm[i]) / (inertia * s_.area[i]);
    const double th = s.rot[i](0), ph = s.rot[i](1), cp = std::cos(ph), sp = std::sin(ph);
    const Vec n_th = Q0_[i].transpose() * Vec(0, -std::cos(th) * cp, -std::sin(th) * cp);
    const Vec n_ph = Q0_[i].transpose() * Vec(cp, std::sin(th) * sp, -std::cos(th) * sp);
    gen[i] += VecR(fn.dot(n_th), fn.dot(n_ph));
  }
}

template <int Dim>
void ShellModel<Dim>::set_accelerations(State& s, const std::vector<Vec>& nrm,
                                        const std::vector<Vec>& acc_int,
                                        const std::vector<VecR>& gen) const {
  const double d = s_.thickness, rho = s_.density;
  for (int i = 0; i < size(); ++i) {
    Vec acc = acc_int[i] + f_ext_[i] / (rho * d) + s_.gravity;
    if (pressure_ != 0) acc -= pressure_ * nrm[i] / (rho * d);
    if (s_.damping_time > 0) acc -= s.v[i] / s_.damping_time;
    s.a[i] = acc;
    VecR al;
    if constexpr (Dim == 2) {
      al = gen[i];
    } else {
      const double ph = s.rot[i](1), cp = std::cos(ph), sp = std::sin(ph);
      const double wt = s.omega[i](0), wp = s.omega[i](1);
      // Lagrange equations of T = I/2 (cos^2(phi) theta'^2 + phi'^2).
      al(0) = (gen[i](0) + 2 * sp * cp * wt * wp) / std::max(cp * cp, 1e-12);
      al(1) = gen[i](1) - sp * cp * wt * wt;
    }
    if (s_.damping_time > 0) al -= s.omega[i] / s_.damping_time;
    s.alpha[i] = al;
  }
}

template <int Dim>
void ShellModel<Dim>::add_point_loads(State& s, double inertia) const {
  const double d = s_.thickness, rho = s_.density;
  for (size_t k = 0; k < pl_index_.size(); ++k) {
    const int i = pl_index_[k];
    const double m = rho * d * s_.area[i];
    s.a[i] += pl_force_[k] / m;
    if constexpr (Dim == 2) {
      // The load acts at X_i + offset; move it to the particle with the moment of the
      // offset as currently deformed (F_m Q0 offset).
      const Vec arm = Fm_[i] * Q0_[i] * pl_offset_[k];
      const double moment = arm(0) * pl_force_[k](1) - arm(1) * pl_force_[k](0);
      s.alpha[i](0) += moment / (inertia * s_.area[i]);
    }
  }
}

template <int Dim>
typename ShellModel<Dim>::Vec ShellModel<Dim>::support_velocity(double t) const {
  if (s_.prescribed_velocity) return s_.prescribed_velocity(t);
  if (!s_.prescribed_displacement) return Vec::Zero();
  const double e = 1e-6 * std::max(dt_stable_, 1e-12);
  return (s_.prescribed_displacement(t + e) - s_.prescribed_displacement(t - e)) / (2 * e);
}

template <int Dim>
void ShellModel<Dim>::apply_constraints(State& s) const {
  for (int i = 0; i < size(); ++i) {
    const Constraint c = s_.constraint[i];
    if (c == Constraint::kFree) continue;
    if (c == Constraint::kPrescribed) {
      s.x[i] = X0_[i] + s_.prescribed_displacement(s.time);
      s.v[i] = support_velocity(s.time);
      s.a[i].setZero();  // not used: position is reset every step
    } else {
      s.x[i] = X0_[i];
      s.v[i].setZero();
      s.a[i].setZero();
    }
    if (c != Constraint::kPinned) {
      s.rot[i].setZero();
      s.omega[i].setZero();
      s.alpha[i].setZero();
    } else if (!s_.pinned_rotation_free.empty()) {
      const VecR& f = s_.pinned_rotation_free[i];
      s.rot[i] = s.rot[i].cwiseProduct(f);
      s.omega[i] = s.omega[i].cwiseProduct(f);
      s.alpha[i] = s.alpha[i].cwiseProduct(f);
    }
  }
  if (s_.extrapolation.empty() && s_.mirror.empty()) return;
  const Vec up = s_.prescribed_displacement ? s_.prescribed_displacement(s.time) : Vec::Zero();
  const Vec vp = support_velocity(s.time);
  for (const auto& g : s_.mirror) {
    const int i = g.ghost, k = g.source;
    const bool moving = s_.constraint[i] == Constraint::kPrescribed;
    const Vec u0 = moving ? up : Vec::Zero(), v0 = moving ? vp : Vec::Zero();
    s.x[i] = X0_[i] + u0 + g.S * (s.x[k] - X0_[k] - u0);
    s.v[i] = v0 + g.S * (s.v[k] - v0);
    s.a[i] = g.S * s.a[k];
    s.rot[i] = g.rot_sign.cwiseProduct(s.rot[k]);
    s.omega[i] = g.rot_sign.cwiseProduct(s.omega[k]);
    s.alpha[i] = g.rot_sign.cwiseProduct(s.alpha[k]);
  }
  for (const auto& g : s_.extrapolation) {
    const int i = g.ghost;
    const bool moving = s_.constraint[i] == Constraint::kPrescribed;
    const Vec u0 = moving ? up : Vec::Zero(), v0 = moving ? vp : Vec::Zero();
    Vec u = u0, v = v0;
    VecR r = VecR::Zero(), w = VecR::Zero();
    for (const auto& [k, wk] : g.source) {
      u += wk * (s.x[k] - X0_[k] - u0);
      v += wk * (s.v[k] - v0);
      r += wk * s.rot[k];
      w += wk * s.omega[k];
    }
    s.x[i] = X0_[i] + u;
    s.v[i] = v;
    s.rot[i] = r;
    s.omega[i] = w;
  }
}

template <int Dim>
void ShellModel<Dim>::refresh() {
  compute_rates(work_);
}

template <int Dim>
void ShellModel<Dim>::advance(double tau) {
  if (!(tau >= 0)) throw std::invalid_argument("shell: advance(tau) needs tau >= 0");
  work_ = committed_;
  compute_rates(work_);  // the load may have changed since the committed state was computed
  const int steps = std::max(1, static_cast<int>(std::ceil(tau / dt_stable_ - 1e-9)));
  const double dt = tau / steps;
  if (tau == 0) return;
  State& s = work_;
  const int n = size();
  for (int k = 0; k < steps; ++k) {
    // Velocity Verlet (kick-drift-kick): symplectic, second order, one force evaluation.
    for (int i = 0; i < n; ++i) {
      s.v[i] += 0.5 * dt * s.a[i];
      s.omega[i] += 0.5 * dt * s.alpha[i];
      s.x[i] += dt * s.v[i];
      s.rot[i] += dt * s.omega[i];
    }
    // The last sub-step lands exactly on the target: summed sub-steps drift by ulps, and a
    // restart checks the shell's committed time against the coupler's to the bit.
    s.time = k + 1 == steps ? committed_.time + tau : s.time + dt;
    compute_rates(s);
    for (int i = 0; i < n; ++i) {
      s.v[i] += 0.5 * dt * s.a[i];
      s.omega[i] += 0.5 * dt * s.alpha[i];
    }
    apply_constraints(s);
  }
}

template <int Dim>
std::pair<double, double> ShellModel<Dim>::hourglass_stiffness() const {
  const double hg_legacy = s_.hourglass_factor * s_.material.G() / s_.density;
  const double k_x =
      s_.hourglass_variational ? s_.hourglass_factor * s_.material.G() * s_.thickness : hg_legacy;
  const double k_n = s_.hourglass_variational ? k_x * h_ * h_ : hg_legacy;
  return {k_x, k_n};
}

template <int Dim>
InterfaceState<Dim> ShellModel<Dim>::interface_state() const {
  InterfaceState<Dim> out;
  out.position = work_.x;
  out.velocity = work_.v;
  out.area = s_.area;
  out.normal.resize(size());
  for (int i = 0; i < size(); ++i) out.normal[i] = normal(i);
  return out;
}

template <int Dim>
void ShellModel<Dim>::set_external_load(const std::vector<Vec>& f) {
  if (static_cast<int>(f.size()) != size())
    throw std::invalid_argument("shell: external load has " + std::to_string(f.size()) +
                                " entries, the shell has " + std::to_string(size()) + " particles");
  f_ext_ = f;
}

template <int Dim>
void ShellModel<Dim>::set_point_loads(std::vector<int> index, std::vector<Vec> force,
                                      std::vector<Vec> offset) {
  pl_index_ = std::move(index), pl_force_ = std::move(force), pl_offset_ = std::move(offset);
}

template <int Dim>
double ShellModel<Dim>::max_stress() const {
  double m = 0;
  for (int i = 0; i < size(); ++i) m = std::max(m, max_stress_[i]);
  return m;
}

template <int Dim>
double ShellModel<Dim>::kinetic_energy() const {
  const double d = s_.thickness, rho = s_.density;
  double e = 0;
  for (int i = 0; i < size(); ++i) {
    double rot = 0;
    if constexpr (Dim == 2) {
      rot = work_.omega[i].squaredNorm();
    } else {
      const double cp = std::cos(work_.rot[i](1));
      rot = cp * cp * work_.omega[i](0) * work_.omega[i](0) + work_.omega[i](1) * work_.omega[i](1);
    }
    e += carries_[i] * 0.5 * rho * s_.area[i] *
         (d * work_.v[i].squaredNorm() + d * d * d / 12.0 * s_.rotational_inertia_scale * rot);
  }
  return e;
}

template <int Dim>
double ShellModel<Dim>::strain_energy() const {
  double e = 0;
  for (int i = 0; i < size(); ++i) e += carries_[i] * energy_density_[i] * s_.area[i];
  return e;
}

template <int Dim>
double ShellModel<Dim>::hourglass_energy() const {
  double e = 0;
  for (int i = 0; i < size(); ++i) e += carries_[i] * hg_energy_[i] * s_.area[i];
  return e;
}

}  // namespace ffsi::shell
