#include "analysis.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

namespace ffsi::fluid {

namespace {

using FS = casefile::FluidSection;

double kinetic_energy(const FluidHost<2>& f, double mass) {
  double e = 0;
  for (std::size_t i = 0; i < f.x.size(); ++i)
    if (f.kind.empty() || f.kind[i] == kFluid) e += 0.5 * mass * norm2(f.u[i]);
  return e;
}

// The channel walls of poiseuille/couette: the lowest and highest wall particle y.
void channel(const Scene2& s, double& y0, double& y1, double& utop) {
  y0 = 1e30;
  y1 = -1e30;
  utop = 0;
  for (const auto& w : s.walls)
    for (std::size_t i = 0; i < w.x.size(); ++i) {
      if (w.x[i][1] < y0) y0 = w.x[i][1];
      if (w.x[i][1] > y1) {
        y1 = w.x[i][1];
        utop = w.u[i][0];
      }
    }
}

// x of the first two-sided wall (a vertical segment in thin_wall).
double thin_wall_x(const Scene2& s) {
  for (const auto& w : s.walls)
    if (w.two_sided) return w.x[0][0];
  throw std::runtime_error("thin_wall analysis: the case has no two_sided wall");
}

// Ghia, Ghia & Shin (1982), J. Comput. Phys. 48:387, Re = 100: u on the vertical centreline
// x = 0.5 (Table I) and v on the horizontal centreline y = 0.5 (Table II), in lid units. The
// wall points (0 and 1) are left out: they are the boundary condition, not a measurement.
constexpr double kGhiaY[] = {0.9766, 0.9688, 0.9609, 0.9531, 0.8516, 0.7344, 0.6172, 0.5000,
                             0.4531, 0.2813, 0.1719, 0.1016, 0.0703, 0.0625, 0.0547};
constexpr double kGhiaU[] = {0.84123,  0.78871,  0.73722,  0.68717,  0.23151,
                             0.00332,  -0.13641, -0.20581, -0.21090, -0.15662,
                             -0.10150, -0.06434, -0.04775, -0.04192, -0.03717};
constexpr double kGhiaX[] = {0.9688, 0.9609, 0.9531, 0.9453, 0.9063, 0.8594, 0.8047, 0.5000,
                             0.2344, 0.2266, 0.1563, 0.0938, 0.0781, 0.0703, 0.0625};
constexpr double kGhiaV[] = {-0.05906, -0.07391, -0.08864, -0.10313, -0.16914,
                             -0.22445, -0.24533, 0.05454,  0.17527,  0.17507,
                             0.16077,  0.12317,  0.10890,  0.10091,  0.09233};

// Linear moving-least-squares interpolation of the velocity at x (Gaussian weights, 3h) over
// the fluid particles and the wall particles (which carry the wall velocity, the no-slip
// value). A plain Shepard average is biased by ~ h |du/dn| / 2 next to the lid (0.08 U at
// 50^2), which is larger than the tolerance; the linear fit removes that bias.
V<2> mls_velocity(const FluidHost<2>& f, const Scene2& s, const V<2>& x) {
  const auto& P = s.params;
  double M[3][3] = {}, bx[3] = {}, by[3] = {};
  auto add = [&](const V<2>& xb, const V<2>& ub, double vol) {
    const double dx = xb[0] - x[0], dy = xb[1] - x[1], r2 = dx * dx + dy * dy;
    if (r2 >= 9 * P.h * P.h) return;
    const double w = std::exp(-r2 / (P.h * P.h)) * vol, p[3] = {1, dx / P.h, dy / P.h};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) M[i][j] += w * p[i] * p[j];
      bx[i] += w * p[i] * ub[0];
      by[i] += w * p[i] * ub[1];
    }
  };
  for (std::size_t i = 0; i < f.x.size(); ++i)
    if (f.kind.empty() || f.kind[i] == kFluid) add(f.x[i], f.u[i], P.mass / f.rho[i]);
  for (const auto& w : s.walls)
    for (std::size_t i = 0; i < w.x.size(); ++i) add(w.x[i], w.u[i], w.area[i] * P.dx);
  // Cramer's rule for the first unknown (the value at x) of M c = b.
  auto det3 = [](const double A[3][3]) {
    return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
           A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
           A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  };
  const double d = det3(M);
  V<2> u = V<2>::zero();
  const double* rhs[2] = {bx, by};
  for (int c = 0; c < 2; ++c) {
    double A[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) A[i][j] = j == 0 ? rhs[c][i] : M[i][j];
    u[c] = Real(det3(A) / d);
  }
  return u;
}

