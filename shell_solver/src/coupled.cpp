// The structure side of docs/design.md, "One coupled step":
// every PREDICT and CORRECT advances from the committed
// state t^n to the stage's target time under the loads just received (ShellModel::advance
// restarts from the committed state and sub-cycles at the shell's own stable step); COMMIT
// makes the corrector's state the committed one. The interface is the beam's free particles
// (the ghost layers behind the clamp lie outside the structure and are not a wall).
#include "coupled.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>

#include "ffsi/coupling/config.hpp"
#include "ffsi/coupling/participant.hpp"
#include "ffsi/io/checkpoint.hpp"
#include "ffsi/io/particle_writer.hpp"
#include "ffsi/io/time_series.hpp"
#include "ffsi/shell/shell_setup.hpp"

namespace ffsi::shell {

bool coupled_run_requested(const casefile::LoadedCase& lc) {
  return lc.get().has_coupling() && std::getenv("FFSI_COUPLING_ENDPOINT") != nullptr;
}

namespace {

using namespace ffsi::coupling;
using WireState = ffsi::coupling::InterfaceState;
constexpr int D = 2;

void fill_state(const ShellModel<D>& m, const std::vector<int>& idx, double t, WireState& s) {
  const auto st = m.interface_state();
  s.Clear();
  s.set_time(t);
  for (int i : idx)
    for (int a = 0; a < D; ++a) {
      s.add_position(st.position[i][a]);
      s.add_velocity(st.velocity[i][a]);
      s.add_normal(st.normal[i][a]);
    }
}

void write_snapshot(io::ParticleWriter& w, const ShellModel<D>& m, const std::vector<int>& idx,
                    long step, double t) {
  const auto st = m.interface_state();
  std::vector<double> x, v, n;
  for (int i : idx)
    for (int a = 0; a < D; ++a) {
      x.push_back(st.position[i][a]);
      v.push_back(st.velocity[i][a]);
      n.push_back(st.normal[i][a]);
    }
  w.begin(step, t, idx.size());
  w.vector("position", x.data());
  w.vector("velocity", v.data());
  w.vector("normal", n.data());
  w.end();
}

template <class V>
std::vector<double> flatten(const std::vector<V>& v) {
  std::vector<double> out;
  for (const auto& e : v)
    for (int a = 0; a < e.size(); ++a) out.push_back(e[a]);
  return out;
}
template <class V>
std::vector<V> unflatten(const std::vector<double>& f, std::size_t n) {
  std::vector<V> out(n);
  const std::size_t c = n ? f.size() / n : 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t a = 0; a < c; ++a) out[i][a] = f[i * c + a];
  return out;
}

// The shell's part of a coordinated checkpoint: the committed ShellModel state (time,
// positions, velocities, accelerations, pseudo-normal rotations and their rates; all double).
// Sub-cycling keeps no counter across coupled steps (advance() recomputes its count from tau),
// and loads are received anew every stage, so this is all the next step reads.
void write_checkpoint(const std::string& path, const io::CheckpointHeader& h,
                      const ShellModel<D>::State& st) {
  io::CheckpointWriter w(path, h);
  w.attribute("dimension", std::int64_t(D));
  w.attribute("model_time", st.time);
  w.put("position", flatten(st.x));
  w.put("velocity", flatten(st.v));
  w.put("acceleration", flatten(st.a));
  w.put("rotation", flatten(st.rot));
  w.put("angular_velocity", flatten(st.omega));
  w.put("angular_acceleration", flatten(st.alpha));
  w.commit();
}

ShellModel<D>::State read_checkpoint(const std::string& path, const io::CheckpointHeader& want,
                                     std::size_t n) {
  using M = ShellModel<D>;
  io::CheckpointReader r(path);
  r.expect(want);
  if (r.attribute_int("dimension") != D)
    throw std::runtime_error(path + ": dimension " + std::to_string(r.attribute_int("dimension")) +
                             ", this run is " + std::to_string(D) + "D");
  M::State st;
  st.time = r.attribute_double("model_time");
  std::vector<double> f;
  const long long nv = static_cast<long long>(n) * D, nr = static_cast<long long>(n) * M::R;
  r.get("position", f, nv), st.x = unflatten<M::Vec>(f, n);
  r.get("velocity", f, nv), st.v = unflatten<M::Vec>(f, n);
  r.get("acceleration", f, nv), st.a = unflatten<M::Vec>(f, n);
  r.get("rotation", f, nr), st.rot = unflatten<M::VecR>(f, n);
  r.get("angular_velocity", f, nr), st.omega = unflatten<M::VecR>(f, n);
  r.get("angular_acceleration", f, nr), st.alpha = unflatten<M::VecR>(f, n);
  return st;
}

// The interface the fluid sees: the beam's free particles with their reference positions, areas,
// thickness and mass per area (Eq. 28 loads need it), ids = particle indices.
coupling::InterfaceDefinition interface_definition(const ShellBuild<D>& b,
                                                   const ShellModel<D>& model) {
  coupling::InterfaceDefinition def;
  for (int i : b.free_particles) {
    for (int a = 0; a < D; ++a) def.add_reference_position(model.reference_position(i)[a]);
    def.add_area(b.setup.area[i]);
    def.add_thickness(b.material.thickness);
    def.add_mass_per_area(b.material.density * b.material.thickness);
    def.add_id(static_cast<uint64_t>(i));
  }
  return def;
}

// Joins the run as the structure: checkpoints on the coupler's order, and the step it resumes
// from.
ParticipantConfig shell_participant_config(const casefile::LoadedCase& lc,
                                           const RestartSettings& restart) {
  ParticipantConfig cfg = participant_config(lc.get(), STRUCTURE, "ffsi-shell");
  cfg.capabilities.push_back(kCheckpointCapability);
  // Every stage restarts from the committed state, so a repeated corrector needs nothing more.
  cfg.capabilities.push_back(kImplicitCapability);
  // The committed state is kept beside the working one: a step given up writes it.
  cfg.capabilities.push_back(kAbandonStepCapability);
  if (restart.restarting()) {
    cfg.capabilities.push_back(restart_capability(restart.step));
    cfg.resume_step = restart.step;
  }
  return cfg;
}

// The committed state becomes the working one, then committed: exactly the state after the
// checkpoint's COMMIT (the interface state sent at SETUP is the one sent then).
void resume(ShellModel<D>& model, const RestartSettings& restart, const std::string& run) {
  model.working_state() = read_checkpoint(io::checkpoint_path(restart.dir, "shell", restart.step),
                                          {"shell", run, restart.step, 0}, model.size());
  model.commit();
  io::remove_checkpoints_after(restart.dir, "shell", restart.step);
}

// The loads of one stage on the free particles, as force per unit length of mid-line (N/m in
// 2D); returns their sum over the interface (tip.csv's load columns).
VecD<D> apply_loads(const Participant& p, const ShellBuild<D>& b, std::vector<VecD<D>>& load,
                    ShellModel<D>& model) {
  const std::vector<int>& iface = b.free_particles;
  const auto& L = p.loads();
  VecD<D> total = VecD<D>::Zero();
  for (std::size_t k = 0; k < iface.size(); ++k) {
    const int i = iface[k];
    VecD<D> f;
    for (int a = 0; a < D; ++a) f[a] = L.force(k * D + a);
    if (p.load_kind() == PER_PARTICLE) f /= b.setup.area[i];
    load[i] = f;
    total += f * b.setup.area[i];
  }
  model.set_external_load(load);
  return total;
}

// The beam's free end lies half a spacing beyond the last particle, along the current tangent.
VecD<D> free_end(const ShellModel<D>& model, const ShellBuild<D>& b) {
  const std::vector<int>& iface = b.free_particles;
  const auto st = model.interface_state();
  const auto& x = st.position[b.tip];
  const VecD<D> dir = (x - st.position[iface[iface.size() - 2]]).normalized();
  return x + b.tip_offset.norm() * dir;
}

std::unique_ptr<io::TimeSeriesWriter> tip_writer(const std::string& out,
                                                 const RestartSettings& restart) {
  const std::vector<io::TimeSeriesWriter::Column> columns{
      {"time", "s"}, {"tip_x", "m"}, {"tip_y", "m"}, {"load_x", "N/m"}, {"load_y", "N/m"}};
  // One row per committed step: a restart keeps the rows up to its step.
  return restart.restarting()
             ? std::make_unique<io::TimeSeriesWriter>(out + "/tip.csv", columns, restart.step)
             : std::make_unique<io::TimeSeriesWriter>(out + "/tip.csv", columns);
}

}  // namespace

