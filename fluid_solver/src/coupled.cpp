// The fluid side of docs/design.md, "One coupled step".
// Each PREDICT: wall at t^n (the coupler's latest interface
// state), rates, advance to t^n+1/2, loads at t^n back. Each CORRECT: wall at t^n+1/2, rates,
// complete the step, loads at t^n+1/2 back. COMMIT: wall at t^n+1, check and commit, write on
// the coupler's schedule, propose the next dt.
//
// Loads, by the coupler's load kind (the case's coupling.force_model):
//  * PER_PARTICLE: the pairwise reaction of the wall terms acting on the fluid (N per unit
//    depth in 2D), momentum-conserving by construction;
//  * PER_AREA: Eq. (28) as printed, d rho_s0 ((Du_i/Dt)_fluid - f_ext/rho) (Pa), i the shell
//    particle: the fluid momentum equation evaluated at particle i without its body force is
//    the force of i's fluid neighbours on i over i's fluid-equivalent mass rho_f S_i dx, and by
//    action-reaction that force is the pairwise load. So Eq. 28 = (rho_s d / (rho_f dx)) x the
//    pairwise load per area, lambda L/dx times it (docs/filament.md). The Shepard mean of the
//    neighbours' own accelerations is not that: those carry the shell's push on the fluid, so
//    such a load has the opposite sign (it blew up by step 83 at L/dx = 12).
#include "coupled.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>

#include "ffsi/coupling/config.hpp"
#include "ffsi/coupling/participant.hpp"
#include "ffsi/fluid/stepper.hpp"
#include "ffsi/io/atomic_file.hpp"
#include "ffsi/io/checkpoint.hpp"
#include "ffsi/io/particle_writer.hpp"
#include "ffsi/io/time_series.hpp"