constexpr std::size_t kGhiaN = std::size(kGhiaY);

// The cavity is the walls' bounding box; the lid is the moving wall, its speed U. No widening
// by dx/2: each wall's particles stop dx/2 short of the corners along that wall, but the walls
// across an axis lie on the box faces, so the bounding box is the cavity. (Widening it shifted
// every probe by up to dx/2 towards the lid and the right wall: +0.11 U at y = 0.9688 at 30^2,
// most of the earlier "failure".)
void cavity_probes(const Scene2& s, AnalysisState& st) {
  double lo[2] = {1e30, 1e30}, hi[2] = {-1e30, -1e30}, U = 0;
  for (const auto& w : s.walls)
    for (std::size_t i = 0; i < w.x.size(); ++i) {
      for (int a = 0; a < 2; ++a) {
        lo[a] = std::min<double>(lo[a], w.x[i][a]);
        hi[a] = std::max<double>(hi[a], w.x[i][a]);
      }
      U = std::max<double>(U, std::abs(w.u[i][0]));
    }
  if (U <= 0) throw std::runtime_error("cavity analysis: no moving (lid) wall");
  const double Lx = hi[0] - lo[0], Ly = hi[1] - lo[1];
  auto at = [&](double fx, double fy) {
    V<2> x;
    x[0] = Real(lo[0] + fx * Lx);
    x[1] = Real(lo[1] + fy * Ly);
    return x;
  };
  for (std::size_t k = 0; k < kGhiaN; ++k) st.probes.push_back(at(0.5, kGhiaY[k]));
  for (std::size_t k = 0; k < kGhiaN; ++k) st.probes.push_back(at(kGhiaX[k], 0.5));
  st.lid_speed = U;
  st.probe_sum.assign(st.probes.size(), 0);
  st.probe_sum2.assign(st.probes.size(), 0);
}

// Probe k's velocity component in lid units (u for the first kGhiaN probes, then v).
double probe_value(const FluidHost<2>& f, const Scene2& s, const AnalysisState& st, std::size_t k) {
  return mls_velocity(f, s, st.probes[k])[k < kGhiaN ? 0 : 1] / st.lid_speed;
}

// Decaying homogeneous turbulence: the particle means of k and eps against the exact solution
// of Eqs. 11-12 without production or diffusion (benchmarks.md).
void decaying_turbulence_metrics(const Scene2& s, const FluidHost<2>& f, double time, Metrics& m) {
  const auto& ke = s.params.ke;
  if (!ke.on || f.k.empty())
    throw std::runtime_error("decaying_turbulence analysis: the case names no k-epsilon model");
  KEpsilonConstants<double> c;
  const auto ex = decaying_turbulence_exact(c, double(ke.k_in), double(ke.eps_in), time);
  double k = 0, e = 0, spread = 0, umax = 0;
  for (std::size_t i = 0; i < f.k.size(); ++i) k += f.k[i], e += f.eps[i];
  k /= f.k.size(), e /= f.k.size();
  for (std::size_t i = 0; i < f.k.size(); ++i) {
    spread = std::max(spread, std::abs(f.k[i] / k - 1));
    umax = std::max<double>(umax, norm(f.u[i]));
  }
  m["k_error"] = std::abs(k / ex.k - 1);
  m["eps_error"] = std::abs(e / ex.eps - 1);
  m["k_over_k0"] = k / ke.k_in;
  m["k_spread"] = spread;  // max |k_i / mean - 1|: the field must stay uniform
  m["u_max"] = umax;       // no mean flow may appear
}

