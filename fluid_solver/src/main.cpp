// ffsi-fluid CASE --out DIR [--backend cpu|cuda] [--resolution K] [--ci] [--check]
// Standalone WCSPH run of a case's fluid section; writes DIR/{case.resolved, log.txt,
// series.csv, fluid_*.h5 + fluid.xdmf, metrics.json}. With a coupling section and
// FFSI_COUPLING_ENDPOINT set it joins a coupled run instead (coupled.cpp).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "analysis.hpp"
#include "coupled.hpp"
#include "ffsi/case/solver_args.hpp"
#include "ffsi/core/backend.hpp"
#include "ffsi/fluid/stepper.hpp"
#include "ffsi/io/json.hpp"
#include "ffsi/io/particle_writer.hpp"
#include "ffsi/io/progress.hpp"
#include "ffsi/io/time_series.hpp"

using namespace ffsi;
using namespace ffsi::fluid;

namespace {

// The shared solver command line; --help prints the usage on stdout and exits 0, a command line
// that cannot be run prints why and the usage on stderr and exits 2.
casefile::SolverArgs parse_or_exit(int argc, char** argv) {
  try {
    const casefile::SolverArgs a = casefile::parse_solver_args(argc, argv);
    if (a.help) {
      std::cout << casefile::solver_usage("ffsi-fluid") << "\n";
      // Which backends this binary holds, and the device --backend cuda would use.
#if defined(FFSI_HAVE_CUDA)
      std::cout << "backends in this build: cpu, cuda (CUDA device: " << cuda_device_description()
                << ")\n";
#else
      std::cout << "backends in this build: cpu (built without the CUDA backend)\n";
#endif
      std::exit(0);
    }
    return a;
  } catch (const casefile::SolverUsageError& e) {
    std::cerr << "ffsi-fluid: " << e.what() << "\n" << casefile::solver_usage("ffsi-fluid") << "\n";
    std::exit(2);
  }
}

void write_fields(io::ParticleWriter& w, const FluidHost<2>& f, long step, double t,
                  const FluidParams<2>& P) {
  std::vector<float> p(f.rho.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = P.pressure(f.rho[i]);
  std::vector<std::int32_t> id(f.id.begin(), f.id.end());
  w.begin(step, t, f.x.size());
  w.vector("position", &f.x[0][0]);
  w.vector("velocity", &f.u[0][0]);
  w.scalar("density", f.rho.data());
  w.scalar("pressure", p.data());
  w.scalar("id", id.data());
  if (!f.k.empty()) {
    w.scalar("k", f.k.data());
    w.scalar("eps", f.eps.data());
  }
  w.end();
}

void write_metrics(const std::string& dir, const Metrics& m) {
  io::Json metrics = io::Json::object();
  for (const auto& [k, v] : m) metrics.set(k, v);
  io::Json root = io::Json::object();
  root.set("metrics", metrics);
  io::write_json_file(dir + "/metrics.json", root);
}

// A host-side output schedule in simulated time (interval <= 0: never).
struct Every {
  double interval, next;
  explicit Every(double dt) : interval(dt), next(dt) {}
  double last = -1;  // time of the last due() that returned true
  bool due(double t) {
    if (interval <= 0 || t < next) return false;
    while (next <= t) next += interval;
    last = t;
    return true;
  }
  bool wrote(double t) const { return last == t; }
};

std::unique_ptr<FluidStepper<2>> make_stepper(const Scene2& scene, const std::string& backend) {
  auto s = make_fluid_stepper<2>(backend, scene.params);
  s->set_fluid(scene.fluid);
  if (scene.open.count > 0) s->set_open_boundaries(scene.open);
  for (const auto& w : scene.walls) s->add_wall_set(w);
  return s;
}

double next_dt(const FluidStepper<2>& s, const Scene2& scene, double dt_floor) {
  const double dt = std::min<double>(s.estimate_dt(), scene.end_time - s.time());
  if (dt < dt_floor)
    throw std::runtime_error("time step " + std::to_string(dt) + " s fell below dt_floor at step " +
                             std::to_string(s.step()));
  return dt;
}

// Kinetic energy for series.csv: a full host copy, so only on the series schedule.
double kinetic_energy(const FluidStepper<2>& s, double mass) {
  double ke = 0;
  for (const auto& u : s.fluid_host().u) ke += 0.5 * mass * norm2(u);
  return ke;
}

void write_log(std::ostream& log, const FluidStepper<2>& s) {
  const auto T = s.phase_times();
  log << "backend " << s.backend() << "\nsteps " << s.step() << " particles " << s.num_fluid()
      << " time " << s.time() << "\nseconds: sort " << T.sort << " prepass " << T.prepass
      << " rates " << T.rates << " update " << T.update << " loads " << T.loads
      << "\nparticle-steps/s " << s.num_fluid() * double(s.step()) / T.total() << "\n";
}

// The standalone run's outputs: fields on their schedule, series.csv, and the cylinder's force
// samples as they are taken (so a run cut short keeps its force history).
struct StandaloneOutput {
  io::ParticleWriter fields;
  io::TimeSeriesWriter series;
  std::unique_ptr<io::TimeSeriesWriter> loads_csv;
  Every field_due;
  Every series_due;
  double series_interval;

  StandaloneOutput(const casefile::LoadedCase& loaded, const std::string& out)
      : fields(out, "fluid", 2),
        series(out + "/series.csv",
               {{"time", "s"}, {"dt", "s"}, {"kinetic_energy", "J/m"}, {"guard_hits", "1"}}),
        field_due(loaded.get().output().field_interval()),
        series_due(loaded.get().output().series_interval()),
        series_interval(loaded.get().output().series_interval()) {}

  // Host copies only on their schedules: a series row every series_interval (else every 20
  // steps), fields every field_interval.
  void after_step(const FluidStepper<2>& s, const Scene2& scene, double dt) {
    if (series_interval > 0 ? series_due.due(s.time()) : s.step() % 20 == 0)
      series.row({s.time(), dt, kinetic_energy(s, scene.params.mass), double(s.guard_hits())});
    if (field_due.due(s.time()))
      write_fields(fields, s.fluid_host(), s.step(), s.time(), scene.params);
  }
};

void record_cylinder_loads(const casefile::LoadedCase& loaded, const std::string& out,
                           AnalysisState& ast, StandaloneOutput& output) {
  if (loaded.get().fluid().analysis() != casefile::FluidSection::CYLINDER) return;
  output.loads_csv = std::make_unique<io::TimeSeriesWriter>(
      out + "/cylinder_loads.csv", std::vector<io::TimeSeriesWriter::Column>{
                                       {"time", "s"}, {"force_x", "N/m"}, {"force_y", "N/m"}});
  io::TimeSeriesWriter* csv = output.loads_csv.get();
  ast.on_load_sample = [csv](double t, double fx, double fy) { csv->row({t, fx, fy}); };
}

// Predictor, corrector, commit until end_time. The last step is clamped to end_time, but dt goes
// through Real (float): the time can land ~1e-7 dt short of it; that sliver is not another step.
// Returns the largest step taken.
double run_to_end_time(FluidStepper<2>& s, const Scene2& scene, double dt_floor, AnalysisState& ast,
                       StandaloneOutput& output) {
  io::ProgressLine progress("ffsi-fluid:", scene.end_time);
  double dt_max = 0;
  try {
    for (double dt = 0; scene.end_time - s.time() > 1e-4 * dt;) {
      dt = next_dt(s, scene, dt_floor);
      dt_max = std::max(dt_max, dt);
      s.predict(Real(dt));
      s.correct(Real(dt));
      s.commit();
      analysis_sample(scene, ast, s);
      output.after_step(s, scene, dt);
      progress.update(long(s.step()), s.time());
    }
  } catch (...) {
    progress.finish();
    throw;
  }
  progress.finish();
  return dt_max;
}

Metrics final_metrics(const casefile::LoadedCase& loaded, const Scene2& scene, AnalysisState& ast,
                      const FluidStepper<2>& s, const FluidHost<2>& f, double dt_max) {
  Metrics m = analysis_end(loaded, scene, ast, f, s.time());
  m["steps"] = double(s.step());
  m["guard_hits"] = double(s.guard_hits());
  // Above 2 the shifting over-corrects its fastest mode every step (params.hpp, shift_number).
  m["shift_number"] = double(scene.params.shift_number(Real(dt_max)));
  if (s.k_epsilon()) m["k_eps_floor_events"] = double(s.k_eps_floor_events());
  return m;
}

// A fluid-only case: set-up, the time loop, output. Exit status 0, or 3 on a bad state (the
// last good state is written for inspection).
int run_standalone(const casefile::LoadedCase& loaded, const Scene2& scene,
                   const std::vector<casefile::DerivedQuantity>& derived,
                   const casefile::SolverArgs& args) {
  std::filesystem::create_directories(args.out);
  std::ofstream(args.out + "/case.resolved") << casefile::print_resolved(loaded, derived);
  std::ofstream log(args.out + "/log.txt");
  const auto stepper = make_stepper(scene, args.backend);
  FluidStepper<2>& s = *stepper;
  const auto& F = loaded.get().fluid();
  if (F.analysis() == casefile::FluidSection::WALL_GRADIENT) {
    write_metrics(args.out, wall_gradient_metrics(scene, s));
    return 0;
  }
  AnalysisState ast = analysis_begin(loaded, scene, s);
  StandaloneOutput output(loaded, args.out);
  record_cylinder_loads(loaded, args.out, ast, output);
  write_fields(output.fields, s.fluid_host(), 0, 0, scene.params);

  double dt_max = 0;
  try {
    dt_max = run_to_end_time(s, scene, F.dt_floor(), ast, output);
  } catch (const std::runtime_error& e) {
    write_fields(output.fields, s.last_good_host(), s.step(), s.time(), scene.params);
    log << "stopped: " << e.what() << "\n";
    std::cerr << "ffsi-fluid: " << e.what() << " (last good state written to " << args.out << ")\n";
    return 3;
  }

  const auto f = s.fluid_host();
  // The schedule may have written this very step already (field_interval divides end_time).
  if (!output.field_due.wrote(s.time()))
    write_fields(output.fields, f, s.step(), s.time(), scene.params);
  const Metrics m = final_metrics(loaded, scene, ast, s, f, dt_max);
  write_metrics(args.out, m);
  write_log(log, s);
  std::printf("backend = %s\n", s.backend());
  for (const auto& [k, v] : m) std::printf("%s = %.6g\n", k.c_str(), v);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Measured: with 2 OpenMP threads on a loaded 2-core machine, spinning barriers made a small
  // case 8x slower; passive waiting costs nothing measurable on the large loops.
  setenv("OMP_WAIT_POLICY", "passive", 0);
  const casefile::SolverArgs args = parse_or_exit(argc, argv);
  try {
    auto loaded = casefile::load_case(args.case_path);
    if (args.ci) loaded.apply_ci();
    if (args.resolution > 0) loaded.override_resolution(args.resolution);
    const Scene2 scene = build_scene(loaded);
    const auto derived = derived_quantities(scene);
    if (args.check) {
      for (const auto& d : derived)
        std::printf("%-24s %.6g %s\n", d.name.c_str(), d.value, d.unit.c_str());
      return 0;
    }
    if (coupled_run_requested(loaded))
      return run_coupled_fluid(loaded, scene, args.out, args.backend);
    return run_standalone(loaded, scene, derived, args);
  } catch (const casefile::CaseError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "ffsi-fluid: " << e.what() << "\n";
    return 1;
  }
}
