// The coupler: binds one ROUTER socket, admits one FLUID and one STRUCTURE participant, and runs
// the coupled steps with the case's coupling scheme (docs/design.md, "One coupled step";
// docs/protocol.md). Any dead, silent or failed peer aborts the run with a CouplingError naming
// it, after telling the survivor.
//   coupler_run.cpp      Coupler::run: set-up, the step loop, the COMMIT, a step given up
//   coupler_restart.cpp  resuming from a checkpoint, the coupler's checkpoint file
//   coupler.cpp          the socket, CURVE's ZAP handler, sending, waiting, the stage exchanges
//   admission.cpp        handshakes, refusals, the end of a run
//   coupling_scheme.hpp  the schemes (serial-staggered, implicit_scheme.hpp), convergence.hpp
//   checkpoint_policy.hpp, step_log.hpp  when to checkpoint; coupling_steps.csv
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "checkpoint_policy.hpp"
#include "coupling_scheme.hpp"
#include "ffsi/case.pb.h"
#include "ffsi/coupling/messages.hpp"
#include "ffsi/coupling/security.hpp"
#include "step_log.hpp"

namespace ffsi::coupling {

struct CouplerOptions {
  std::string bind;  // endpoint to bind
  std::string run_id;
  std::string out_dir;        // where coupling_steps.csv goes ("" = nowhere)
  double end_time = 0;        // s
  double field_interval = 0;  // s, 0 = only the final state
  casefile::CouplingSection section;
  Security security;  // CURVE server key and the authorised participant keys
  // Checkpoints (docs/run-directory.md): DIR/coupler_<step>.h5 and DIR/manifest.json; "" = the
  // coupler orders none. restart_step >= 0 resumes from DIR/coupler_<restart_step>.h5.
  std::string checkpoint_dir;
  long long restart_step = -1;
  std::string case_hash;     // io::fnv1a_hex of the resolved case text, kept in the manifest
  std::string case_hash_v1;  // the same under restart_identity_v1: older checkpoints carry it
};

// The run ended because one of its participants was refused at the handshake (a contract
// mismatch: protocol version, dimension, interface size, restart step); ffsi-coupler exits 4.
class ParticipantRefused : public CouplingError {
 public:
  using CouplingError::CouplingError;
};

// The coupler is the Participants of its coupling scheme: the scheme orders the stages, the
// coupler sends, waits and watches.
class Coupler : private Participants {
 public:
  explicit Coupler(CouplerOptions o);
  ~Coupler();
  // Runs to the end; returns normally on a clean stop, throws CouplingError on an abort (after
  // sending a fatal Error to every surviving peer, or after a step given up: give_up_step).
  void run(const std::atomic<bool>& stop_requested);

 private:
  struct Peer {
    Role role;
    std::string identity;  // ZeroMQ routing id; empty = not connected yet
    std::chrono::steady_clock::time_point last_heard, last_sent;
    uint64_t last_seq = 0;
    uint64_t count = 0;
    std::string program;
    bool checkpoints = false;  // announced the "checkpoint" capability (writes its own)
    bool abandons = false;     // announced "coupling.abandon_step" (kAbandonStepCapability)
    bool told = false;         // has been told that the run was aborted
    // Why the last handshake naming this role but not this run's participant was refused.
    std::string refused_handshake;
  };
  struct Expect {
    Role role;
    Envelope::BodyCase body;
    int64_t step;
    Stage stage;
    Envelope got;
    bool done = false;
  };
  // The run's time: t^n of the next step, the next field output time and the participants'
  // last dt proposals (all in the coupler's checkpoint).
  struct RunTime {
    double t = 0;
    double next_write = 0;
    double dt_fluid = 0, dt_structure = 0;
  };
  struct DtProposals {
    double fluid, structure;
  };