// Fully developed channel between the lowest and highest wall (half height delta), driven by
// the body force g: in the steady state the wall shear balances it, u_tau^2 = g delta, which
// gives u+ and y+ without differentiating the profile. Layers of one spacing from each wall,
// averaged over both halves and over the samples of the averaging window.
void channel_add(const Scene2& s, const FluidHost<2>& f, ChannelProfile& c) {
  double y0, y1, utop;
  channel(s, y0, y1, utop);
  const double delta = 0.5 * (y1 - y0);
  const int layers = int(std::lround(delta / s.params.dx));
  if (c.su.empty()) c.su.assign(layers, 0), c.sy.assign(layers, 0), c.cnt.assign(layers, 0);
  double ub = 0, v2 = 0, n = 0;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    const double y = f.x[i][1] - y0;
    if (y < 0 || y > 2 * delta) continue;
    ub += f.u[i][0], v2 += f.u[i][1] * f.u[i][1], n += 1;
    const double yw = std::min(y, 2 * delta - y);
    const int l = std::min(layers - 1, int(yw / s.params.dx));
    c.su[l] += f.u[i][0], c.sy[l] += yw, c.cnt[l] += 1;
  }
  c.ub += ub / n;
  c.v2 += v2 / n;
  ++c.samples;
}

void channel_metrics(const Scene2& s, const ChannelProfile& c, Metrics& m,
                     const std::string& suffix) {
  const auto& P = s.params;
  double y0, y1, utop;
  channel(s, y0, y1, utop);
  const double delta = 0.5 * (y1 - y0), g = P.g[0], nu = P.nu;
  if (!(g > 0) || !(nu > 0)) throw std::runtime_error("channel analysis: needs g_x > 0 and nu > 0");
  const double u_tau = std::sqrt(g * delta);
  const int layers = int(c.su.size());
  const double ub = c.ub / c.samples;
  const double uc = c.su[layers - 1] / c.cnt[layers - 1];
  const double re_b = 2 * delta * ub / nu, re_tau = u_tau * delta / nu;
  const double cf = 2 * u_tau * u_tau / (ub * ub);
  const double cf_dean = 0.073 * std::pow(re_b, -0.25);
  const double ucub_dean = 1.28 * std::pow(re_b, -0.0116);
  double dev = 0, used = 0;
  for (int l = 0; l < layers; ++l) {
    if (c.cnt[l] == 0) continue;
    const double yp = c.sy[l] / c.cnt[l] * u_tau / nu, up = c.su[l] / c.cnt[l] / u_tau;
    if (!(yp > 30 && yp < 0.3 * re_tau)) continue;
    const double law = std::log(yp) / 0.41 + 5.2;
    dev = std::max(dev, std::abs(up / law - 1));
    ++used;
  }
  if (used == 0) throw std::runtime_error("channel analysis: no layer with 30 < y+ < 0.3 Re_tau");
  m["loglaw_max_dev" + suffix] = dev;
  m["uc_ub" + suffix] = uc / ub;
  m["uc_ub_error" + suffix] = std::abs(uc / ub / ucub_dean - 1);
  m["cf" + suffix] = cf;
  m["cf_error" + suffix] = std::abs(cf / cf_dean - 1);
  m["re_b" + suffix] = re_b;
  // The wall-normal velocity a developed channel does not have: the resolved (numerical) part
  // of the fluctuations, e.g. an acoustic mode (docs/kepsilon.md).
  m["rms_v_over_ub" + suffix] = std::sqrt(c.v2 / c.samples) / ub;
  if (!suffix.empty()) return;
  m["loglaw_points"] = used;
  m["re_tau"] = re_tau;
  m["yplus_first"] = (c.cnt[0] > 0 ? c.sy[0] / c.cnt[0] : 0.5 * P.dx) * u_tau / nu;
}

}  // namespace

