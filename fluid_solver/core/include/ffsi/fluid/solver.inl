// Implementation of FluidSolver (included by solver.hpp; instantiated in solver_cpu.cpp and
// solver_cuda.cu).
#pragma once

#include <cmath>
#include <sstream>
#include <type_traits>

namespace ffsi::fluid {

namespace detail {
template <int D>
struct Norm2Fn {
  const V<D>* v;
  FFSI_INLINE Real operator()(int i) const { return norm2(v[i]); }
};
struct ValueFn {
  const Real* v;
  FFSI_INLINE Real operator()(int i) const { return v[i]; }
};
struct IntFn {
  const int* v;
  FFSI_INLINE int operator()(int i) const { return v[i]; }
};
struct NegFn {
  const Real* v;
  FFSI_INLINE Real operator()(int i) const { return -v[i]; }
};
struct KindCountFn {
  const std::uint8_t* kind;
  std::uint8_t want;
  FFSI_INLINE Real operator()(int i) const { return kind[i] == want ? Real(1) : Real(0); }
};
template <int D>
struct BufferPressureFn {
  FluidParams<D> P;
  const std::uint8_t* kind;
  const Real* rho;
  FFSI_INLINE Real operator()(int i) const {
    return kind[i] == kBuffer ? P.pressure(rho[i]) : Real(0);
  }
};
template <class T>
struct ScatterFn {
  const std::uint32_t* order;
  const T* src;
  T* dst;
  FFSI_INLINE void operator()(int k) const { dst[order[k]] = src[k]; }
};
}  // namespace detail

template <class Exec, int D>
FluidSolver<Exec, D>::FluidSolver(const FluidParams<D>& p) : P_(p) {
  if (!(P_.h > 0) || !(P_.dx > 0) || !(P_.c > 0) || !(P_.rho0 > 0))
    throw std::invalid_argument("FluidSolver: h, dx, c and rho0 must be positive");
  P_.B = P_.rho0 * P_.c * P_.c / Real(7);
  // The skin (0.1 h) lets the corrector reuse the predictor's cell sort.
  grid_ =
      CellGrid<D, Real>::make(P_.lo, P_.hi, P_.kernel().support() + Real(0.1) * P_.h, P_.periodic);
  fns_.set_grid(grid_);
  wns_.set_grid(grid_);
  if (P_.ke.on) ke_ = std::make_unique<KEpsArrays>();
}

template <class Exec, int D>
double FluidSolver<Exec, D>::lap(clock::time_point& t0) {
  device_sync(Exec{});
  const auto t1 = clock::now();
  const double s = std::chrono::duration<double>(t1 - t0).count();
  t0 = t1;
  return s;
}

template <class Exec, int D>
void FluidSolver<Exec, D>::set_fluid(const FluidHost<D>& f) {
  n_ = static_cast<int>(f.x.size());
  x_.upload(f.x);
  u_.upload(f.u);
  rho_.upload(f.rho);
  std::vector<std::uint32_t> id = f.id;
  if (id.empty())
    for (int i = 0; i < n_; ++i) id.push_back(static_cast<std::uint32_t>(i));
  next_id_ = 0;
  for (auto v : id) next_id_ = std::max(next_id_, v + 1);
  id_.upload(id);
  std::vector<std::uint8_t> kind = f.kind;
  if (kind.empty()) kind.assign(n_, kFluid);
  kind_.upload(kind);
  for (auto* a : {&x0_, &u0_, &acc_, &grad_rho_, &grad_rho_next_, &grad_c_}) a->resize(n_);
  x0_.copy_from(x_);
  u0_.copy_from(u_);
  rho0_.copy_from(rho_);
  drho_.resize(n_);
  near_thin_.resize(n_);
  hits_.resize(n_);
  gap_.resize(n_);
  crossed_.resize(n_);
  last_wall_.resize(n_);
  std::vector<Vd> zero(n_, Vd::zero());
  acc_.upload(zero);
  grad_rho_.upload(zero);
  if (ke_) {
    auto given = [&](const std::vector<Real>& v, Real inflow) {
      if (v.empty()) return std::vector<Real>(n_, inflow);
      if (static_cast<int>(v.size()) != n_)
        throw std::invalid_argument("set_fluid: k and eps need one value per particle");
      return v;
    };
    ke_->k.upload(given(f.k, P_.ke.k_in));
    ke_->eps.upload(given(f.eps, P_.ke.eps_in));
    for (auto* a : {&ke_->k0, &ke_->eps0, &ke_->nut, &ke_->pt, &ke_->prod, &ke_->nu_w, &ke_->wf_k,
                    &ke_->wf_eps, &ke_->dk, &ke_->deps})
      a->resize(n_);
    ke_->nut.upload(std::vector<Real>(n_, Real(0)));  // estimate_dt before the first stage
    ke_->grad_u.resize(n_);
    ke_->floored.resize(n_);
  }
}

template <class Exec, int D>
FluidHost<D> FluidSolver<Exec, D>::fluid_host() const {
  FluidHost<D> h{x_.to_host(), u_.to_host(), rho_.to_host(), id_.to_host(), kind_.to_host()};
  if (ke_) h.k = ke_->k.to_host(), h.eps = ke_->eps.to_host();
  return h;
}
template <class Exec, int D>
FluidHost<D> FluidSolver<Exec, D>::last_good_host() const {
  FluidHost<D> h{x0_.to_host(), u0_.to_host(), rho0_.to_host(), id_.to_host(), kind_.to_host()};
  if (ke_) h.k = ke_->k0.to_host(), h.eps = ke_->eps0.to_host();
  return h;
}
template <class Exec, int D>
std::vector<Real> FluidSolver<Exec, D>::eddy_viscosity_host() const {
  return ke_ ? ke_->nut.to_host() : std::vector<Real>{};
}

template <class Exec, int D>
std::vector<Real> FluidSolver<Exec, D>::production_host() const {
  return ke_ ? ke_->prod.to_host() : std::vector<Real>{};
}

template <class Exec, int D>
FluidState<D> FluidSolver<Exec, D>::state() const {
  FluidState<D> s{fluid_host(), grad_rho_.to_host(), time_, step_, guard_hits_, amax_, last_dt_};
  for (int i = 0; i < ob_.count; ++i)
    if (ob_.b[i].type == OpenType::kInflow) s.inflow_p_mean = ob_.b[i].p_mean;
  return s;
}

template <class Exec, int D>
void FluidSolver<Exec, D>::set_state(const FluidState<D>& s) {
  if (s.grad_rho.size() != s.fluid.x.size() || s.fluid.id.size() != s.fluid.x.size() ||
      s.fluid.kind.size() != s.fluid.x.size())
    throw std::invalid_argument("FluidSolver::set_state: arrays differ in length");
  set_fluid(s.fluid);
  grad_rho_.upload(s.grad_rho);
  time_ = s.time;
  step_ = s.step;
  guard_hits_ = s.guard_hits;
  amax_ = s.amax;
  last_dt_ = s.last_dt;
  for (int i = 0; i < ob_.count; ++i)
    if (ob_.b[i].type == OpenType::kInflow) ob_.b[i].p_mean = s.inflow_p_mean;
}

template <class Exec, int D>
void FluidSolver<Exec, D>::add_wall_set(const WallSetHost<D>& w) {
  const std::size_t k = w.x.size();
  if (sets_.count(w.name)) throw std::invalid_argument("wall set '" + w.name + "' added twice");
  if (w.u.size() != k || w.n.size() != k || w.area.size() != k)
    throw std::invalid_argument("wall set '" + w.name + "': x, u, n, area differ in length");
  if (w.two_sided && (w.reach_plus.size() != k || w.reach_minus.size() != k))
    throw std::invalid_argument("wall set '" + w.name + "': two-sided walls need reach_plus/minus");
  auto append = [](auto& arr, const auto& extra) {
    auto h = arr.to_host();
    h.insert(h.end(), extra.begin(), extra.end());
    arr.upload(h);
  };
  sets_[w.name] = {nw_, static_cast<int>(k)};
  append(wx_, w.x);
  append(wu_, w.u);
  append(wn_, w.n);
  append(warea_, w.area);
  append(wrp_, w.two_sided ? w.reach_plus : std::vector<Real>(k, Real(0)));
  append(wrm_, w.two_sided ? w.reach_minus : std::vector<Real>(k, Real(0)));
  const std::uint8_t fl = (w.no_slip ? kNoSlip : 0) | (w.two_sided ? kTwoSided : 0);
  std::vector<std::uint8_t> flags(k, fl);
  for (std::size_t i = 0; w.two_sided && i < k; ++i) {
    // The end particle of each end: its reach to that end is half its own length.
    if (w.free_end_plus && w.reach_plus[i] < Real(0.75) * w.area[i]) flags[i] |= kFreeEndPlus;
    if (w.free_end_minus && w.reach_minus[i] < Real(0.75) * w.area[i]) flags[i] |= kFreeEndMinus;
  }
  append(wflags_, flags);
  nw_ += static_cast<int>(k);
  has_thin_ = has_thin_ || w.two_sided;
  walls_dirty_ = true;
}

template <class Exec, int D>
void FluidSolver<Exec, D>::set_wall_state(const std::string& name, const std::vector<Vd>& x,
                                          const std::vector<Vd>& u, const std::vector<Vd>& n) {
  auto it = sets_.find(name);
  if (it == sets_.end()) throw std::invalid_argument("no wall set named '" + name + "'");
  const int begin = it->second.first, count = it->second.second;
  if (static_cast<int>(x.size()) != count || u.size() != x.size() || n.size() != x.size())
    throw std::invalid_argument("wall set '" + name + "': expected " + std::to_string(count) +
                                " particles in x, u and n");
  // Host round trip per set: fine for the walls' size (the shell has ~10^2-10^3 particles).
  auto put = [&](Arr<Vd>& arr, const std::vector<Vd>& v) {
    auto h = arr.to_host();
    std::copy(v.begin(), v.end(), h.begin() + begin);
    arr.upload(h);
  };
  put(wx_, x);
  put(wu_, u);
  put(wn_, n);
  walls_dirty_ = true;
}

template <class Exec, int D>
void FluidSolver<Exec, D>::wall_loads(const std::string& name, std::vector<Vd>& force,
                                      std::vector<Vd>& accel_plus,
                                      std::vector<Vd>& accel_minus) const {
  force = set_values(name, force_s_);
  accel_plus = set_values(name, accp_s_);
  accel_minus = set_values(name, accm_s_);
}

template <class Exec, int D>
std::vector<typename FluidSolver<Exec, D>::Vd> FluidSolver<Exec, D>::wall_viscous_loads(
    const std::string& name) const {
  return set_values(name, fvis_s_);
}

// A per-wall-particle load array of the last stage (cell-sorted), back in the set's own order.
template <class Exec, int D>
std::vector<typename FluidSolver<Exec, D>::Vd> FluidSolver<Exec, D>::set_values(
    const std::string& name, const Arr<Vd>& sorted) const {
  auto it = sets_.find(name);
  if (it == sets_.end()) throw std::invalid_argument("no wall set named '" + name + "'");
  if (!compute_wall_loads) throw std::logic_error("wall loads: set compute_wall_loads first");
  Arr<Vd> f(nw_);
  parallel_for(Exec{}, nw_, detail::ScatterFn<Vd>{wns_.order.data(), sorted.data(), f.data()});
  const auto h = f.to_host();
  return {h.begin() + it->second.first, h.begin() + it->second.first + it->second.second};
}

template <class Exec, int D>
void FluidSolver<Exec, D>::sort_fluid() {
  fns_.build(n_, x_.data());
  fns_.reorder(x_, vtmp_);
  fns_.reorder(u_, vtmp_);
  fns_.reorder(rho_, rtmp_);
  fns_.reorder(id_, itmp_);
  fns_.reorder(kind_, ktmp_);
  if (P_.delta > 0) fns_.reorder(grad_rho_, vtmp_);
  if (ke_) {
    fns_.reorder(ke_->k, rtmp_);
    fns_.reorder(ke_->eps, rtmp_);
  }
}

template <class Exec, int D>
void FluidSolver<Exec, D>::sort_walls() {
  if (!walls_dirty_) return;
  wns_.build(nw_, wx_.data());
  wns_.gather(wx_, sx_);
  wns_.gather(wu_, su_);
  wns_.gather(wn_, sn_);
  wns_.gather(warea_, sarea_);
  wns_.gather(wrp_, srp_);
  wns_.gather(wrm_, srm_);
  wns_.gather(wflags_, sflags_);
  for (auto* a : {&force_s_, &fvis_s_, &accp_s_, &accm_s_}) a->resize(nw_);
  walls_dirty_ = false;
}

template <class Exec, int D>
FluidView<D> FluidSolver<Exec, D>::fview() const {
  return {n_,          fns_.cell_start.data(), x_.data(),         u_.data(),
          rho_.data(), grad_rho_.data(),       near_thin_.data(), p_.data(),
          vol_.data()};
}
template <class Exec, int D>
WallView<D> FluidSolver<Exec, D>::wview() const {
  return {nw_,           wns_.cell_start.data(), sx_.data(),  su_.data(), sn_.data(),
          sarea_.data(), sflags_.data(),         srp_.data(), srm_.data()};
}

template <class Exec, int D>
void FluidSolver<Exec, D>::rates(double t) {
  auto t0 = clock::now();
  sort_walls();
  times.sort += lap(t0);
  if (ob_.count > 0)
    parallel_for(Exec{}, n_,
                 ExtrapolateFn<D>{P_, grid_, ob_, t, fns_.cell_start.data(), kind_.data(),
                                  x_.data(), u_.data(), rho_.data()});
  const bool use_delta = P_.delta > 0;
  if (has_thin_)
    parallel_for(Exec{}, n_, NearThinFn<D>{P_, grid_, fview(), wview(), near_thin_.data()});
  p_.resize(n_);  // sized here, so any path that changes n_ keeps them in step
  vol_.resize(n_);
  parallel_for(Exec{}, n_, PressureVolumeFn<D>{P_, rho_.data(), p_.data(), vol_.data()});
  if (ke_) {
    auto& k = *ke_;
    parallel_for(Exec{}, n_,
                 KEpsPrepassFn<D>{P_, grid_, fview(), wview(), has_thin_, k.k.data(), k.eps.data(),
                                  k.grad_u.data(), k.nut.data(), k.pt.data(), k.prod.data(),
                                  k.nu_w.data(), k.wf_k.data(), k.wf_eps.data()});
    if (P_.ke.c.smooth_production)
      parallel_for(
          Exec{}, n_,
          KEpsSmoothProdFn<D>{P_, grid_, fview(), wview(), has_thin_, k.eps.data(), k.grad_u.data(),
                              k.nut.data(), k.nu_w.data(), k.prod.data()});
  }
  times.prepass += lap(t0);
  // The branch is hoisted out of the particle loop: the laminar case runs RatesFn<D, false>,
  // the loop it ran before the model existed, and allocates nothing for k-eps.
  if (ke_) {
    auto& k = *ke_;
    const KEpsView<D> kv{k.k.data(),    k.eps.data(),    k.nut.data(), k.pt.data(),
                         k.nu_w.data(), k.grad_u.data(), k.dk.data(),  k.deps.data()};
    parallel_for(Exec{}, n_,
                 RatesFn<D, true>{P_, grid_, fview(), wview(), use_delta, has_thin_, drho_.data(),
                                  acc_.data(), grad_c_.data(), grad_rho_next_.data(), kv});
  } else {
    parallel_for(Exec{}, n_,
                 RatesFn<D>{P_, grid_, fview(), wview(), use_delta, has_thin_, drho_.data(),
                            acc_.data(), grad_c_.data(), grad_rho_next_.data()});
  }
  if (use_delta) std::swap(grad_rho_, grad_rho_next_);
  if (ob_.count > 0)
    parallel_for(Exec{}, n_, ZeroBufferRatesFn<D>{kind_.data(), acc_.data(), drho_.data()});
  times.rates += lap(t0);
  if (compute_wall_loads && nw_ > 0)
    parallel_for(Exec{}, nw_,
                 WallLoadsFn<D>{P_, grid_, fview(), wview(), acc_.data(), force_s_.data(),
                                fvis_s_.data(), accp_s_.data(), accm_s_.data()});
  times.loads += lap(t0);
}

template <class Exec, int D>
void FluidSolver<Exec, D>::linear_field_gradient(const Vd& G, std::vector<Vd>& corrected,
                                                 std::vector<Vd>& uncorrected) {
  sort_fluid();
  sort_walls();
  Arr<Vd> c(n_), u(n_);
  parallel_for(Exec{}, n_, LinearGradientFn<D>{P_, grid_, fview(), wview(), G, c.data(), u.data()});
  corrected = c.to_host();
  uncorrected = u.to_host();
}

template <class Exec, int D>
std::size_t FluidSolver<Exec, D>::device_bytes() const {
  std::size_t b = 0;
  auto add = [&](const auto& a) { b += a.size() * sizeof(*a.data()); };
  for (const auto* a : {&x_, &u_, &x0_, &u0_, &acc_, &grad_rho_, &grad_rho_next_, &grad_c_, &vtmp_})
    add(*a);
  for (const auto* a : {&rho_, &rho0_, &drho_, &rtmp_, &p_, &vol_}) add(*a);
  add(id_), add(itmp_), add(kind_), add(ktmp_), add(near_thin_), add(hits_);
  for (const auto* a :
       {&wx_, &wu_, &wn_, &sx_, &su_, &sn_, &force_s_, &fvis_s_, &accp_s_, &accm_s_})
    add(*a);
  add(gap_), add(crossed_), add(last_wall_), add(wall_hits_), add(wall_crossings_);
  for (const auto* a : {&warea_, &wrp_, &wrm_, &sarea_, &srp_, &srm_}) add(*a);
  add(wflags_), add(sflags_);
  if (ke_) {
    const auto& k = *ke_;
    for (const auto* a : {&k.k, &k.eps, &k.k0, &k.eps0, &k.nut, &k.pt, &k.prod, &k.nu_w, &k.wf_k,
                          &k.wf_eps, &k.dk, &k.deps})
      add(*a);
    add(k.grad_u), add(k.floored);
  }
  add(fns_.keys), add(fns_.order), add(fns_.cell_start), add(wns_.keys), add(wns_.order),
      add(wns_.cell_start);
  return b;
}

template <class Exec, int D>
Real FluidSolver<Exec, D>::estimate_dt() const {
  const Real umax = std::sqrt(reduce_max(Exec{}, n_, Real(0), detail::Norm2Fn<D>{u_.data()}));
  Real dt = P_.cfl * P_.h / (P_.c + umax);
  if (P_.nu > 0) dt = std::min(dt, Real(0.125) * P_.h * P_.h / P_.nu);
  if (P_.bulk_alpha > 0)
    dt = std::min(dt, Real(0.125) * P_.h * P_.h / (P_.bulk_alpha * P_.h * P_.c));
  if (ke_) {  // diffusion of u, k, eps with nu + nu_t (nu + nu_t / sigma <= nu + nu_t)
    const Real nutmax = reduce_max(Exec{}, n_, Real(0), detail::ValueFn{ke_->nut.data()});
    if (P_.nu + nutmax > 0) dt = std::min(dt, Real(0.125) * P_.h * P_.h / (P_.nu + nutmax));
  }
  if (amax_ > 0) dt = std::min(dt, Real(0.25) * std::sqrt(P_.h / amax_));
  return std::min(dt, P_.shift_dt_limit());
}

template <class Exec, int D>
void FluidSolver<Exec, D>::predict(Real dt) {
  begin_step();
  predictor(dt);
}

template <class Exec, int D>
void FluidSolver<Exec, D>::begin_step() {
  auto t0 = clock::now();
  if (ob_.count > 0) open_boundary_step();
  sort_fluid();
  times.sort += lap(t0);
  if (repeats_) {
    // The step's start t^n: x, u, rho where the predictor keeps them too, and the rest.
    x0_.copy_from(x_), u0_.copy_from(u_), rho0_.copy_from(rho_);
    auto& s = start_;
    s.grad_rho.copy_from(grad_rho_);
    if (ke_) s.k.copy_from(ke_->k), s.eps.copy_from(ke_->eps);
    s.guard_hits = guard_hits_, s.ke_floor_events = ke_floor_events_, s.last_dt = last_dt_;
  }
}

template <class Exec, int D>
void FluidSolver<Exec, D>::repredict(Real dt) {
  if (!repeats_) throw std::logic_error("FluidSolver::repredict without set_step_repeats");
  restore_step_start();
  predictor(dt);
}

template <class Exec, int D>
void FluidSolver<Exec, D>::abandon_step() {
  if (!repeats_) throw std::logic_error("FluidSolver::abandon_step without set_step_repeats");
  restore_step_start();
}

template <class Exec, int D>
void FluidSolver<Exec, D>::restore_step_start() {
  // Back to t^n: the same particles in the same order (the open boundaries emitted and removed
  // at predict(), the cell sort stays valid), so no re-sort and no second emission.
  const auto& s = start_;
  x_.copy_from(x0_), u_.copy_from(u0_), rho_.copy_from(rho0_), grad_rho_.copy_from(s.grad_rho);
  if (ke_) ke_->k.copy_from(s.k), ke_->eps.copy_from(s.eps);
  guard_hits_ = s.guard_hits, ke_floor_events_ = s.ke_floor_events, last_dt_ = s.last_dt;
}

template <class Exec, int D>
void FluidSolver<Exec, D>::predictor(Real dt) {
  rates(time_);
  auto t0 = clock::now();
  parallel_for(
      Exec{}, n_,
      PredictFn<D>{grid_, Real(0.5) * dt, kind_.data(), drho_.data(), acc_.data(), x_.data(),
                   u_.data(), x0_.data(), u0_.data(), rho_.data(), rho0_.data()});
  if (ke_) ke_update(dt, true);
  times.update += lap(t0);
}

template <class Exec, int D>
void FluidSolver<Exec, D>::ke_update(Real dt, bool predictor) {
  auto& k = *ke_;
  parallel_for(Exec{}, n_,
               KEpsUpdateFn<D>{P_.ke, dt, predictor, kind_.data(), k.prod.data(), k.dk.data(),
                               k.deps.data(), k.wf_k.data(), k.wf_eps.data(), k.k0.data(),
                               k.eps0.data(), k.k.data(), k.eps.data(), k.floored.data()});
  ke_floor_events_ += static_cast<long>(reduce_sum(Exec{}, n_, detail::IntFn{k.floored.data()}));
}

template <class Exec, int D>
void FluidSolver<Exec, D>::correct(Real dt) {
  rates(time_ + 0.5 * double(dt));
  auto t0 = clock::now();
  parallel_for(Exec{}, n_,
               CorrectFn<D>{grid_, dt, kind_.data(), drho_.data(), acc_.data(), x0_.data(),
                            u0_.data(), rho0_.data(), x_.data(), u_.data(), rho_.data()});
  if (ke_) ke_update(dt, false);
  if (P_.shift_A > 0)
    parallel_for(Exec{}, n_,
                 ShiftFn<D>{P_, grid_, dt, kind_.data(), grad_c_.data(), x_.data(), u_.data()});
  if (nw_ > 0) {
    parallel_for(Exec{}, n_,
                 GuardFn<D>{P_, grid_, wview(), kind_.data(), x0_.data(), x_.data(), u_.data(),
                            hits_.data(), gap_.data(), crossed_.data(), last_wall_.data()});
    const long hits = static_cast<long>(reduce_sum(Exec{}, n_, detail::IntFn{hits_.data()}));
    guard_hits_ += hits;
    wall_stats_.step_guard_hits = hits;
    wall_stats_.step_min_gap = -reduce_max(Exec{}, n_, Real(-1e30), detail::NegFn{gap_.data()});
    wall_stats_.step_crossings =
        static_cast<long>(reduce_sum(Exec{}, n_, detail::IntFn{crossed_.data()}));
  }
  times.update += lap(t0);
  last_dt_ = dt;
}

template <class Exec, int D>
void FluidSolver<Exec, D>::commit() {
  const int bad = reduce_max(Exec{}, n_, -1, BadStateFn<D>{P_, x_.data(), u_.data(), rho_.data()});
  if (bad >= 0) {
    const auto h = fluid_host();
    std::ostringstream os;
    const Real r = h.rho[bad];
    os << "step " << step_ + 1 << " (t = " << time_ + last_dt_ << "): particle id " << h.id[bad]
       << " at x = (";
    for (int i = 0; i < D; ++i) os << (i ? ", " : "") << h.x[bad][i];
    os << "): ";
    if (!(r == r) || !(r / P_.rho0 >= P_.rho_lo && r / P_.rho0 <= P_.rho_hi))
      os << "field rho = " << r << " outside [" << P_.rho_lo * P_.rho0 << ", "
         << P_.rho_hi * P_.rho0 << "]";
    else
      os << "field x or u is not finite";
    throw std::runtime_error(os.str());
  }
  if (ke_) {
    const int bk = reduce_max(Exec{}, n_, -1, KEpsBadFn{ke_->k.data(), ke_->eps.data()});
    if (bk >= 0)
      throw std::runtime_error("step " + std::to_string(step_ + 1) + ": particle id " +
                               std::to_string(id_.to_host()[bk]) +
                               ": field k or eps is not finite");
  }
  amax_ = std::sqrt(reduce_max(Exec{}, n_, Real(0), detail::Norm2Fn<D>{acc_.data()}));
  count_wall_events();
  update_inflow_mean_pressure();
  time_ += last_dt_;
  ++step_;
}

// The guard's corrections of the committed step (the last corrector's: an implicit step's
// earlier iterations leave none), added per wall particle. The wall sort and the fluid's cell
// sort are still those of that corrector (a COMMIT's set_wall_state only marks the walls for
// re-sorting at the next stage).
template <class Exec, int D>
void FluidSolver<Exec, D>::count_wall_events() {
  if (nw_ == 0 || static_cast<int>(last_wall_.size()) != n_ || wall_stats_.step_guard_hits == 0)
    return;
  if (static_cast<int>(wall_hits_.size()) != nw_) {
    wall_hits_.upload(std::vector<long long>(nw_, 0));
    wall_crossings_.upload(std::vector<long long>(nw_, 0));
  }
  parallel_for(Exec{}, nw_,
               WallEventsFn<D>{P_, grid_, fview(), wview(), wns_.order.data(), last_wall_.data(),
                               crossed_.data(), wall_hits_.data(), wall_crossings_.data()});
}

template <class Exec, int D>
void FluidSolver<Exec, D>::wall_event_counts(const std::string& name, std::vector<long long>& hits,
                                             std::vector<long long>& crossings) const {
  auto it = sets_.find(name);
  if (it == sets_.end()) throw std::invalid_argument("no wall set named '" + name + "'");
  hits.assign(it->second.second, 0);
  crossings.assign(it->second.second, 0);
  if (static_cast<int>(wall_hits_.size()) != nw_) return;
  const auto h = wall_hits_.to_host(), c = wall_crossings_.to_host();
  std::copy(h.begin() + it->second.first, h.begin() + it->second.first + it->second.second,
            hits.begin());
  std::copy(c.begin() + it->second.first, c.begin() + it->second.first + it->second.second,
            crossings.begin());
}

// The non-reflecting inlet's p_mean relaxes towards the buffer's mean pressure on mean_time
// (an exponential running mean; set to the first step's value at the first step).
template <class Exec, int D>
void FluidSolver<Exec, D>::update_inflow_mean_pressure() {
  for (int i = 0; i < ob_.count; ++i) {
    auto& B = ob_.b[i];
    if (B.type != OpenType::kInflow || !(B.mean_time > 0)) continue;
    const Real n = reduce_sum(Exec{}, n_, detail::KindCountFn{kind_.data(), kBuffer});
    if (!(n > 0)) continue;
    const Real p =
        reduce_sum(Exec{}, n_, detail::BufferPressureFn<D>{P_, kind_.data(), rho_.data()}) / n;
    B.p_mean = step_ == 0 ? p : B.p_mean + (last_dt_ / B.mean_time) * (p - B.p_mean);
  }
}

template <class Exec, int D>
void FluidSolver<Exec, D>::set_open_boundaries(const OpenBoundaries<D>& ob) {
  int inflows = 0;
  for (int i = 0; i < ob.count; ++i) {
    const auto& B = ob.b[i];
    if (B.axis < 0 || B.axis >= D || P_.periodic[B.axis])
      throw std::invalid_argument("open boundary on a periodic or missing axis");
    if (B.thick < P_.kernel().support())
      throw std::invalid_argument("open boundary buffer thinner than the kernel support");
    inflows += B.type == OpenType::kInflow;
  }
  if (ob.count > 2 || inflows > 1 || ob.count - inflows > 1)
    throw std::invalid_argument("at most one inflow and one outflow boundary");
  ob_ = ob;
}

// Kinds at the planes, then (only when something was emitted or removed) one stable key sort
// of the particle indices by {keep, keep + emit, delete} and a gather of every field into the
// compacted order, emitted copies appended. The host reads back only the key counts.
template <class Exec, int D>
void FluidSolver<Exec, D>::open_boundary_step() {
  ob_key_.resize(n_);
  parallel_for(Exec{}, n_, ClassifyFn<D>{P_, ob_, x_.data(), kind_.data(), ob_key_.data()});
  if (reduce_sum(Exec{}, n_, KeyEventFn{ob_key_.data()}) == 0) return;
  sort_by_key(Exec{}, ob_key_, 3u, ob_order_, ob_start_);
  const auto ks = ob_start_.to_host();  // 4 counts: [0, n0, n0 + n1, n]
  const std::uint32_t n_keep = ks[2], n_emit = ks[2] - ks[1];
  const int n_new = static_cast<int>(n_keep + n_emit);
  removed_ += static_cast<long>(ks[3] - ks[2]);
  emitted_ += static_cast<long>(n_emit);
  ob_src_.resize(n_new);
  parallel_for(Exec{}, n_new, CompactSourceFn{ob_order_.data(), n_keep, ks[1], ob_src_.data()});
  auto gather = [&](auto& field, auto& scratch) {
    using T = std::remove_reference_t<decltype(*field.data())>;
    scratch.resize(n_new);
    parallel_for(Exec{}, n_new, GatherNFn<T>{ob_src_.data(), field.data(), scratch.data()});
    std::swap(field, scratch);
  };
  gather(x_, vtmp_);
  gather(u_, vtmp_);
  gather(grad_rho_, vtmp_);
  gather(rho_, rtmp_);
  gather(id_, itmp_);
  gather(kind_, ktmp_);
  int inflow = 0;
  while (inflow < ob_.count - 1 && ob_.b[inflow].type != OpenType::kInflow) ++inflow;
  if (n_emit > 0)
    parallel_for(Exec{}, static_cast<int>(n_emit),
                 EmitFn<D>{ob_.b[inflow], n_keep, next_id_, x_.data(), kind_.data(), id_.data()});
  next_id_ += n_emit;
  n_ = n_new;
  for (auto* a : {&x0_, &u0_, &acc_, &grad_rho_next_, &grad_c_}) a->resize(n_);
  for (auto* a : {&rho0_, &drho_}) a->resize(n_);
  near_thin_.resize(n_);
  hits_.resize(n_);
  gap_.resize(n_);
  crossed_.resize(n_);
  last_wall_.resize(n_);
  if (ke_) {
    // k and eps travel with their particles (emitted copies take the crossing particle's); the
    // rest is per-stage scratch. The buffers' k and eps are not prescribed: k-eps with open
    // boundaries is not validated yet.
    auto& k = *ke_;
    gather(k.k, rtmp_);
    gather(k.eps, rtmp_);
    for (auto* a :
         {&k.k0, &k.eps0, &k.nut, &k.pt, &k.prod, &k.nu_w, &k.wf_k, &k.wf_eps, &k.dk, &k.deps})
      a->resize(n_);
    k.grad_u.resize(n_);
    k.floored.resize(n_);
  }
}

}  // namespace ffsi::fluid