namespace ffsi::fluid {

bool coupled_run_requested(const casefile::LoadedCase& lc) {
  return lc.get().has_coupling() && std::getenv("FFSI_COUPLING_ENDPOINT") != nullptr;
}

namespace {

using namespace ffsi::coupling;
constexpr int D = 2;
const char* kInterface = "interface";

void read_state(const InterfaceState& s, std::vector<V<D>>& x, std::vector<V<D>>& u,
                std::vector<V<D>>& n) {
  const std::size_t N = s.position_size() / D;
  x.resize(N), u.resize(N), n.resize(N);
  for (std::size_t i = 0; i < N; ++i)
    for (int a = 0; a < D; ++a) {
      x[i][a] = Real(s.position(i * D + a));
      u[i][a] = Real(s.velocity(i * D + a));
      n[i][a] = Real(s.normal(i * D + a));
    }
}

// Distance from p to the polyline through x (the filament's mid-line), extended by `ext` at both
// ends (the end particles sit half a spacing inside the filament's ends).
Real polyline_distance(const V<D>& p, const std::vector<V<D>>& x, Real ext) {
  Real best = 1e30f;
  auto seg = [&](const V<D>& a, const V<D>& b) {
    const V<D> ab = b - a;
    const Real L2 = norm2(ab);
    Real t = L2 > 0 ? dot(p - a, ab) / L2 : Real(0);
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    best = std::min(best, norm(p - (a + t * ab)));
  };
  for (std::size_t i = 0; i + 1 < x.size(); ++i) seg(x[i], x[i + 1]);
  if (x.size() >= 2) {
    const V<D> e0 = (Real(1) / norm(x[1] - x[0])) * (x[1] - x[0]);
    const V<D> e1 = (Real(1) / norm(x.back() - x[x.size() - 2])) * (x.back() - x[x.size() - 2]);
    seg(x[0] - ext * e0, x[0]);
    seg(x.back(), x.back() + ext * e1);
  }
  return best;
}

WallSetHost<D> interface_wall(const InterfaceDefinition& def, const std::vector<V<D>>& x,
                              const std::vector<V<D>>& n) {
  WallSetHost<D> w;
  w.name = kInterface;
  w.no_slip = true;
  w.two_sided = true;
  const std::size_t N = x.size();
  // Arc length from the root to each particle's centre and the total length.
  std::vector<Real> s(N);
  Real total = 0;
  for (std::size_t i = 0; i < N; ++i) {
    const Real half = Real(0.5 * def.area(i));
    total += i == 0 ? half : Real(0.5 * def.area(i - 1)) + half;
    s[i] = total;
  }
  total += Real(0.5 * def.area(N - 1));
  for (std::size_t i = 0; i < N; ++i) {
    w.x.push_back(x[i]);
    w.u.push_back(V<D>::zero());
    w.n.push_back(n[i]);
    w.area.push_back(Real(def.area(i)));
    // Along-wall reach in the wall's own tangent direction (physics.hpp: along_tangent(n)):
    // towards the tip when that tangent points from root to tip.
    const V<D> root_to_tip = i + 1 < N ? x[i + 1] - x[i] : x[i] - x[i - 1];
    const bool forward = dot(root_to_tip, along_tangent<D>(n[i])) > 0;
    w.reach_plus.push_back(forward ? total - s[i] : s[i]);
    w.reach_minus.push_back(forward ? s[i] : total - s[i]);
  }
  return w;
}

template <class T, class V>
std::vector<T> flatten(const std::vector<V>& v, int comps) {
  std::vector<T> out;
  out.reserve(v.size() * comps);
  for (const auto& e : v)
    for (int a = 0; a < comps; ++a) out.push_back(e[a]);
  return out;
}
std::vector<V<D>> unflatten(const std::vector<Real>& f) {
  std::vector<V<D>> out(f.size() / D);
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int a = 0; a < D; ++a) out[i][a] = f[i * D + a];
  return out;
}

// The fluid's part of a coordinated checkpoint: FluidStepper::state() (particles in their
// current order, the delta-SPH gradient, time, step, amax, guard count) and the interface
// geometry the wall's along-wall reach was built from (it is not updated by later states).
void write_checkpoint(const std::string& path, const io::CheckpointHeader& h,
                      const FluidState<D>& st, const std::vector<V<D>>& wall_x0,
                      const std::vector<V<D>>& wall_n0) {
  io::CheckpointWriter w(path, h);
  w.attribute("dimension", std::int64_t(D));
  w.attribute("fluid_step", std::int64_t(st.step));
  w.attribute("guard_hits", std::int64_t(st.guard_hits));
  w.attribute("amax", double(st.amax));  // Real -> double -> Real is exact
  w.attribute("last_dt", double(st.last_dt));
  w.attribute("inflow_p_mean", double(st.inflow_p_mean));
  w.attribute("fluid_time", st.time);
  w.put("position", flatten<Real>(st.fluid.x, D));
  w.put("velocity", flatten<Real>(st.fluid.u, D));
  w.put("density", st.fluid.rho);
  w.put("id", st.fluid.id);
  w.put("kind", st.fluid.kind);
  w.put("grad_rho", flatten<Real>(st.grad_rho, D));
  // k-epsilon runs carry k and eps (nu_t is derived from them each step); without them a
  // restarted run would silently start again from the inflow values.
  w.attribute("k_epsilon", std::int64_t(st.fluid.k.empty() ? 0 : 1));
  if (!st.fluid.k.empty()) w.put("k", st.fluid.k), w.put("eps", st.fluid.eps);
  w.put("interface_x0", flatten<Real>(wall_x0, D));
  w.put("interface_n0", flatten<Real>(wall_n0, D));
  w.commit();
}

FluidState<D> read_checkpoint(const std::string& path, const io::CheckpointHeader& want,
                              bool k_epsilon, std::vector<V<D>>& wall_x0,
                              std::vector<V<D>>& wall_n0) {
  io::CheckpointReader r(path);
  r.expect(want);
  if (r.attribute_int("dimension") != D)
    throw std::runtime_error(path + ": dimension " + std::to_string(r.attribute_int("dimension")) +
                             ", this run is " + std::to_string(D) + "D");
  FluidState<D> st;
  st.step = static_cast<long>(r.attribute_int("fluid_step"));
  if (st.step != want.step)
    throw std::runtime_error(path + ": fluid_step " + std::to_string(st.step) +
                             " differs from the checkpoint's coupled step " +
                             std::to_string(want.step));
  st.guard_hits = static_cast<long>(r.attribute_int("guard_hits"));
  st.amax = Real(r.attribute_double("amax"));
  st.last_dt = Real(r.attribute_double("last_dt"));
  st.inflow_p_mean = Real(r.attribute_double("inflow_p_mean"));
  st.time = r.attribute_double("fluid_time");
  std::vector<Real> x, u, g, wx, wn;
  r.get("position", x);
  const long long n = static_cast<long long>(x.size() / D);
  r.get("velocity", u, n * D);
  r.get("density", st.fluid.rho, n);
  r.get("id", st.fluid.id, n);
  r.get("kind", st.fluid.kind, n);
  r.get("grad_rho", g, n * D);
  if (r.attribute_int("k_epsilon") != (k_epsilon ? 1 : 0))
    throw std::runtime_error(path + ": written by a run " + (k_epsilon ? "without" : "with") +
                             " the k-epsilon model; this case " +
                             (k_epsilon ? "names it" : "does not"));
  if (k_epsilon) r.get("k", st.fluid.k, n), r.get("eps", st.fluid.eps, n);
  r.get("interface_x0", wx);
  r.get("interface_n0", wn, static_cast<long long>(wx.size()));
  st.fluid.x = unflatten(x), st.fluid.u = unflatten(u), st.grad_rho = unflatten(g);
  wall_x0 = unflatten(wx), wall_n0 = unflatten(wn);
  return st;
}

// Joins the run as the fluid: checkpoints on the coupler's order, and the step it resumes from.
ParticipantConfig fluid_participant_config(const casefile::LoadedCase& lc,
                                           const RestartSettings& restart) {
  ParticipantConfig cfg = participant_config(lc.get(), FLUID, "ffsi-fluid");
  cfg.capabilities.push_back(kCheckpointCapability);
  cfg.capabilities.push_back(kImplicitCapability);
  cfg.capabilities.push_back(kAbandonStepCapability);
  if (restart.restarting()) {
    cfg.capabilities.push_back(restart_capability(restart.step));
    cfg.resume_step = restart.step;
  }
  return cfg;
}

// The structure's interface as the latest InterfaceState gives it.
struct InterfaceNow {
  std::vector<V<D>> x, u, n;
  void read(const Participant& p) { read_state(p.state(), x, u, n); }
};

// Coupled implicitly, one iteration repeats the whole step with the wall moving from the
// committed state to the coupler's trial end state at the chord velocity (x_end - x_start)/dt:
// at its start for the predictor, midway (normals: the normalised mean) for the corrector. The
// corrector's loads are then what the structure integrates over the step, and the work the wall
// does on the fluid equals the work those loads do on the structure (docs/implicit-coupling.md).
void repeat_step(FluidStepper<D>& s, const InterfaceNow& start, const InterfaceNow& end,
                 double dt) {
  InterfaceNow mid = end;
  for (std::size_t i = 0; i < end.x.size(); ++i) {
    mid.u[i] = Real(1 / dt) * (end.x[i] - start.x[i]);
    mid.x[i] = Real(0.5) * (start.x[i] + end.x[i]);
    const V<D> nm = start.n[i] + end.n[i];
    const Real len = norm(nm);
    mid.n[i] = len > Real(0) ? (Real(1) / len) * nm : end.n[i];
  }
  s.set_wall_state(kInterface, start.x, mid.u, start.n);
  s.repredict(Real(dt));
  s.set_wall_state(kInterface, mid.x, mid.u, mid.n);
  s.correct(Real(dt));
}

// The fluid with the structure's interface as one more wall set, and what the loads need.
struct CoupledFluid {
  std::unique_ptr<FluidStepper<D>> solver;
  const InterfaceDefinition* def = nullptr;
  std::size_t N = 0;                   // interface particles
  std::vector<V<D>> wall_x0, wall_n0;  // the geometry the wall's along-wall reach uses
  std::vector<double> mass_per_area;   // Eq. 28 loads only
};

std::unique_ptr<FluidStepper<D>> make_solver(const Scene2& scene, const std::string& backend,
                                             const FluidHost<D>& fluid) {
  auto s = make_fluid_stepper<D>(backend, scene.params);
  s->set_fluid(fluid);
  if (scene.open.count > 0) s->set_open_boundaries(scene.open);
  for (const auto& w : scene.walls) s->add_wall_set(w);
  return s;
}

// Fluid particles closer than half a spacing to the filament's mid-line would sit on the wall:
// they are removed (the filament displaces that much fluid).
FluidHost<D> fluid_outside_filament(const FluidHost<D>& fluid, const std::vector<V<D>>& mid_line,
                                    Real dx) {
  FluidHost<D> kept;
  for (std::size_t i = 0; i < fluid.x.size(); ++i) {
    if (polyline_distance(fluid.x[i], mid_line, Real(0.5) * dx) < Real(0.5) * dx) continue;
    kept.x.push_back(fluid.x[i]);
    kept.u.push_back(fluid.u[i]);
    kept.rho.push_back(fluid.rho[i]);
    kept.kind.push_back(fluid.kind.empty() ? std::uint8_t(kFluid) : fluid.kind[i]);
  }
  return kept;
}

// SETUP: the solver (from the scene, or from the checkpoint when resuming), the structure's
// definition and first state from the coupler, then the interface wall. The first dt proposal
// comes from the scene's solver before the interface is known; a fresh run then rebuilds the
// solver without the fluid the filament displaces.
CoupledFluid set_up(Participant& p, const Scene2& scene, const std::string& backend,
                    const RestartSettings& restart, const std::string& run, InterfaceNow& wall) {
  CoupledFluid c;
  FluidState<D> resumed;
  if (restart.restarting()) {
    resumed =
        read_checkpoint(io::checkpoint_path(restart.dir, "fluid", restart.step),
                        {"fluid", run, restart.step, 0}, scene.params.ke.on, c.wall_x0, c.wall_n0);
    io::remove_checkpoints_after(restart.dir, "fluid", restart.step);
  }
  c.solver = make_fluid_stepper<D>(backend, scene.params);
  if (restart.restarting())
    c.solver->set_state(resumed);
  else
    c.solver->set_fluid(scene.fluid);
  // After set_state too: the kinds are in the state, and new ids continue after its largest.
  if (scene.open.count > 0) c.solver->set_open_boundaries(scene.open);
  for (const auto& w : scene.walls) c.solver->add_wall_set(w);
  c.def = &p.initialize_fluid(c.solver->estimate_dt());
  wall.read(p);
  c.N = wall.x.size();
  if (!restart.restarting()) c.wall_x0 = wall.x, c.wall_n0 = wall.n;
  if (c.wall_x0.size() != c.N)
    throw std::runtime_error("restart: the checkpoint's interface has " +
                             std::to_string(c.wall_x0.size()) + " particles, the structure " +
                             std::to_string(c.N));
  c.mass_per_area.assign(c.N, 0.0);
  if (p.load_kind() == PER_AREA) {
    if (c.def->mass_per_area_size() != static_cast<int>(c.N))
      throw std::runtime_error(
          "Eq. 28 loads need the structure's mass per area (InterfaceDefinition.mass_per_area)");
    for (std::size_t i = 0; i < c.N; ++i) c.mass_per_area[i] = c.def->mass_per_area(i);
  }
  if (!restart.restarting())
    c.solver =
        make_solver(scene, backend, fluid_outside_filament(scene.fluid, wall.x, scene.params.dx));
  c.solver->add_wall_set(interface_wall(*c.def, c.wall_x0, c.wall_n0));
  c.solver->set_compute_wall_loads(true);
  c.solver->set_step_repeats(p.implicit_coupling());
  return c;
}

// The interface loads of one stage, by the coupler's load kind (the file's head comment).
class LoadSender {
 public:
  LoadSender(const CoupledFluid& c, double rho_f, double dx) : c_(c), rho_f_(rho_f), dx_(dx) {}