AnalysisState analysis_begin(const casefile::LoadedCase& loaded, const Scene2& s,
                             FluidStepper<2>& stepper) {
  AnalysisState st;
  const auto& F = loaded.get().fluid();
  st.ke0 = kinetic_energy(s.fluid, s.params.mass);
  st.n0 = st.n_min = st.n_max = static_cast<int>(s.fluid.x.size());
  if (F.analysis() == FS::THIN_WALL) {
    const double xw = thin_wall_x(s);
    st.side0.resize(s.fluid.x.size());
    for (std::size_t i = 0; i < s.fluid.x.size(); ++i) st.side0[i] = s.fluid.x[i][0] < xw ? -1 : 1;
    if (F.block_size() != 2)
      loaded.fail(F, "block", "thin_wall analysis expects two blocks (left, right)");
    st.dp0 = F.block(0).pressure() - F.block(1).pressure();
    if (std::abs(st.dp0) <= 0)
      loaded.fail(F, "block", "thin_wall analysis needs different block pressures");
  }
  if (F.analysis() == FS::CYLINDER || F.analysis() == FS::FLAT_PLATE) {
    st.sample_interval = F.reference_length() / (100 * F.reference_velocity());
    st.next_sample = st.sample_interval;
    st.load_wall = F.analysis() == FS::CYLINDER ? "cylinder" : "plate";
    bool found = false;
    for (const auto& w : s.walls) found = found || w.name == st.load_wall;
    if (!found)
      loaded.fail(F, "analysis", "this analysis needs a wall named '" + st.load_wall + "'");
  }
  if (F.analysis() == FS::CHANNEL_KEPSILON) {
    // A developed channel is statistically steady, not steady: an acoustic mode and particle
    // noise make one snapshot's U_b and U_c fluctuate by percents (rms v ~ 0.2 U_b at delta/dx
    // = 20). The metrics are those of the profile averaged over the last third of the run,
    // sampled every 0.25 delta/U (not a multiple of the mode's period, ~0.1 delta/U at Ma 0.1)
    // or, in a short run, 40 times over the window.
    st.sample_interval =
        std::min(0.25 * F.reference_length() / F.reference_velocity(), s.end_time / 120.0);
    st.next_sample = s.end_time * 2.0 / 3.0;
    st.channel_window = true;
  }
  if (F.analysis() == FS::CAVITY) {
    // Ghia's data are the steady state; the WCSPH flow reaches a statistically steady one with
    // acoustic and particle-noise fluctuations of ~1 % U at each probe (measured: std 0.012 U
    // at 30^2), larger than the systematic error. The metric is the mean over the second half
    // of the run; sampled at 0.02 L/U, i.e. 5 samples per acoustic crossing time L/c at Ma 0.1.
    cavity_probes(s, st);
    st.sample_interval = F.reference_length() / (50 * F.reference_velocity());
    st.next_sample = 0.5 * s.end_time;
  }
  stepper.set_compute_wall_loads(!st.load_wall.empty());
  return st;
}

void analysis_sample(const Scene2& scene, AnalysisState& st, const FluidStepper<2>& s) {
  st.n_min = std::min(st.n_min, s.num_fluid());  // a host integer: no copy
  st.n_max = std::max(st.n_max, s.num_fluid());
  if (st.sample_interval <= 0 || s.time() < st.next_sample) return;
  while (st.next_sample <= s.time()) st.next_sample += st.sample_interval;
  if (!st.probes.empty()) {  // CAVITY
    const auto f = s.fluid_host();
    for (std::size_t k = 0; k < st.probes.size(); ++k) {
      const double v = probe_value(f, scene, st, k);
      st.probe_sum[k] += v;
      st.probe_sum2[k] += v * v;
    }
    ++st.probe_samples;
    return;
  }
  if (st.channel_window) {  // CHANNEL_KEPSILON
    channel_add(scene, s.fluid_host(), st.channel);
    return;
  }
  std::vector<V<2>> f, ap, am;
  s.wall_loads(st.load_wall, f, ap, am);
  double fx = 0, fy = 0, fvx = 0;
  for (const auto& v : f) fx += v[0], fy += v[1];
  for (const auto& v : s.wall_viscous_loads(st.load_wall)) fvx += v[0];
  st.t.push_back(s.time());
  st.fx.push_back(fx);
  st.fy.push_back(fy);
  st.fvx.push_back(fvx);
  if (st.on_load_sample) st.on_load_sample(s.time(), fx, fy);
}

