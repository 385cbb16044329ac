// Coupling schemes: how one coupled step turns the PREDICT and CORRECT stages into the interface
// state its COMMIT carries (docs/design.md, "One coupled step"), as preCICE's cplscheme does.
// The family:
//   SerialStaggeredScheme  explicit: one fluid and one structure corrector per step (the
//                          default, a case without coupling.iterations);
//   ImplicitScheme         coupling iterations: CORRECT repeated until the interface residual is
//                          below the tolerance (implicit_scheme.hpp).
// The coupler owns time, dt, the COMMIT and checkpoints; a scheme owns what happens between the
// step's order and its COMMIT, and the state that carries over between steps.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "ffsi/case.pb.h"
#include "ffsi/coupling.pb.h"

namespace ffsi::io {
class CheckpointWriter;
}

namespace ffsi::coupling {

// The two participants as a scheme drives them, one stage at a time. Each call sends the data
// first and the order second (docs/protocol.md) and returns the answer; a dead, silent or
// refused participant ends the run inside the call (CouplingError).
class Participants {
 public:
  // `order` of `stage` to the fluid, after the wall's state `wall` when given; its loads.
  virtual InterfaceLoads fluid_stage(Stage stage, const StepControl& order,
                                     const InterfaceState* wall) = 0;
  // `loads`, then `order` of `stage`, to the structure; its interface state.
  virtual InterfaceState structure_stage(Stage stage, const StepControl& order,
                                         InterfaceLoads loads) = 0;

 protected:
  ~Participants() = default;
};

struct StepResult {
  // What the COMMIT sends the fluid: the structure's end state; for a step given up
  // (`failure` set), the committed state t^n that both participants go back to.
  InterfaceState commit_state;
  std::string failure;  // empty: commit the step
  int iterations = 1;   // correctors, for coupling_steps.csv
  double residual = 0;  // the last corrector's interface residual (0: not measured)
};

class CouplingScheme {
 public:
  virtual ~CouplingScheme() = default;
  // PREDICT and CORRECT of step `step`; `order` carries t^n and dt.
  virtual StepResult advance(Participants& participants, int64_t step,
                             const StepControl& order) = 0;
  // The COMMIT carries `end`: the next step starts from it.
  virtual void commit(const InterfaceState& end) = 0;
  // The step that advance() failed is given up: back to the state after the last commit.
  virtual void abandon_step() = 0;
  // What later steps depend on, into the coupler's checkpoint (restart bit-identical).
  virtual void save(io::CheckpointWriter& checkpoint) const = 0;
  // The run's end: statistics over its `steps` steps, on stderr.
  virtual void print_statistics(long long steps) const = 0;
};

// The explicit serial-staggered predictor-corrector (docs/design.md, "Explicit").
class SerialStaggeredScheme final : public CouplingScheme {
 public:
  StepResult advance(Participants& participants, int64_t step, const StepControl& order) override;
  // Nothing carries over between steps and no step fails: nothing to keep, undo or report.
  void commit(const InterfaceState&) override {}
  void abandon_step() override {}
  void save(io::CheckpointWriter&) const override {}
  void print_statistics(long long) const override {}
};

// The case's scheme: implicit with a coupling.iterations block, else serial-staggered.
// `initial` is the structure's SETUP state (t^n of the first step), `dimension` the run's;
// `restart_checkpoint` (non-empty) is the coupler's checkpoint to take the scheme's state from.
std::unique_ptr<CouplingScheme> make_coupling_scheme(const casefile::CouplingSection& section,
                                                     const InterfaceState& initial, int dimension,
                                                     LoadKind load_kind,
                                                     const std::string& restart_checkpoint);

}  // namespace ffsi::coupling