  void send(Participant& p, FluidStepper<D>& s) {
    s.wall_loads(kInterface, force_, acc_plus_, acc_minus_);
    InterfaceLoads loads;
    total_ = V<D>::zero();
    for (std::size_t i = 0; i < c_.N; ++i) {
      V<D> f = force_[i];
      total_ += f;
      if (p.load_kind() == PER_AREA)  // Eq. 28: d rho_s0 x (force on i) / (rho_f S_i dx)
        f = Real(c_.mass_per_area[i] / (rho_f_ * c_.def->area(i) * dx_)) * f;
      for (int a = 0; a < D; ++a) loads.add_force(double(f[a]));
    }
    p.send_loads(std::move(loads));
  }
  // The pairwise reaction summed over the interface at the last stage (the series' cd, cl).
  const V<D>& total_force() const { return total_; }

 private:
  const CoupledFluid& c_;
  double rho_f_, dx_;
  std::vector<V<D>> force_, acc_plus_, acc_minus_;
  V<D> total_ = V<D>::zero();
};

// Wall time blocked for the coupler's next order (the shell's work, the transport, the coupler)
// against everything else the fluid does per stage: per step, wait / (wait + busy) is the
// coupling's share of the fluid process's time.
class StageClock {
 public:
  Command next_order(Participant& p) {
    split(busy_s);
    const Command cmd = p.next();
    split(wait_s);
    return cmd;
  }
  double wait_s = 0, busy_s = 0;