// FLAT_PLATE: a rigid plate of length L = reference_length at zero incidence in a uniform
// stream, whose loads settle to a steady state: the coefficients (per unit depth, on
// 0.5 rho U^2 L) averaged over the last third of the run, the friction part from the no-slip
// share of the wall load and the pressure part the rest.
static void flat_plate_metrics(const casefile::FluidSection& F, const Scene2& s,
                               const AnalysisState& st, Metrics& m) {
  if (st.t.size() < 10) throw std::runtime_error("flat_plate analysis: too few load samples");
  const double U = F.reference_velocity(), L = F.reference_length();
  const double q = 0.5 * s.params.rho0 * U * U * L;
  const std::size_t i0 = 2 * st.t.size() / 3;
  double cd = 0, cdf = 0, cl = 0, cdf_lo = 1e30, cdf_hi = -1e30;
  for (std::size_t i = i0; i < st.t.size(); ++i) {
    cd += st.fx[i] / q, cdf += st.fvx[i] / q, cl += st.fy[i] / q;
    cdf_lo = std::min(cdf_lo, st.fvx[i] / q), cdf_hi = std::max(cdf_hi, st.fvx[i] / q);
  }
  const double n = double(st.t.size() - i0);
  m["cd"] = cd / n;
  m["cd_friction"] = cdf / n;
  m["cd_pressure"] = (cd - cdf) / n;
  m["cl"] = cl / n;
  m["cd_friction_range"] = cdf_hi - cdf_lo;  // spread over the window: how steady it is
}

namespace {

// Bounded particle count with inflow/outflow: extremes over the run relative to the start.
void particle_count_metrics(const AnalysisState& st, const FluidHost<2>& f, Metrics& m) {
  m["particles_min_ratio"] = double(st.n_min) / st.n0;
  m["particles_max_ratio"] = double(st.n_max) / st.n0;
  m["particles_end"] = double(f.x.size());
}

// TAYLOR_GREEN: the kinetic energy against its exact exponential decay.
void taylor_green_metrics(const casefile::FluidSection& F, const Scene2& s, const AnalysisState& st,
                          const FluidHost<2>& f, double time, Metrics& m) {
  const auto& P = s.params;
  const double exact = st.ke0 * std::exp(-16 * M_PI * M_PI * P.nu * time /
                                         (F.reference_length() * F.reference_length()));
  m["ke_error"] = std::abs(kinetic_energy(f, P.mass) - exact) / exact;
  m["ke_ratio"] = kinetic_energy(f, P.mass) / exact;
}

// POISEUILLE, COUETTE: the velocity profile against the analytic one between the channel walls.
void laminar_channel_metrics(const casefile::FluidSection& F, const Scene2& s,
                             const FluidHost<2>& f, Metrics& m) {
  const auto& P = s.params;
  double y0, y1, utop;
  channel(s, y0, y1, utop);
  const double H = y1 - y0, g = P.g[0];
  double num = 0, den = 0, crossed = 0, su = 0, sa = 0;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    const double y = f.x[i][1] - y0;
    if (y < 0 || y > H) ++crossed;
    const double ua = F.analysis() == FS::POISEUILLE ? g * y * (H - y) / (2 * P.nu) : utop * y / H;
    num += (f.u[i][0] - ua) * (f.u[i][0] - ua);
    den += ua * ua;
    su += f.u[i][0];
    sa += ua;
  }
  m["l2_error"] = std::sqrt(num / den);
  // Flow rate relative to the analytic one: tells too much drag (< 1) from too little.
  m["flow_rate_ratio"] = su / sa;
  m["particles_crossed"] = crossed;
}

