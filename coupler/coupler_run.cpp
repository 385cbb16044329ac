// Coupler::run: set-up, then one coupled step after another until end_time, coupling.max_steps
// or a stop signal (docs/design.md, "One coupled step" and "Time, output and stopping"). The
// coupler owns time and the COMMIT; the case's coupling scheme runs PREDICT and CORRECT.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "coupler.hpp"
#include "ffsi/io/checkpoint.hpp"
#include "step_log.hpp"

namespace ffsi::coupling {

using Clock = std::chrono::steady_clock;

namespace {
// How a run stopped by a step that did not converge goes on (restart_identity: these settings
// may change on restart).
constexpr const char* kResumeHint =
    "`ffsi run CASE --restart RUN_DIR` resumes from it, with coupling.iterations tolerance, "
    "max_iterations or on_non_convergence changed if wanted";
}  // namespace

void Coupler::run(const std::atomic<bool>& stop_requested) {
  stop_requested_ = &stop_requested;
  StepLog log = set_up();
  for (;;) {
    ++step_;
    const StepControl order = next_step_order();
    const auto started = Clock::now();
    StepResult step = scheme_->advance(*this, step_, order);
    if (!step.failure.empty()) give_up_step(order, step);
    const StepControl commit = commit_order(order);
    commit_step(step.commit_state, commit);
    log.row(step_, time_.t, order.dt(),
            std::chrono::duration<double, std::micro>(Clock::now() - started).count(),
            step.iterations, step.residual);
    if (commit.write_checkpoint()) write_checkpoint();
    std::printf("progress step=%lld t=%.9g dt=%.6g\n", (long long)step_, time_.t, order.dt());
    std::fflush(stdout);
    if (commit.stop()) return print_end(commit);
  }
}

StepLog Coupler::set_up() {
  time_.next_write = o_.field_interval;
  if (restarting()) resume_from_checkpoint();
  checkpoints_.start(restarting() ? o_.restart_step : -1);
  const InterfaceState setup_state = exchange_setup();
  scheme_ = make_coupling_scheme(
      o_.section, setup_state, int(dimension_), load_kind(),
      restarting() ? io::checkpoint_path(o_.checkpoint_dir, "coupler", o_.restart_step) : "");
  if (restarting()) check_resumed_structure(setup_state);
  StepLog log(o_.out_dir, restarting() ? step_ : -1);
  std::printf("coupler: run %s, end_time=%.9g, stage_timeout=%g s\n", o_.run_id.c_str(),
              o_.end_time, o_.section.stage_timeout());
  std::fflush(stdout);
  for (const Peer* p : {&fluid_, &structure_})
    checkpoints_.require_participant(role_name(p->role), p->program, p->checkpoints);
  return log;
}

InterfaceState Coupler::exchange_setup() {
  // The structure hands over its interface (in this order); both must have joined.
  Expect def{STRUCTURE, Envelope::kInterfaceDefinition, 0, SETUP};
  Expect state{STRUCTURE, Envelope::kInterfaceState, 0, SETUP};
  Expect structure_dt{STRUCTURE, Envelope::kDtProposal, 0, SETUP};
  wait({&def, &state, &structure_dt}, true);
  Envelope d;
  *d.mutable_interface_definition() = def.got.interface_definition();
  send_to(fluid_, d, 0, SETUP);
  Envelope x;
  *x.mutable_interface_state() = state.got.interface_state();
  send_to(fluid_, x, 0, SETUP);
  Expect fluid_dt{FLUID, Envelope::kDtProposal, 0, SETUP};
  wait({&fluid_dt}, true);
  time_.dt_fluid = fluid_dt.got.dt_proposal().dt();
  time_.dt_structure = structure_dt.got.dt_proposal().dt();
  return std::move(*state.got.mutable_interface_state());
}

StepControl Coupler::next_step_order() {
  const auto& s = o_.section;
  double dt = std::min(time_.dt_fluid, time_.dt_structure);
  if (s.max_dt() > 0) dt = std::min(dt, s.max_dt());
  if (!std::isfinite(dt))
    abort("no participant proposed a finite dt and coupling.max_dt is 0", COUPLER);
  // Land exactly on end_time instead of overshooting it.
  if (o_.end_time > 0 && time_.t + dt > o_.end_time) dt = o_.end_time - time_.t;
  StepControl order;
  order.set_time(time_.t);
  order.set_dt(dt);
  return order;
}

StepControl Coupler::commit_order(const StepControl& step_order) {
  const auto& s = o_.section;
  stage_ = COMMIT;
  const double t1 = step_order.time() + step_order.dt();
  const bool end = o_.end_time > 0 && t1 >= o_.end_time * (1 - 1e-12);
  const bool stop = end || (s.max_steps() > 0 && step_ >= s.max_steps()) || *stop_requested_;
  bool write = stop;
  if (o_.field_interval > 0 && t1 >= time_.next_write * (1 - 1e-12)) {
    write = true;
    while (time_.next_write <= t1 * (1 + 1e-12)) time_.next_write += o_.field_interval;
  }
  StepControl commit = step_order;
  commit.set_write_output(write);
  commit.set_write_checkpoint(checkpoints_.due(step_));
  commit.set_stop(stop);
  if (stop)
    commit.set_stop_reason(end                ? "end time reached"
                           : *stop_requested_ ? "stopped by signal"
                                              : "coupling.max_steps reached");
  return commit;
}

void Coupler::commit_step(const InterfaceState& end, const StepControl& commit) {
  scheme_->commit(end);
  send_commit(end, commit);
  // Said before the last answers arrive: a participant that dies from here on dies in its
  // final output or shutdown, and the other may already have finished with 0 (the fault
  // trials tell such a late kill from one mid-run by this line).
  if (commit.stop())
    std::fprintf(stderr, "coupler: step %lld: stop ordered (%s); waiting for the last answers\n",
                 (long long)step_, commit.stop_reason().c_str());
  const DtProposals proposed = commit_answers();
  time_.t += commit.dt();
  time_.dt_fluid = proposed.fluid;
  time_.dt_structure = proposed.structure;
}

void Coupler::send_commit(const InterfaceState& end, const StepControl& order) {
  send_state(fluid_, end, COMMIT);
  send_order(fluid_, order, COMMIT);
  send_order(structure_, order, COMMIT);
}

Coupler::DtProposals Coupler::commit_answers() {
  Expect fluid{FLUID, Envelope::kDtProposal, step_, COMMIT};
  Expect structure{STRUCTURE, Envelope::kDtProposal, step_, COMMIT};
  wait({&fluid, &structure}, false);
  return {fluid.got.dt_proposal().dt(), structure.got.dt_proposal().dt()};
}

void Coupler::give_up_step(const StepControl& step_order, const StepResult& step) {
  const bool can_write = !o_.checkpoint_dir.empty() && fluid_.checkpoints &&
                         structure_.checkpoints && fluid_.abandons && structure_.abandons;
  const long long last = checkpoints_.last_step();
  if (!can_write)
    abort(step.failure + (last >= 0 ? "; the last checkpoint is step " + std::to_string(last) +
                                          ": " + kResumeHint
                                    : std::string("; no checkpoint was written before this step "
                                                  "to resume from")),
          COUPLER);
  // The step is given up: both go back to t^n and write the checkpoint of step_ - 1 there,
  // before they answer (docs/protocol.md, "Implicit coupling").
  stage_ = COMMIT;
  StepControl abandon = step_order;
  abandon.set_abandon_step(true);
  abandon.set_write_output(false);
  abandon.set_write_checkpoint(true);
  abandon.set_stop(true);
  abandon.set_stop_reason(step.failure);
  send_commit(step.commit_state, abandon);
  std::fprintf(stderr, "coupler: step %lld abandoned; waiting for the state of step %lld\n",
               (long long)step_, (long long)step_ - 1);
  const double dt_fluid = commit_answers().fluid;
  if (dt_fluid != time_.dt_fluid)
    std::fprintf(stderr,
                 "coupler: warning: back at t=%.17g the fluid proposes dt=%.17g, at the commit "
                 "of step %lld it proposed %.17g: its state was not restored exactly\n",
                 time_.t, dt_fluid, (long long)step_ - 1, time_.dt_fluid);
  scheme_->abandon_step();
  --step_;
  write_checkpoint();
  // The participants were told by the order's stop_reason and have ended: no fatal Error.
  throw CouplingError("coupler: " + step.failure + "; the state of the last committed step " +
                      std::to_string(step_) + " is written: " + kResumeHint);
}

void Coupler::print_end(const StepControl& commit) const {
  scheme_->print_statistics(step_ - (restarting() ? o_.restart_step : 0));
  std::fprintf(stderr, "coupler: stopped at step %lld, t=%.9g: %s\n", (long long)step_, time_.t,
               commit.stop_reason().c_str());
}

}  // namespace ffsi::coupling
