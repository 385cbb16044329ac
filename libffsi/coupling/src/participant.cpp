#include "ffsi/coupling/participant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "ffsi/coupling/config.hpp"
#include "ffsi/coupling/poll.hpp"
#include "ffsi/coupling/security.hpp"

namespace ffsi::coupling {

using Clock = std::chrono::steady_clock;

namespace {
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

Participant::Participant(ParticipantConfig cfg)
    : cfg_(std::move(cfg)),
      ctx_(1),
      sock_(ctx_, zmq::socket_type::dealer),
      stamper_(cfg_.role, cfg_.run_id) {
  if (cfg_.role != FLUID && cfg_.role != STRUCTURE)
    throw std::invalid_argument("Participant: role must be FLUID or STRUCTURE");
  if (cfg_.run_id.empty()) throw std::invalid_argument("Participant: empty run id");
  if (cfg_.dimension != 2 && cfg_.dimension != 3)
    throw std::invalid_argument("Participant: dimension must be 2 or 3, got " +
                                std::to_string(cfg_.dimension));
  // Linger so that a final Error or acknowledgement still leaves after close().
  sock_.set(zmq::sockopt::linger, 2000);
  // Refuse absurd frames before allocating them (hostile or corrupt peers).
  sock_.set(zmq::sockopt::maxmsgsize, kMaxMessageBytes);
  const bool curve = !cfg_.curve_server_key.empty();
  if (curve != !cfg_.curve_public_key.empty() || curve != !cfg_.curve_secret_key.empty())
    throw std::invalid_argument(
        "Participant: CURVE needs the server key, our public key and our secret key together");
  // Defence in depth: a solver that builds its config by hand must not go onto the network
  // in clear text either (participant_config() already refuses this with the same words).
  if (!curve && cfg_.endpoint.rfind("tcp://", 0) == 0 && !is_loopback_tcp(cfg_.endpoint))
    throw CouplingError(std::string(role_name(cfg_.role)) + ": endpoint '" + cfg_.endpoint +
                        "' is not loopback and no CURVE keys are configured "
                        "(docs/security.md: ffsi-keygen, coupling.key_dir / FFSI_KEY_DIR)");
  if (curve) {
    try {
      sock_.set(zmq::sockopt::curve_serverkey, cfg_.curve_server_key);
      sock_.set(zmq::sockopt::curve_publickey, cfg_.curve_public_key);
      sock_.set(zmq::sockopt::curve_secretkey, cfg_.curve_secret_key);
    } catch (const zmq::error_t& e) {
      throw CouplingError(std::string(role_name(cfg_.role)) + ": bad CURVE key: " + e.what());
    }
  }
  try {
    sock_.connect(cfg_.endpoint);
  } catch (const zmq::error_t& e) {
    throw CouplingError(std::string(role_name(cfg_.role)) + ": cannot connect to coupler at '" +
                        cfg_.endpoint + "': " + e.what());
  }
  started_ = last_sent_ = last_heard_ = Clock::now();
}

Participant::~Participant() {
  hb_stop_ = true;
  if (hb_thread_.joinable()) hb_thread_.join();
}

void Participant::send(Envelope& e, int64_t step, Stage stage, bool dontwait) {
  stamper_.stamp(e, step, stage);
  std::string bytes = serialize(e);
  for (;;) {
    try {
      sock_.send(zmq::buffer(bytes), dontwait ? zmq::send_flags::dontwait : zmq::send_flags::none);
      break;
    } catch (const zmq::error_t& err) {
      // A handled signal interrupted a blocking send (nothing was queued): send again.
      if (err.num() != EINTR) throw;
    }
  }
  last_sent_ = Clock::now();
}

Envelope Participant::receive(double timeout_s, const char* waiting_for) {
  for (;;) {
    double silent = seconds_since(last_heard_);
    double limit = timeout_s;
    if (silent > limit) {
      // Nothing queued for a dead coupler will ever leave: do not linger on it at close (the
      // 2 s linger would delay this process' exit past the heartbeat limit).
      sock_.set(zmq::sockopt::linger, 0);
      throw CouplingError(std::string(role_name(cfg_.role)) + ": coupler silent for " +
                          std::to_string(silent) + " s (limit " + std::to_string(limit) +
                          " s) while waiting for " + waiting_for +
                          ": the coupler died, hung or is unreachable at " + cfg_.endpoint);
    }
    if (seconds_since(last_sent_) >= hb_interval_) {
      Envelope hb;
      hb.mutable_heartbeat()->set_wall_time(seconds_since(started_));
      send(hb, step_, stage_, true);
    }
    zmq::pollitem_t item{sock_.handle(), 0, ZMQ_POLLIN, 0};
    double wait = std::min(hb_interval_, limit - silent);
    poll_retrying(&item, 1, std::chrono::milliseconds(std::max(1, int(wait * 1000))));
    if (!(item.revents & ZMQ_POLLIN)) continue;
    zmq::message_t msg;
    if (!sock_.recv(msg, zmq::recv_flags::dontwait)) continue;
    Envelope e;
    auto bad = decode(msg.data(), msg.size(), cfg_.run_id, e, &last_seq_);
    if (!bad && e.sender() != COUPLER)
      bad = std::string("sender is ") + role_name(e.sender()) +
            ", only the coupler talks to participants";
    if (bad) {
      // Rejected, not fatal: log it, tell the sender, keep waiting for a valid message.
      std::fprintf(stderr, "%s: rejected a message: %s\n", role_name(cfg_.role), bad->c_str());
      Envelope err;
      err.mutable_error()->set_reason(*bad);
      err.mutable_error()->set_about(COUPLER);
      send(err, step_, stage_, true);
      continue;
    }
    last_heard_ = Clock::now();
    if (e.has_heartbeat()) continue;
    if (e.has_error() && e.error().fatal())
      // The run is over and the coupler is leaving: heartbeats still queued for it must not
      // hold this process at close for the 2 s linger.
      sock_.set(zmq::sockopt::linger, 0);
    if (e.has_error())
      throw CouplingError(std::string(role_name(cfg_.role)) + ": coupler " +
                          (e.error().fatal() ? "ended the run" : "rejected our message") + ": " +
                          e.error().reason());
    return e;
  }
}

Envelope Participant::receive_expected(Envelope::BodyCase body, int64_t step, Stage stage) {
  return receive_expected(body, step, stage, body, stage);
}

Envelope Participant::receive_expected(Envelope::BodyCase body, int64_t step, Stage stage,
                                       Envelope::BodyCase alt_body, Stage alt_stage) {
  for (;;) {
    Envelope e = receive(hb_timeout_, body_name(body).c_str());
    auto bad = check_expected(e, body, step, stage);
    if (bad && (alt_body != body || alt_stage != stage) &&
        !check_expected(e, alt_body, step, alt_stage))
      bad.reset();
    else if (bad && (alt_body != body || alt_stage != stage))
      *bad += " (or " + body_name(alt_body) + " at stage " + stage_name(alt_stage) + ")";
    if (bad) {
      std::fprintf(stderr, "%s: rejected a message: %s\n", role_name(cfg_.role), bad->c_str());
      Envelope err;
      err.mutable_error()->set_reason(*bad);
      err.mutable_error()->set_about(COUPLER);
      send(err, step_, stage_, true);
      continue;
    }
    return e;
  }
}

void Participant::handshake(uint64_t count) {
  Envelope e;
  auto* h = e.mutable_handshake();
  h->set_role(cfg_.role);
  h->set_protocol_version(kProtocolVersion);
  h->set_run_id(cfg_.run_id);
  for (const auto& c : cfg_.capabilities) h->add_capabilities(c);
  h->set_interface_count(count);
  h->set_dimension(cfg_.dimension);
  h->set_program(cfg_.program);
  send(e, 0, SETUP);
  // The coupler may not be up yet: ZeroMQ queues the handshake until it is; wait as configured.
  last_heard_ = Clock::now();
  Envelope r = receive(cfg_.connect_timeout, "the handshake reply");
  if (!r.has_handshake_reply())
    throw CouplingError(std::string(role_name(cfg_.role)) + ": expected handshake_reply, got " +
                        body_name(r.body_case()));
  const auto& rep = r.handshake_reply();
  if (!rep.accepted())
    throw CouplingError(std::string(role_name(cfg_.role)) +
                        ": coupler refused the handshake: " + rep.reason());
  hb_interval_ = rep.heartbeat_interval() > 0 ? rep.heartbeat_interval() : hb_interval_;
  hb_timeout_ = rep.heartbeat_timeout() > 0 ? rep.heartbeat_timeout() : hb_timeout_;
  load_kind_ = rep.load_kind();
  implicit_ = rep.implicit_coupling();
  hb_thread_ = std::thread([this] { heartbeat_loop(); });
}

const InterfaceDefinition& Participant::initialize_fluid(double dt_proposal) {
  std::lock_guard<std::mutex> lock(mu_);
  if (cfg_.role != FLUID) throw std::logic_error("initialize_fluid on a structure participant");
  handshake(0);
  Envelope d = receive_expected(Envelope::kInterfaceDefinition, 0, SETUP);
  count_ = d.interface_definition().id_size();
  if (auto bad = check_definition(d.interface_definition(), count_, cfg_.dimension))
    throw CouplingError("fluid: invalid interface definition from the coupler: " + *bad);
  def_ = d.interface_definition();
  Envelope s = receive_expected(Envelope::kInterfaceState, 0, SETUP);
  if (auto bad = check_state(s.interface_state(), count_, cfg_.dimension))
    throw CouplingError("fluid: invalid initial interface state: " + *bad);
  state_ = s.interface_state();
  Envelope p;
  p.mutable_dt_proposal()->set_dt(dt_proposal);
  send(p, 0, SETUP);
  step_ = cfg_.resume_step;
  return def_;
}

void Participant::initialize_structure(const InterfaceDefinition& def, const InterfaceState& state0,
                                       double dt_proposal) {
  std::lock_guard<std::mutex> lock(mu_);
  if (cfg_.role != STRUCTURE) throw std::logic_error("initialize_structure on a fluid participant");
  count_ = def.id_size();
  if (count_ == 0) throw std::invalid_argument("structure: interface has no particles");
  if (auto bad = check_definition(def, count_, cfg_.dimension))
    throw std::invalid_argument("structure: interface definition: " + *bad);
  if (auto bad = check_state(state0, count_, cfg_.dimension))
    throw std::invalid_argument("structure: initial state: " + *bad);
  handshake(count_);
  Envelope d;
  *d.mutable_interface_definition() = def;
  send(d, 0, SETUP);
  Envelope s;
  *s.mutable_interface_state() = state0;
  send(s, 0, SETUP);
  Envelope p;
  p.mutable_dt_proposal()->set_dt(dt_proposal);
  send(p, 0, SETUP);
  step_ = cfg_.resume_step;
}

Command Participant::next() {
  std::lock_guard<std::mutex> lock(mu_);
  if (count_ == 0) throw std::logic_error("Participant::next before initialize");
  // The stage sequence is fixed: PREDICT, CORRECT, COMMIT, PREDICT of the next step, ...;
  // coupled implicitly, CORRECT may come again before the COMMIT: the stamp of the first
  // message after a CORRECT tells which.
  int64_t step = (stage_ == SETUP || stage_ == COMMIT) ? step_ + 1 : step_;
  Stage stage = (stage_ == SETUP || stage_ == COMMIT) ? PREDICT
                : stage_ == PREDICT                   ? CORRECT
                                                      : COMMIT;
  const bool maybe_again = implicit_ && stage_ == CORRECT;
  bool fluid = cfg_.role == FLUID;
  if (fluid && stage != PREDICT) {
    // After a CORRECT of an implicit run: the COMMIT's state or, stamped CORRECT, the next
    // iteration's trial end-of-step state (protocol.md).
    Envelope s = maybe_again ? receive_expected(Envelope::kInterfaceState, step, COMMIT,
                                                Envelope::kInterfaceState, CORRECT)
                             : receive_expected(Envelope::kInterfaceState, step, stage);
    if (auto bad = check_state(s.interface_state(), count_, cfg_.dimension))
      refuse("fluid: invalid interface state: " + *bad);
    state_ = s.interface_state();
    stage = s.stage();
  }
  if (!fluid && stage != COMMIT) {
    Envelope l = receive_expected(Envelope::kInterfaceLoads, step, stage);
    if (auto bad = check_loads(l.interface_loads(), count_, cfg_.dimension, load_kind_))
      refuse("structure: invalid interface loads: " + *bad);
    loads_ = l.interface_loads();
  }
  if (!fluid && maybe_again) {
    // Loads stamped CORRECT (another iteration) or the COMMIT's order.
    Envelope e =
        receive_expected(Envelope::kStepControl, step, COMMIT, Envelope::kInterfaceLoads, CORRECT);
    if (e.has_interface_loads()) {
      if (auto bad = check_loads(e.interface_loads(), count_, cfg_.dimension, load_kind_))
        refuse("structure: invalid interface loads: " + *bad);
      loads_ = e.interface_loads();
      stage = CORRECT;
    } else {
      return command_from(e, step, COMMIT);
    }
  }
  Envelope c = receive_expected(Envelope::kStepControl, step, stage);
  return command_from(c, step, stage);
}

void Participant::refuse(const std::string& why) {
  // Told before the throw: the coupler then ends the run at once with this reason instead of
  // waiting for the heartbeat limit of a participant that has left.
  Envelope err;
  err.mutable_error()->set_reason(why);
  err.mutable_error()->set_about(COUPLER);
  send(err, step_, stage_, true);
  throw CouplingError(why);
}

Command Participant::command_from(const Envelope& c, int64_t step, Stage stage) {
  const auto& sc = c.step_control();
  if (!(sc.dt() > 0) || !std::isfinite(sc.dt()))
    refuse(std::string(role_name(cfg_.role)) + ": step_control.dt = " + std::to_string(sc.dt()) +
           " is not a positive step");
  step_ = step;
  stage_ = stage;
  Command cmd;
  cmd.stage = stage;
  cmd.step = step;
  cmd.time = sc.time();
  cmd.dt = sc.dt();
  cmd.write_output = sc.write_output();
  cmd.write_checkpoint = sc.write_checkpoint();
  cmd.stop = sc.stop();
  cmd.stop_reason = sc.stop_reason();
  cmd.iteration = static_cast<int>(sc.iteration());
  if (cmd.iteration != 0 && (stage != CORRECT || !implicit_))
    refuse(std::string(role_name(cfg_.role)) +
           ": step_control.iteration = " + std::to_string(cmd.iteration) + " in a " +
           stage_name(stage) + (implicit_ ? " order" : " order of an explicitly coupled run"));
  cmd.abandon_step = sc.abandon_step();
  if (cmd.abandon_step) {
    const auto& caps = cfg_.capabilities;
    const char* why = stage != COMMIT ? "only a COMMIT can abandon the step"
                      : !cmd.stop     ? "an abandoned step must stop the run"
                      : !implicit_    ? "the run is coupled explicitly"
                      : std::find(caps.begin(), caps.end(), kAbandonStepCapability) == caps.end()
                          ? "this participant did not announce coupling.abandon_step"
                          : nullptr;
    if (why)
      refuse(std::string(role_name(cfg_.role)) + ": step_control.abandon_step in a " +
             stage_name(stage) + " order: " + why);
  }
  return cmd;
}

void Participant::send_loads(InterfaceLoads loads) {
  std::lock_guard<std::mutex> lock(mu_);
  if (cfg_.role != FLUID || (stage_ != PREDICT && stage_ != CORRECT))
    throw std::logic_error("send_loads: only the fluid, after PREDICT or CORRECT");
  loads.set_kind(load_kind_);
  if (auto bad = check_loads(loads, count_, cfg_.dimension, load_kind_))
    throw std::invalid_argument("send_loads: " + *bad);
  Envelope e;
  *e.mutable_interface_loads() = std::move(loads);
  send(e, step_, stage_);
}

void Participant::send_state(const InterfaceState& state) {
  std::lock_guard<std::mutex> lock(mu_);
  if (cfg_.role != STRUCTURE || (stage_ != PREDICT && stage_ != CORRECT))
    throw std::logic_error("send_state: only the structure, after PREDICT or CORRECT");
  if (auto bad = check_state(state, count_, cfg_.dimension))
    throw std::invalid_argument("send_state: " + *bad);
  Envelope e;
  *e.mutable_interface_state() = state;
  send(e, step_, stage_);
}

void Participant::committed(double dt_proposal) {
  std::lock_guard<std::mutex> lock(mu_);
  if (stage_ != COMMIT) throw std::logic_error("committed: only after a COMMIT command");
  if (!(dt_proposal > 0)) throw std::invalid_argument("committed: dt proposal must be > 0");
  Envelope p;
  p.mutable_dt_proposal()->set_dt(dt_proposal);
  send(p, step_, COMMIT);
}

void Participant::abort(const std::string& reason) {
  std::lock_guard<std::mutex> lock(mu_);
  Envelope e;
  e.mutable_error()->set_fatal(true);
  e.mutable_error()->set_reason(std::string(role_name(cfg_.role)) + " failed: " + reason);
  e.mutable_error()->set_about(cfg_.role);
  try {
    send(e, step_, stage_, true);
  } catch (const zmq::error_t&) {
    // Nothing more to do: the coupler will see us fall silent.
  }
  finalized_ = true;
}

void Participant::finalize() {
  hb_stop_ = true;
  if (hb_thread_.joinable()) hb_thread_.join();
  std::lock_guard<std::mutex> lock(mu_);
  finalized_ = true;
  sock_.close();
}

void Participant::heartbeat_loop() {
  while (!hb_stop_) {
    std::this_thread::sleep_for(std::chrono::duration<double>(hb_interval_ / 4));
    std::unique_lock<std::mutex> lock(mu_, std::try_to_lock);
    // Locked by the main thread = it is inside the library and heartbeats itself.
    if (!lock.owns_lock() || finalized_) continue;
    if (seconds_since(last_sent_) < hb_interval_) continue;
    Envelope hb;
    hb.mutable_heartbeat()->set_wall_time(seconds_since(started_));
    try {
      send(hb, step_, stage_, true);
    } catch (const zmq::error_t&) {
    }
  }
}

}  // namespace ffsi::coupling