 private:
  using Clock = std::chrono::steady_clock;
  void split(double& into) {
    const auto now = Clock::now();
    into += std::chrono::duration<double>(now - mark_).count();
    mark_ = now;
  }
  Clock::time_point mark_ = Clock::now();
};

std::unique_ptr<io::TimeSeriesWriter> series_writer(
    const std::string& path, const std::vector<io::TimeSeriesWriter::Column>& columns,
    const RestartSettings& restart) {
  // One row per committed step: a restart keeps the rows up to its step.
  return restart.restarting() ? std::make_unique<io::TimeSeriesWriter>(path, columns, restart.step)
                              : std::make_unique<io::TimeSeriesWriter>(path, columns);
}

// What a coupled fluid run writes: fields on the coupler's schedule, filament_series.csv (tip,
// cd, cl, dt per committed step), diagnostics.csv (cumulative guard hits and phase seconds, then
// the wall diagnostics below, for tools/study and docs/studies.md, beside the series so its
// regression baseline stays), and with k-epsilon turbulence_series.csv (nu_t / nu max and mean
// every 50 steps; docs/kepsilon.md).
//
// The wall diagnostics: min_gap, the smallest distance of a fluid particle to the shell (or any
// wall patch) at the end of the step, before the penetration guard; step_guard_hits, the guard's
// corrections in the step; step_crossings, particles found across the shell in the step (0
// expected); cd_viscous, cl_viscous, the friction part of cd, cl (the rest is pressure).
class CoupledOutput {
 public:
  CoupledOutput(const std::string& out, const RestartSettings& restart, const Scene2& scene,
                const FluidStepper<D>& s, double Lref, double Uref, double rho_f)
      : scene_(scene),
        fields_(out, "fluid", D),
        out_(out),
        Lref_(Lref),
        Uref_(Uref),
        rho_f_(rho_f) {
    series_ = series_writer(
        out + "/filament_series.csv",
        {{"t_star", "1"}, {"tip_x", "L"}, {"tip_y", "L"}, {"cd", "1"}, {"cl", "1"}, {"dt", "s"}},
        restart);
    diag_ = series_writer(out + "/diagnostics.csv",
                          {{"t_star", "1"},
                           {"guard_hits", "1"},
                           {"sort", "s"},
                           {"prepass", "s"},
                           {"rates", "s"},
                           {"update", "s"},
                           {"loads", "s"},
                           {"wait", "s"},
                           {"busy", "s"},
                           {"min_gap", "dx"},
                           {"step_guard_hits", "1"},
                           {"step_crossings", "1"},
                           {"cd_viscous", "1"},
                           {"cl_viscous", "1"}},
                          restart);
    if (restart.restarting())
      fields_.resume(restart.step);
    else
      write_fields(s, 0, 0.0);
    if (scene.params.ke.on)
      turb_ = std::make_unique<io::TimeSeriesWriter>(
          out + "/turbulence_series.csv",
          std::vector<io::TimeSeriesWriter::Column>{
              {"t_star", "1"}, {"nut_nu_max", "1"}, {"nut_nu_mean", "1"}, {"k_mean", "m^2/s^2"}});
    if (turb_) sample_turbulence(s);
  }

