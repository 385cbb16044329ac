// Implicit coupling: the CORRECT stage of every step repeated until the interface residual is
// below the case's tolerance (docs/design.md, "Implicit: coupling iterations"; docs/protocol.md,
// "Implicit coupling"; docs/implicit-coupling.md).
#pragma once

#include <memory>

#include "convergence.hpp"
#include "coupling_scheme.hpp"
#include "ffsi/coupling/acceleration.hpp"

namespace ffsi::coupling {

class ImplicitScheme final : public CouplingScheme {
 public:
  using Iterations = casefile::CouplingSection::Iterations;
  // `initial`: the committed state of the first step (the structure's SETUP state).
  ImplicitScheme(const Iterations& settings, InterfaceState initial, int dimension,
                 LoadKind load_kind);
  // The accelerator's history and the last loads from the coupler's checkpoint `path`.
  void restore(const std::string& path);

  StepResult advance(Participants& participants, int64_t step, const StepControl& order) override;
  void commit(const InterfaceState& end) override { committed_ = end; }
  void abandon_step() override;
  void save(io::CheckpointWriter& checkpoint) const override;
  void print_statistics(long long steps) const override;

 private:
  // The structure's predictor, which gives only the first trial: the fluid's PREDICT loads in
  // the first step, then the loads of the last step's last iteration.
  InterfaceState predict(Participants& participants, const StepControl& order);
  // The step's last corrector: converged, or max_iterations reached (ACCEPT or give up).
  StepResult end_iterations(bool converged, const std::vector<double>& input,
                            const std::vector<double>& output, InterfaceLoads loads,
                            InterfaceState end, int64_t step, double time);
  // A stall: the accelerator starts again from a relaxed step.
  void restart_accelerator(int64_t step, std::size_t size);

  Iterations settings_;
  int dimension_;
  LoadKind load_kind_;
  RelativeInterfaceResidual convergence_;
  InterfaceState committed_;  // t^n of the next step
  // The loads of the last step's last iteration, the structure's next predictor's (the fluid
  // skips its own predictor then; in the checkpoint for a bit-identical restart).
  InterfaceLoads last_loads_;
  // Its history spans steps, so it is checkpointed.
  std::unique_ptr<Accelerator> accelerator_;
  // The step's accelerator when a stall restarted it mid-step: what a step given up returns to.
  std::unique_ptr<Accelerator> step_start_accelerator_;
  long long iterations_total_ = 0;
  int iterations_max_ = 0;
  long long unconverged_steps_ = 0;     // committed by on_non_convergence: ACCEPT
  long long accelerator_restarts_ = 0;  // after a stall
};

}  // namespace ffsi::coupling