// THIN_WALL: the particles that crossed the wall, and the pressure jump across it against the
// initial one.
void thin_wall_metrics(const Scene2& s, const AnalysisState& st, const FluidHost<2>& f,
                       Metrics& m) {
  const auto& P = s.params;
  const double xw = thin_wall_x(s);
  double crossed = 0, pl = 0, pr = 0, nl = 0, nr = 0;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    const int side = f.x[i][0] < xw ? -1 : 1;
    if (side != st.side0[f.id[i]]) ++crossed;
    const double p = P.pressure(f.rho[i]);
    // Bulk pressures: away from the wall and the box (3h), where the state is uniform.
    const double d = std::abs(f.x[i][0] - xw);
    if (d < 3 * P.h) continue;
    (side < 0 ? pl : pr) += p;
    (side < 0 ? nl : nr) += 1;
  }
  m["particles_crossed"] = crossed;
  m["pressure_left"] = pl / nl;
  m["pressure_right"] = pr / nr;
  m["pressure_jump_error"] = std::abs((pl / nl - pr / nr) - st.dp0) / std::abs(st.dp0);
}

// CAVITY: the probes' velocities against Ghia, Ghia & Shin.
void cavity_metrics(const Scene2& s, const AnalysisState& st, const FluidHost<2>& f, Metrics& m) {
  if (st.probe_samples < 10)
    throw std::runtime_error("cavity analysis: " + std::to_string(st.probe_samples) +
                             " samples in the averaging window (second half of the run); "
                             "end_time too short");
  // Time-averaged deviation (the metric), the final state's own deviation and the largest
  // standard deviation over the window (both for the report).
  double dev[2] = {0, 0}, fin[2] = {0, 0}, sd[2] = {0, 0};
  const double n = double(st.probe_samples);
  for (std::size_t k = 0; k < st.probes.size(); ++k) {
    const int c = k < kGhiaN ? 0 : 1;
    const double ref = c == 0 ? kGhiaU[k] : kGhiaV[k - kGhiaN];
    const double mean = st.probe_sum[k] / n;
    const double e = std::abs(mean - ref);
    if (e > dev[c]) {
      dev[c] = e;
      m[c == 0 ? "max_dev_u_at_y" : "max_dev_v_at_x"] = c == 0 ? kGhiaY[k] : kGhiaX[k - kGhiaN];
    }
    fin[c] = std::max(fin[c], std::abs(probe_value(f, s, st, k) - ref));
    sd[c] = std::max(sd[c], std::sqrt(std::max(0.0, st.probe_sum2[k] / n - mean * mean)));
  }
  m["max_dev_u"] = dev[0];
  m["max_dev_v"] = dev[1];
  m["max_dev_u_final_state"] = fin[0];
  m["max_dev_v_final_state"] = fin[1];
  m["max_std_u"] = sd[0];
  m["max_std_v"] = sd[1];
  m["samples"] = n;
}

// CYLINDER: coefficients from the pairwise wall force (per unit depth), over the second half of
// the run; St from the upward zero crossings of Cl - mean.
void cylinder_metrics(const casefile::FluidSection& F, const Scene2& s, const AnalysisState& st,
                      Metrics& m) {
  const auto& P = s.params;
  double D = 0;
  for (const auto& w : s.walls)
    if (w.name == "cylinder") D = 2 * norm(w.x[0] - w.x[w.x.size() / 2]);
  if (D <= 0 || st.t.size() < 10)
    throw std::runtime_error("cylinder analysis: no 'cylinder' wall or too few samples");
  const double U = F.reference_velocity(), q = 0.5 * P.rho0 * U * U * D;
  const std::size_t i0 = st.t.size() / 2;
  double cd = 0, clm = 0, clmax = -1e30, clmin = 1e30;
  for (std::size_t i = i0; i < st.t.size(); ++i) {
    cd += st.fx[i] / q;
    clm += st.fy[i] / q;
    clmax = std::max(clmax, st.fy[i] / q);
    clmin = std::min(clmin, st.fy[i] / q);
  }
  const double n = double(st.t.size() - i0);
  cd /= n;
  clm /= n;
  // Crossing times interpolated linearly between samples (the samples are sample_interval
  // apart, not every step).
  std::vector<double> up;
  for (std::size_t i = i0 + 1; i < st.t.size(); ++i) {
    const double a = st.fy[i - 1] / q - clm, b = st.fy[i] / q - clm;
    if (a < 0 && b >= 0) up.push_back(st.t[i - 1] + (st.t[i] - st.t[i - 1]) * a / (a - b));
  }
  const double freq = up.size() >= 2 ? (up.size() - 1) / (up.back() - up.front()) : 0;
  m["strouhal"] = freq * D / U;
  m["cd_mean"] = cd;
  m["cl_amplitude"] = 0.5 * (clmax - clmin);
  m["shedding_periods"] = up.size() >= 2 ? double(up.size() - 1) : 0;
}

