// The coupler: binds one ROUTER socket, admits one FLUID and one STRUCTURE participant, and runs
// the coupled steps, explicit or with coupling iterations (docs/design.md, "One coupled step";
// docs/protocol.md). Any dead, silent or failed peer aborts the run with a CouplingError naming
// it, after telling the survivor.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "ffsi/case.pb.h"
#include "ffsi/coupling/acceleration.hpp"
#include "ffsi/coupling/messages.hpp"
#include "ffsi/coupling/security.hpp"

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

class Coupler {
 public:
  explicit Coupler(CouplerOptions o);
  ~Coupler();
  // Runs to the end; returns normally on a clean stop, throws CouplingError on an abort (after
  // sending a fatal Error to every surviving peer, or after a step given up: abandon_step).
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
  Peer& peer(Role r) { return r == FLUID ? fluid_ : structure_; }
  void wait(std::vector<Expect*> ex, bool setup);
  // `user` = ZAP User-Id of the connection (the role of its CURVE key; "" without CURVE).
  void handle(const std::string& identity, const zmq::message_t& payload, const std::string& user,
              std::vector<Expect*>& ex);
  void handshake(const std::string& identity, const Envelope& e, const std::string& user);
  void zap_loop();
  void send_to(Peer& p, Envelope& e, int64_t step, Stage stage);
  void send_raw(const std::string& identity, const Envelope& e);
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
  // The fluid's loads answering the order of `stage` just sent to it.
  InterfaceLoads fluid_loads(Stage stage);
  // Loads, then the order `control` of `stage`, to the structure; its InterfaceState answer.
  InterfaceState structure_stage(InterfaceLoads loads, Envelope& control, Stage stage);
  // Implicit coupling: the iterations (CORRECT orders) of step_ until the interface residual
  // is below the case's tolerance (docs/protocol.md, "Implicit coupling"). `c` is the step's
  // StepControl, `predicted` the structure's predicted state (t^n + dt/2). The outcome is the
  // structure's last state at t + dt, or (on_non_convergence: STOP) why the step failed.
  struct StepOutcome {
    InterfaceState end;
    std::string failure;  // empty: commit `end`
  };
  StepOutcome iterate_step(Envelope& c, const InterfaceState& predicted, double t, double dt);
  // A step that did not converge: both participants go back to t^n and, where both can
  // (kAbandonStepCapability and checkpoints), write the checkpoint of step_ - 1 with the
  // coupler's; then the run ends naming `failure` and the state to resume from.
  [[noreturn]] void abandon_step(Envelope& c, const std::string& failure, double t,
                                 double next_write, double dt_f, double dt_s);
  // Restart: step_, t, next_write and the peers' last dt proposals from the checkpoint.
  void restore(double& t, double& next_write);
  void restore_accelerator();
  void write_checkpoint(double t, double next_write, double dt_f, double dt_s);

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
  double saved_dt_f_ = 0;  // the fluid's proposal at the checkpoint restarted from
  std::chrono::steady_clock::time_point last_checkpoint_;
  long long checkpoint_step_ = -1;  // the step of the last complete checkpoint (-1: none)
  const std::atomic<bool>* stop_requested_ = nullptr;  // run()'s flag (SIGINT / SIGTERM)
  // Implicit coupling only: the committed interface state t^n, the accelerator (its history
  // spans steps, so it is checkpointed), and the last step's correctors and residual.
  InterfaceState committed_;
  // Implicit: the loads of the last step's last iteration, the structure's next predictor's
  // (the fluid skips its own predictor then; in the checkpoint for a bit-identical restart).
  InterfaceLoads last_loads_;
  std::unique_ptr<Accelerator> accelerator_;
  // The step's accelerator when a stall restarted it mid-step (iterate_step): what a step given
  // up returns to.
  std::unique_ptr<Accelerator> step_start_accelerator_;
  int iterations_ = 1;
  double residual_ = 0;
  long long iterations_total_ = 0;
  int iterations_max_ = 0;
  long long unconverged_steps_ = 0;     // committed by on_non_convergence: ACCEPT
  long long accelerator_restarts_ = 0;  // after a stall (iterate_step)
};

}  // namespace ffsi::coupling