  // The rows of a committed step; fields when the coupler asks for them.
  void committed_step(const FluidStepper<D>& s, const Command& cmd, const CoupledFluid& c,
                      const InterfaceNow& wall, const LoadSender& loads, const StageClock& clock) {
    const std::size_t N = c.N;
    // Free end: half a particle area beyond the last particle along the mid-line.
    const V<D> e =
        (Real(1) / norm(wall.x[N - 1] - wall.x[N - 2])) * (wall.x[N - 1] - wall.x[N - 2]);
    const V<D> tip = wall.x[N - 1] + Real(0.5 * c.def->area(N - 1)) * e;
    const double q = 0.5 * rho_f_ * Uref_ * Uref_ * Lref_;  // force per unit depth scale
    const V<D>& total = loads.total_force();
    // The viscous part of the last stage's loads (the rest is pressure), read once per step.
    V<D> viscous = V<D>::zero();
    for (const auto& f : s.wall_viscous_loads(kInterface)) viscous += f;
    series_->row({s.time() * Uref_ / Lref_, tip[0] / Lref_, tip[1] / Lref_, total[0] / q,
                  total[1] / q, cmd.dt});
    const PhaseTimes pt = s.phase_times();
    const WallStats ws = s.wall_stats();
    diag_->row({s.time() * Uref_ / Lref_, double(s.guard_hits()), pt.sort, pt.prepass, pt.rates,
                pt.update, pt.loads, clock.wait_s, clock.busy_s, ws.step_min_gap,
                double(ws.step_guard_hits), double(ws.step_crossings), viscous[0] / q,
                viscous[1] / q});
    if (cmd.write_output) {
      write_fields(s, s.step(), s.time());
      write_wall_events(s, wall);
    }
  }

