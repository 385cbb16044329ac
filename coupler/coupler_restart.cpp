// The coupler's side of checkpoints and restart (docs/design.md, "Checkpoints and restart";
// docs/run-directory.md): its own checkpoint file, written after both participants have written
// theirs, then the manifest; and the checks of a run resumed from one.
#include <cstdio>
#include <filesystem>

#include "coupler.hpp"
#include "ffsi/io/checkpoint.hpp"

namespace ffsi::coupling {

void Coupler::resume_from_checkpoint() {
  const auto& s = o_.section;
  if (o_.checkpoint_dir.empty()) throw CouplingError("coupler: restart without a checkpoint dir");
  const std::string path = io::checkpoint_path(o_.checkpoint_dir, "coupler", o_.restart_step);
  try {
    io::CheckpointReader r(path);
    r.expect({"coupler", o_.run_id, o_.restart_step, 0});
    const std::string written = r.attribute_string("case_hash");
    if (written != o_.case_hash && written != o_.case_hash_v1)
      throw std::runtime_error(path + ": written for another case (case_hash " +
                               r.attribute_string("case_hash") + ", this case " + o_.case_hash +
                               ")");
    step_ = r.header().step;
    time_.t = r.header().time;
    time_.next_write = r.attribute_double("next_write");
    saved_dt_fluid_ = r.attribute_double("dt_fluid");
  } catch (const std::runtime_error& e) {
    throw CouplingError(std::string("coupler: cannot restart: ") + e.what());
  }
  std::fprintf(stderr, "coupler: restarting from %s (step %lld, t=%.17g)\n", path.c_str(),
               (long long)step_, time_.t);
  if ((s.max_steps() > 0 && step_ >= s.max_steps()) ||
      (o_.end_time > 0 && time_.t >= o_.end_time * (1 - 1e-12)))
    throw CouplingError("coupler: cannot restart: the checkpoint is at the end of the run (step " +
                        std::to_string(step_) + ", t=" + std::to_string(time_.t) + ")");
  io::remove_checkpoints_after(o_.checkpoint_dir, "coupler", step_);
}

void Coupler::check_resumed_structure(const InterfaceState& setup_state) {
  if (setup_state.time() != time_.t)
    abort("structure resumed at t=" + std::to_string(setup_state.time()) +
              ", the coupler's checkpoint is at t=" + std::to_string(time_.t),
          STRUCTURE);
  if (time_.dt_fluid != saved_dt_fluid_)
    // Not fatal (the run is still valid), but the result will not be bit-identical.
    std::fprintf(stderr,
                 "coupler: warning: the restored fluid proposes dt=%.17g, at the checkpoint it "
                 "proposed %.17g: its state was not restored exactly\n",
                 time_.dt_fluid, saved_dt_fluid_);
}

void Coupler::write_checkpoint() {
  const std::string path = io::checkpoint_path(o_.checkpoint_dir, "coupler", step_);
  try {
    io::CheckpointWriter w(path, {"coupler", o_.run_id, step_, time_.t});
    w.attribute("case_hash", o_.case_hash);
    w.attribute("next_write", time_.next_write);
    w.attribute("dt_fluid", time_.dt_fluid);
    w.attribute("dt_structure", time_.dt_structure);
    scheme_->save(w);
    w.commit();
    // Both peers acknowledged this COMMIT after writing theirs: the step is complete.
    io::CheckpointManifest m{o_.run_id, o_.case_hash, step_, time_.t, {}};
    for (const char* p : {"coupler", "fluid", "shell"})
      m.files[p] = std::filesystem::path(io::checkpoint_path(".", p, step_)).filename().string();
    io::write_manifest(o_.checkpoint_dir, m);
    io::prune_checkpoints(o_.checkpoint_dir, "coupler", 2);
  } catch (const std::runtime_error& e) {
    abort(std::string("cannot write the checkpoint: ") + e.what(), COUPLER);
  }
  checkpoints_.written(step_);
  std::fprintf(stderr, "coupler: checkpoint at step %lld, t=%.17g\n", (long long)step_, time_.t);
}

}  // namespace ffsi::coupling