// CHANNEL_KEPSILON: the metrics of the profile averaged over the window, and of the final
// snapshot.
void channel_kepsilon_metrics(const Scene2& s, const AnalysisState& st, const FluidHost<2>& f,
                              Metrics& m) {
  if (st.channel.samples < 10)
    throw std::runtime_error("channel analysis: " + std::to_string(st.channel.samples) +
                             " samples in the averaging window (last third of the run); "
                             "end_time too short");
  channel_metrics(s, st.channel, m, "");
  m["samples"] = double(st.channel.samples);
  ChannelProfile last;  // the final snapshot alone, for contrast
  channel_add(s, f, last);
  channel_metrics(s, last, m, "_final_state");
}

}  // namespace

Metrics analysis_end(const casefile::LoadedCase& loaded, const Scene2& s, const AnalysisState& st,
                     const FluidHost<2>& f, double time) {
  const auto& F = loaded.get().fluid();
  Metrics m;
  if (s.open.count > 0) particle_count_metrics(st, f, m);
  switch (F.analysis()) {
    case FS::TAYLOR_GREEN:
      taylor_green_metrics(F, s, st, f, time, m);
      break;
    case FS::POISEUILLE:
    case FS::COUETTE:
      laminar_channel_metrics(F, s, f, m);
      break;
    case FS::THIN_WALL:
      thin_wall_metrics(s, st, f, m);
      break;
    case FS::CAVITY:
      cavity_metrics(s, st, f, m);
      break;
    case FS::CYLINDER:
      cylinder_metrics(F, s, st, m);
      break;
    case FS::FLAT_PLATE:
      flat_plate_metrics(F, s, st, m);
      break;
    case FS::DECAYING_TURBULENCE:
      decaying_turbulence_metrics(s, f, time, m);
      break;
    case FS::CHANNEL_KEPSILON:
      channel_kepsilon_metrics(s, st, f, m);
      break;
    default:
      break;
  }
  return m;
}

Metrics wall_gradient_metrics(const Scene2& s, FluidStepper<2>& solver) {
  // A field with gradient components along and across the wall: both must be reproduced.
  V<2> G;
  G[0] = Real(0.6);
  G[1] = Real(0.8);
  std::vector<V<2>> corr, unc;
  solver.linear_field_gradient(G, corr, unc);
  const auto f = solver.fluid_host();  // the same (cell-sorted) order as corr and unc
  const auto& P = s.params;
  double ec = 0, eu = 0;
  int probed = 0;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    // Distance to the nearest wall particle's plane, for particles 0.5 dx .. 3h from a wall.
    double d = 1e30;
    for (const auto& w : s.walls)
      for (std::size_t k = 0; k < w.x.size(); ++k) {
        const V<2> r = f.x[i] - w.x[k];
        if (norm(r) < 3 * P.h) d = std::min<double>(d, std::abs(dot(r, w.n[k])));
      }
    if (d > 3 * P.h || d < 0.5 * P.dx - 1e-6) continue;
    ++probed;
    ec = std::max<double>(ec, norm(corr[i] - G) / norm(G));
    eu = std::max<double>(eu, norm(unc[i] - G) / norm(G));
  }
  if (probed == 0)
    throw std::runtime_error("wall_gradient: no particle lies 0.5dx..3h from a wall");
  return {{"max_rel_error_corrected", ec},
          {"max_rel_error_uncorrected", eu},
          {"particles_probed", double(probed)}};
}

}  // namespace ffsi::fluid