int run_coupled_shell(const casefile::LoadedCase& lc, const std::string& out) {
  if (lc.get().dimension() != 2)
    lc.fail(lc.get(), "dimension", "coupled shell runs are 2D for now");
  std::filesystem::create_directories(out);
  const ShellBuild<D> b = build_shell<D>(lc);
  ShellModel<D> model(b.setup);
  const std::vector<int>& iface = b.free_particles;
  const coupling::InterfaceDefinition def = interface_definition(b, model);
  const RestartSettings restart = restart_settings(out);
  const ParticipantConfig cfg = shell_participant_config(lc, restart);
  if (restart.restarting()) resume(model, restart, cfg.run_id);
  WireState state;
  fill_state(model, iface, model.committed_time(), state);

  io::ParticleWriter fields(out, "shell", D);
  const std::unique_ptr<io::TimeSeriesWriter> tip = tip_writer(out, restart);
  // Shell snapshots are numbered cmd.step + 1 (below).
  if (restart.restarting())
    fields.resume(restart.step + 1);
  else
    write_snapshot(fields, model, iface, 0, 0.0);
  // The shell sub-cycles, so it never limits the coupled step.
  const double no_limit = std::numeric_limits<double>::infinity();
  coupling::Participant p(cfg);
  try {
    p.initialize_structure(def, state, no_limit);
    std::vector<VecD<D>> load(model.size(), VecD<D>::Zero());
    VecD<D> total_load = VecD<D>::Zero();
    // The stage loop of docs/design.md, "One coupled step":
    // PREDICT and CORRECT advance from the committed state
    // under the loads just received and send the interface state back; COMMIT commits, writes
    // on the coupler's schedule and acknowledges.
    // The committed state as the checkpoint of `step`, written before the acknowledgement: the
    // coupler's manifest may then name it.
    auto write_committed = [&](long long step) {
      write_checkpoint(io::checkpoint_path(restart.dir, "shell", step),
                       {"shell", cfg.run_id, step, model.committed_time()}, model.state());
      io::prune_checkpoints(restart.dir, "shell", 2);
    };
    for (;;) {
      const Command cmd = p.next();
      if (cmd.stage == COMMIT && cmd.abandon_step) {
        // The step did not converge: the committed state of step - 1 is the one to resume from.
        model.discard();
        std::fprintf(stderr, "ffsi-shell: step %lld abandoned (%s); writing step %lld\n",
                     (long long)cmd.step, cmd.stop_reason.c_str(), (long long)cmd.step - 1);
        if (cmd.write_checkpoint) write_committed(cmd.step - 1);
        p.committed(no_limit);
        break;
      }
      if (cmd.stage == COMMIT) {
        model.commit();
        const VecD<D> end = free_end(model, b);
        tip->row({model.committed_time(), end[0], end[1], total_load[0], total_load[1]});
        if (cmd.write_output) write_snapshot(fields, model, iface, cmd.step + 1, cmd.time + cmd.dt);
        if (cmd.write_checkpoint) write_committed(cmd.step);
        p.committed(no_limit);
        if (cmd.stop) break;
        continue;
      }
      total_load = apply_loads(p, b, load, model);
      model.advance(cmd.target_time() - model.committed_time());
      fill_state(model, iface, cmd.target_time(), state);
      p.send_state(state);
    }
    p.finalize();
  } catch (const CouplingError& e) {
    std::fprintf(stderr, "ffsi-shell: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    p.abort(std::string("ffsi-shell failed: ") + e.what());
    std::fprintf(stderr, "ffsi-shell: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace ffsi::shell
