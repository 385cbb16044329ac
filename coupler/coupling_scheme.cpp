#include "coupling_scheme.hpp"

#include "implicit_scheme.hpp"

namespace ffsi::coupling {

StepResult SerialStaggeredScheme::advance(Participants& participants, int64_t,
                                          const StepControl& order) {
  // PREDICT: the fluid's loads at t^n take the structure to t^n + dt/2.
  InterfaceLoads at_start = participants.fluid_stage(PREDICT, order, nullptr);
  const InterfaceState predicted =
      participants.structure_stage(PREDICT, order, std::move(at_start));
  // CORRECT: the fluid completes its step with the wall at the mid-step state; its loads take
  // the structure from t^n to t^n + dt.
  InterfaceLoads mid_step = participants.fluid_stage(CORRECT, order, &predicted);
  StepResult result;
  result.commit_state = participants.structure_stage(CORRECT, order, std::move(mid_step));
  return result;
}

std::unique_ptr<CouplingScheme> make_coupling_scheme(const casefile::CouplingSection& section,
                                                     const InterfaceState& initial, int dimension,
                                                     LoadKind load_kind,
                                                     const std::string& restart_checkpoint) {
  if (!section.has_iterations()) return std::make_unique<SerialStaggeredScheme>();
  auto scheme =
      std::make_unique<ImplicitScheme>(section.iterations(), initial, dimension, load_kind);
  if (!restart_checkpoint.empty()) scheme->restore(restart_checkpoint);
  return scheme;
}

}  // namespace ffsi::coupling