  void every_50_steps(const FluidStepper<D>& s) {
    if (turb_ && s.step() % 50 == 0) sample_turbulence(s);
  }

 private:
  void write_fields(const FluidStepper<D>& s, long step, double t) {
    const auto f = s.fluid_host();
    fields_.begin(step, t, f.x.size());
    fields_.vector("position", &f.x[0][0]);
    fields_.vector("velocity", &f.u[0][0]);
    fields_.scalar("density", f.rho.data());
    fields_.end();
  }

  // wall_events.csv, rewritten at every output: per interface particle (root to tip), its arc
  // position and place, and the guard's corrections and crossings there since this process
  // started (docs/filament.md, "Interface and output").
  void write_wall_events(const FluidStepper<D>& s, const InterfaceNow& wall) const {
    std::vector<long long> hits, crossings;
    s.wall_event_counts(kInterface, hits, crossings);
    std::ostringstream f;
    f << "particle [1],arc [L],x [L],y [L],guard_hits [1],crossings [1]\n";
    double arc = 0;
    for (std::size_t i = 0; i < hits.size(); ++i) {
      if (i > 0) arc += double(norm(wall.x[i] - wall.x[i - 1]));
      f << i << ',' << arc / Lref_ << ',' << wall.x[i][0] / Lref_ << ',' << wall.x[i][1] / Lref_
        << ',' << hits[i] << ',' << crossings[i] << '\n';
    }
    // Whole or not at all: a run stopped mid-write keeps the previous output's table.
    io::write_file_atomic(out_ + "/wall_events.csv", f.str());
  }

  void sample_turbulence(const FluidStepper<D>& s) {
    const auto f = s.fluid_host();
    const auto& ke = scene_.params.ke;
    double mx = 0, sum = 0, ks = 0;
    for (std::size_t i = 0; i < f.k.size(); ++i) {
      const double r = eddy_viscosity(ke.c, f.k[i], f.eps[i]) / scene_.params.nu;
      mx = std::max(mx, r), sum += r, ks += f.k[i];
    }
    const double n = f.k.empty() ? 1.0 : double(f.k.size());
    turb_->row({s.time() * Uref_ / Lref_, mx, sum / n, ks / n});
  }

