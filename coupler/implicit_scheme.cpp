#include "implicit_scheme.hpp"

#include <algorithm>
#include <cstdio>

#include "ffsi/coupling/messages.hpp"
#include "ffsi/io/checkpoint.hpp"
#include "interface_vector.hpp"

namespace ffsi::coupling {

namespace {
AccelerationSettings acceleration_settings(const ImplicitScheme::Iterations& it) {
  AccelerationSettings a;
  a.kind = it.acceleration() == ImplicitScheme::Iterations::CONSTANT ? AccelerationKind::kConstant
           : it.acceleration() == ImplicitScheme::Iterations::AITKEN ? AccelerationKind::kAitken
                                                                     : AccelerationKind::kIqnIls;
  a.relaxation = it.relaxation();
  a.reuse_steps = it.reuse_steps();
  a.filter = it.filter();
  return a;
}
}  // namespace

ImplicitScheme::ImplicitScheme(const Iterations& settings, InterfaceState initial, int dimension,
                               LoadKind load_kind)
    : settings_(settings),
      dimension_(dimension),
      load_kind_(load_kind),
      convergence_(settings.tolerance()),
      committed_(std::move(initial)),
      accelerator_(std::make_unique<Accelerator>(
          acceleration_settings(settings),
          std::size_t(committed_.position_size() + committed_.velocity_size()))) {}

void ImplicitScheme::restore(const std::string& path) {
  try {
    io::CheckpointReader r(path);
    std::vector<double> a, f;
    r.get("accelerator", a);
    accelerator_->restore(a);
    r.get("last_loads", f);
    last_loads_.Clear();
    last_loads_.set_kind(load_kind_);
    for (double v : f) last_loads_.add_force(v);
  } catch (const std::exception& e) {
    throw CouplingError(std::string("coupler: cannot restart the coupling iterations: ") +
                        e.what());
  }
}

void ImplicitScheme::save(io::CheckpointWriter& checkpoint) const {
  // The accelerator's history from earlier steps (IQN-ILS columns, Aitken's factor) shapes the
  // next steps: without it a restart would not be bit-identical.
  checkpoint.put("accelerator", accelerator_->state());
  checkpoint.put("last_loads",
                 std::vector<double>(last_loads_.force().begin(), last_loads_.force().end()));
}

InterfaceState ImplicitScheme::predict(Participants& participants, const StepControl& order) {
  // After its first step the fluid answers PREDICT without running its predictor, and the
  // structure predicts from the loads of the last step's last iteration instead.
  InterfaceLoads at_start = participants.fluid_stage(PREDICT, order, nullptr);
  if (last_loads_.force_size() > 0) {
    at_start = last_loads_;
    at_start.set_time(order.time());
  }
  return participants.structure_stage(PREDICT, order, std::move(at_start));
}

StepResult ImplicitScheme::advance(Participants& participants, int64_t step,
                                   const StepControl& order) {
  const double t = order.time(), dt = order.dt();
  const InterfaceState predicted = predict(participants, order);
  convergence_.begin_step(interface_vector(committed_, dt));
  InterfaceState trial = extrapolated_end(committed_, predicted, t + dt, dimension_);
  accelerator_->begin_step();
  step_start_accelerator_.reset();
  for (uint32_t k = 0;; ++k) {
    // The fluid repeats its step with the wall moving from the committed to the trial end
    // state; the structure repeats its step from t^n under the loads the fluid answers.
    StepControl iteration = order;
    iteration.set_iteration(k);
    InterfaceLoads loads = participants.fluid_stage(CORRECT, iteration, &trial);
    InterfaceState out = participants.structure_stage(CORRECT, iteration, loads);
    const std::vector<double> z_in = interface_vector(trial, dt), z_out = interface_vector(out, dt);
    const bool converged = convergence_.measure(z_in, z_out);
    if (converged || convergence_.iterations() >= settings_.max_iterations())
      return end_iterations(converged, z_in, z_out, std::move(loads), std::move(out), step, t);
    if (convergence_.stalled()) restart_accelerator(step, z_in.size());
    trial = state_of(accelerator_->next(z_in, z_out), dt, out, t + dt, dimension_);
  }
}

StepResult ImplicitScheme::end_iterations(bool converged, const std::vector<double>& input,
                                          const std::vector<double>& output, InterfaceLoads loads,
                                          InterfaceState end, int64_t step, double time) {
  const int iterations = convergence_.iterations();
  iterations_total_ += iterations;
  iterations_max_ = std::max(iterations_max_, iterations);
  if (converged) {
    // The converged pair is one more secant of this step's map: filed for the next steps.
    (void)accelerator_->next(input, output);
    accelerator_->end_step();
    last_loads_ = std::move(loads);
    return {std::move(end), {}, iterations, convergence_.residual()};
  }
  std::string failure = convergence_.non_convergence(step, time);
  if (settings_.on_non_convergence() == Iterations::ACCEPT) {
    // The step's columns describe a map the accelerator failed on: not kept for reuse.
    std::fprintf(stderr, "coupler: warning: %s; the last iterate is committed\n", failure.c_str());
    ++unconverged_steps_;
    last_loads_ = std::move(loads);
    return {std::move(end), {}, iterations, convergence_.residual()};
  }
  return {committed_, std::move(failure), iterations, convergence_.residual()};
}

void ImplicitScheme::restart_accelerator(int64_t step, std::size_t size) {
  auto fresh = std::make_unique<Accelerator>(accelerator_->settings(), size);
  if (!step_start_accelerator_) step_start_accelerator_ = std::move(accelerator_);
  accelerator_ = std::move(fresh);
  accelerator_->begin_step();
  ++accelerator_restarts_;
  std::fprintf(stderr,
               "coupler: step %lld: the iterations stalled (residual %.3g after %d correctors); "
               "accelerator restarted\n",
               (long long)step, convergence_.residual(), convergence_.iterations());
}

void ImplicitScheme::abandon_step() {
  if (step_start_accelerator_) accelerator_ = std::move(step_start_accelerator_);
  accelerator_->abandon_step();
}

void ImplicitScheme::print_statistics(long long steps) const {
  std::fprintf(stderr,
               "coupler: correctors per step: mean %.3f, max %d (%lld steps, %lld committed "
               "without converging, %lld accelerator restarts)\n",
               double(iterations_total_) / double(steps), iterations_max_, steps,
               unconverged_steps_, accelerator_restarts_);
}

}  // namespace ffsi::coupling