  // coupler_run.cpp: one coupled step after another.
  // Before the first step: the restart, SETUP, the case's scheme, the checkpoint policy; the
  // coupling_steps.csv to write the steps into.
  StepLog set_up();
  // SETUP: the structure's interface to the fluid, both dt proposals; the structure's state.
  InterfaceState exchange_setup();
  // t^n and dt of the next step (the order of its PREDICT and CORRECT).
  StepControl next_step_order();
  // The COMMIT's order: output, checkpoint and stop flags for the step that ends at t + dt.
  StepControl commit_order(const StepControl& step_order);
  // The step ends in `end`: it goes to the fluid, then the COMMIT's order to both (send_commit);
  // with their answers (commit_answers) time_ moves on to t + dt and the new dt proposals.
  void commit_step(const InterfaceState& end, const StepControl& commit);
  void send_commit(const InterfaceState& end, const StepControl& order);
  DtProposals commit_answers();
  // A step that did not converge: both participants go back to t^n and, where both can
  // (kAbandonStepCapability and checkpoints), write the checkpoint of step_ - 1 with the
  // coupler's; then the run ends naming the failure and the state to resume from.
  [[noreturn]] void give_up_step(const StepControl& step_order, const StepResult& step);
  void print_end(const StepControl& commit) const;
  bool restarting() const { return o_.restart_step >= 0; }

  // coupler_restart.cpp: step_ and time_ from the checkpoint; the checks of a resumed run.
  void resume_from_checkpoint();
  void check_resumed_structure(const InterfaceState& setup_state);
  void write_checkpoint();

  // coupler.cpp: the connection.
  Peer& peer(Role r) { return r == FLUID ? fluid_ : structure_; }
  void wait(std::vector<Expect*> ex, bool setup);
  InterfaceLoads fluid_stage(Stage stage, const StepControl& order,
                             const InterfaceState* wall) override;
  InterfaceState structure_stage(Stage stage, const StepControl& order,
                                 InterfaceLoads loads) override;
  void send_order(Peer& p, const StepControl& order, Stage stage);
  void send_state(Peer& p, const InterfaceState& state, Stage stage);
  void zap_loop();
  void send_to(Peer& p, Envelope& e, int64_t step, Stage stage);
  void send_raw(const std::string& identity, const Envelope& e);

  // admission.cpp
  // `user` = ZAP User-Id of the connection (the role of its CURVE key; "" without CURVE).
  void handle(const std::string& identity, const zmq::message_t& payload, const std::string& user,
              std::vector<Expect*>& ex);
  void handshake(const std::string& identity, const Envelope& e, const std::string& user);
  // A non-fatal Error to `identity`; `about` = the refused sender's role, if known.
  void reject(const std::string& identity, const std::string& who, const std::string& reason,
              Role about);
  // Refuses a message of this run's participant `p` and ends the run naming it.
  [[noreturn]] void refuse_participant(Peer& p, const std::string& what, const std::string& reason);
  // Tells every participant (fatal Error; during SETUP also those that join late) and throws:
  // ParticipantRefused when `refused`, else CouplingError.
  [[noreturn]] void abort(const std::string& reason, Role about, bool refused = false);
  void tell_late_joiners(const std::string& reason);
  LoadKind load_kind() const;

  CouplerOptions o_;
  zmq::context_t ctx_;
  zmq::socket_t sock_;
  // ZAP handler (CURVE only): checks each connecting key against o_.security.authorised.
  zmq::socket_t zap_;
  zmq::socket_t monitor_;  // handshake failures that never reach ZAP (owned by the ZAP thread)
  std::thread zap_thread_;
  std::atomic<bool> zap_stop_{false};
  Stamper stamper_;
  Peer fluid_{FLUID}, structure_{STRUCTURE};
  uint32_t dimension_ = 0;
  std::chrono::steady_clock::time_point started_;
  int64_t step_ = 0;
  Stage stage_ = SETUP;
  const std::atomic<bool>* stop_requested_ = nullptr;  // run()'s flag (SIGINT / SIGTERM)
  RunTime time_;
  double saved_dt_fluid_ = 0;  // the fluid's proposal at the checkpoint restarted from
  CheckpointPolicy checkpoints_;
  std::unique_ptr<CouplingScheme> scheme_;
};

}  // namespace ffsi::coupling
