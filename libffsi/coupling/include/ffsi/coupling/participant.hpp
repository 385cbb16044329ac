// A coupled solver's view of the run: connect, hand over / learn the interface, then obey the
// coupler stage by stage (docs/design.md, "The participant API"). Sockets, messages, checks and
// heartbeats stay inside.
//
// Fluid main loop:                         Structure main loop:
//   Participant p(cfg);                      Participant p(cfg);
//   auto& def = p.initialize_fluid(dt0);     p.initialize_structure(def, state0, dt0);
//   for (;;) {                               for (;;) {
//     Command c = p.next();                    Command c = p.next();
//     if (c.stage == COMMIT) {                 if (c.stage == COMMIT) {
//       commit(); write if c.write_output;       commit(); write if c.write_output;
//       p.committed(my_dt());                    p.committed(my_dt());
//       if (c.stop) break; continue; }           if (c.stop) break; continue; }
//     wall = p.state();  // see state()         restore committed state (t^n);
//     PREDICT: predict to t^n + dt/2;          apply p.loads(); advance to c.target_time();
//     CORRECT: complete the step (implicit:    p.send_state(state); }
//       repeat it from t^n, wall moving to
//       the trial end state); compute loads;
//     p.send_loads(loads); }
//   p.finalize();                            p.finalize();
// (A COMMIT with c.abandon_step: go back to t^n instead of committing; see Command.)
//
// Every failure that ends the run (dead or silent coupler, fatal Error, refused handshake)
// throws CouplingError naming the peer; the solver should flush its output and exit nonzero.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "ffsi/coupling/messages.hpp"

namespace ffsi::coupling {

struct ParticipantConfig {
  Role role = ROLE_UNSPECIFIED;  // FLUID or STRUCTURE
  std::string endpoint;          // e.g. ipc:///tmp/x.sock or tcp://host:5570
  std::string run_id;
  uint32_t dimension = 2;
  std::string program = "ffsi participant";
  std::vector<std::string> capabilities;
  // Restart: the coupled step the participant's state belongs to; after SETUP the first
  // PREDICT is then of step resume_step + 1 (SETUP itself is always step 0).
  int64_t resume_step = 0;
  // Until the HandshakeReply brings the run's values: how long to wait for it.
  double connect_timeout = 30;  // s
  // CURVE (docs/security.md): all three set = encrypted, authenticated connection. Required
  // (the constructor refuses without them) when `endpoint` is tcp and not loopback. Filled by
  // participant_config() (config.hpp) from the case's key directory.
  std::string curve_server_key;                    // the coupler's public key, Z85
  std::string curve_public_key, curve_secret_key;  // this participant's pair, Z85
};

struct Command {
  Stage stage = SETUP;
  int64_t step = 0;
  double time = 0;  // t^n, the committed time the stage starts from
  double dt = 0;
  bool write_output = false, write_checkpoint = false, stop = false;
  std::string stop_reason;
  // CORRECT of an implicitly coupled run: 0 first, k > 0 = the k-th repetition. Every iteration
  // starts again from the committed state t^n, in both participants: the fluid repeats its
  // predictor and corrector, the structure its advance over dt.
  int iteration = 0;
  // COMMIT only (with stop): the step did not converge; go back to t^n instead of committing,
  // and write the checkpoint of step - 1 if write_checkpoint (kAbandonStepCapability).
  bool abandon_step = false;
  // Where this stage ends: t^n + dt/2 (PREDICT) or t^n + dt (CORRECT, COMMIT).
  double target_time() const { return stage == PREDICT ? time + 0.5 * dt : time + dt; }
};

class Participant {
 public:
  explicit Participant(ParticipantConfig cfg);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // FLUID: handshake, receive the interface definition and its state at t^0, propose dt.
  const InterfaceDefinition& initialize_fluid(double dt_proposal);
  // STRUCTURE: handshake (N = def.id_size()), send the definition and state at t^0, propose dt.
  void initialize_structure(const InterfaceDefinition& def, const InterfaceState& state0,
                            double dt_proposal);

  // Blocks until the coupler orders the next stage (checked against the stage sequence).
  Command next();
  // FLUID: the latest wall state (t^n for PREDICT, t^n+dt/2 for CORRECT, t^{n+1} at COMMIT; in
  // an implicitly coupled run's CORRECT, the trial state at t^{n+1}: docs/protocol.md).
  const InterfaceState& state() const { return state_; }
  // The coupler's HandshakeReply said this run couples implicitly (needs kImplicitCapability).
  bool implicit_coupling() const { return implicit_; }
  // STRUCTURE: the loads for the current PREDICT/CORRECT stage.
  const InterfaceLoads& loads() const { return loads_; }
  // FLUID, after PREDICT/CORRECT. `kind` and `time` are filled in when left at their defaults.
  void send_loads(InterfaceLoads loads);
  // STRUCTURE, after PREDICT/CORRECT; state.time must be the stage's target time.
  void send_state(const InterfaceState& state);
  // After COMMIT (and after writing, if asked): acknowledges it and proposes the next dt
  // (+infinity when this solver has no limit).
  void committed(double dt_proposal);
  // Tells the coupler this solver failed (fatal), then closes. Use before exiting nonzero.
  void abort(const std::string& reason);
  void finalize();

  LoadKind load_kind() const { return load_kind_; }
  uint64_t interface_count() const { return count_; }
  double heartbeat_timeout() const { return hb_timeout_; }

 private:
  void handshake(uint64_t count);
  void send(Envelope& e, int64_t step, Stage stage, bool dontwait = false);
  // Receives the next non-heartbeat message from the coupler, rejecting bad ones.
  Envelope receive(double timeout_s, const char* waiting_for);
  Envelope receive_expected(Envelope::BodyCase body, int64_t step, Stage stage);
  // The same for a point where either of two stages may come (implicit coupling: after a
  // CORRECT, another CORRECT or the COMMIT).
  Envelope receive_expected(Envelope::BodyCase body, int64_t step, Stage stage,
                            Envelope::BodyCase alt_body, Stage alt_stage);
  // Refuses the coupler's last message: a non-fatal Error naming why, then CouplingError.
  [[noreturn]] void refuse(const std::string& why);
  // The Command of an accepted StepControl (its checks; the stage and step become current).
  Command command_from(const Envelope& c, int64_t step, Stage stage);
  void heartbeat_loop();

  ParticipantConfig cfg_;
  zmq::context_t ctx_;
  zmq::socket_t sock_;
  Stamper stamper_;
  // Held by the main thread for every library call; the heartbeat thread only sends while it
  // can take it, i.e. while the solver is computing outside the library.
  std::mutex mu_;
  std::thread hb_thread_;
  std::atomic<bool> hb_stop_{false};
  std::chrono::steady_clock::time_point last_sent_, last_heard_, started_;
  double hb_interval_ = 0.1, hb_timeout_ = 2.0;
  uint64_t last_seq_ = 0;
  uint64_t count_ = 0;
  LoadKind load_kind_ = PER_AREA;
  bool implicit_ = false;
  int64_t step_ = 0;
  Stage stage_ = SETUP;  // the last stage completed
  bool finalized_ = false;
  InterfaceDefinition def_;
  InterfaceState state_;
  InterfaceLoads loads_;
};

}  // namespace ffsi::coupling