  const Scene2& scene_;
  io::ParticleWriter fields_;
  std::unique_ptr<io::TimeSeriesWriter> series_, diag_, turb_;
  std::string out_;
  double Lref_, Uref_, rho_f_;
};

// Writes the fluid's part of a coordinated checkpoint before the COMMIT is acknowledged, so the
// coupler's manifest may then name it.
// `step` is the committed step: the COMMIT's, or the one before an abandoned step's.
void write_fluid_checkpoint(const FluidStepper<D>& s, long long step, const CoupledFluid& c,
                            const RestartSettings& restart, const std::string& run) {
  if (s.step() != step)
    throw std::runtime_error("checkpoint: fluid step " + std::to_string(s.step()) +
                             " differs from the coupled step " + std::to_string(step));
  write_checkpoint(io::checkpoint_path(restart.dir, "fluid", step), {"fluid", run, step, s.time()},
                   s.state(), c.wall_x0, c.wall_n0);
  io::prune_checkpoints(restart.dir, "fluid", 2);
}

}  // namespace

int run_coupled_fluid(const casefile::LoadedCase& lc, Scene2 scene, const std::string& out,
                      const std::string& backend) {
  std::filesystem::create_directories(out);
  const auto& F = lc.get().fluid();
  const RestartSettings restart = restart_settings(out);
  const ParticipantConfig cfg = fluid_participant_config(lc, restart);
  Participant p(cfg);
  try {
    InterfaceNow wall, committed;  // the latest state, and the step's start (implicit only)
    bool have_loads = false;       // implicit: the wall loads have been computed once
    CoupledFluid c = set_up(p, scene, backend, restart, cfg.run_id, wall);
    FluidStepper<D>& s = *c.solver;
    CoupledOutput output(out, restart, scene, s, F.reference_length(), F.reference_velocity(),
                         F.density());
    LoadSender loads(c, F.density(), scene.params.dx);
    StageClock clock;
    // The step keeps it <= 1 (params.hpp, shift_dt_limit); 1 means the shift, not the CFL, set
    // the step.
    std::fprintf(stderr, "ffsi-fluid: shift number %.3g at the first step\n",
                 double(scene.params.shift_number(s.estimate_dt())));

    // The stage loop of docs/design.md, "One coupled step":
    // the wall at the coupler's latest interface state,
    // then predict or correct (loads back), or commit (output, checkpoint, next dt). Coupled
    // implicitly, every CORRECT repeats the step toward a trial end state, and may come again
    // (docs/protocol.md, "Implicit coupling").
    for (;;) {
      const Command cmd = clock.next_order(p);
      wall.read(p);
      if (cmd.stage == CORRECT && p.implicit_coupling()) {  // wall: the trial end state
        repeat_step(s, committed, wall, cmd.dt);
        loads.send(p, s);
        continue;
      }
      s.set_wall_state(kInterface, wall.x, wall.u, wall.n);
      if (cmd.stage == PREDICT) {
        if (p.implicit_coupling()) {
          // Every iteration repeats the step from t^n, and the coupler hands the structure's
          // predictor the loads of the last step's last iteration: the predictor is needed only
          // for the loads of the first step this process takes (and leaves no trace).
          committed = wall;
          have_loads ? s.begin_step() : s.predict(Real(cmd.dt));
          have_loads = true;
        } else {
          s.predict(Real(cmd.dt));
        }
        loads.send(p, s);
      } else if (cmd.stage == CORRECT) {
        s.correct(Real(cmd.dt));
        loads.send(p, s);
      } else if (cmd.stage == COMMIT && cmd.abandon_step) {
        // The step did not converge: back to t^n, whose state is the one to resume from.
        s.abandon_step();
        std::fprintf(stderr, "ffsi-fluid: step %lld abandoned (%s); writing step %lld\n",
                     (long long)cmd.step, cmd.stop_reason.c_str(), (long long)cmd.step - 1);
        if (cmd.write_checkpoint) write_fluid_checkpoint(s, cmd.step - 1, c, restart, cfg.run_id);
        p.committed(s.estimate_dt());
        break;
      } else if (cmd.stage == COMMIT) {
        s.commit();
        output.committed_step(s, cmd, c, wall, loads, clock);
        if (cmd.write_checkpoint) write_fluid_checkpoint(s, cmd.step, c, restart, cfg.run_id);
        output.every_50_steps(s);
        p.committed(s.estimate_dt());
        if (cmd.stop) break;
      }
    }
    p.finalize();
  } catch (const CouplingError& e) {
    std::fprintf(stderr, "ffsi-fluid: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    p.abort(std::string("ffsi-fluid failed: ") + e.what());
    std::fprintf(stderr, "ffsi-fluid: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace ffsi::fluid
