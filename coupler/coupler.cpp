#include "coupler.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "ffsi/coupling/config.hpp"
#include "ffsi/coupling/poll.hpp"
#include "ffsi/io/atomic_file.hpp"
#include "ffsi/io/checkpoint.hpp"
#include "interface_vector.hpp"

namespace ffsi::coupling {

using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
// Restart: keeps the header and the first `rows` rows of coupling_steps.csv (one per step up
// to the checkpoint); a partial last line of a killed run is dropped.
void resume_csv(const std::string& path, const std::string& header, long long rows) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CouplingError("coupler: cannot resume " + path + ": missing");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.compare(0, header.size(), header) != 0)
    throw CouplingError("coupler: cannot resume " + path + ": its header is not " + header);
  std::size_t end = header.size();
  for (long long k = 0; k < rows; ++k) {
    const std::size_t nl = text.find('\n', end);
    if (nl == std::string::npos)
      throw CouplingError("coupler: cannot resume " + path + ": " + std::to_string(k) +
                          " complete rows, the checkpoint needs " + std::to_string(rows));
    end = nl + 1;
  }
  io::write_file_atomic(path, text.substr(0, end));
}

}  // namespace

Coupler::Coupler(CouplerOptions o)
    : o_(std::move(o)),
      ctx_(1),
      sock_(ctx_, zmq::socket_type::router),
      stamper_(COUPLER, o_.run_id) {
  // Sending to a vanished peer must fail loudly, not drop silently.
  sock_.set(zmq::sockopt::router_mandatory, 1);
  sock_.set(zmq::sockopt::linger, 2000);
  sock_.set(zmq::sockopt::maxmsgsize, kMaxMessageBytes);
  if (o_.security.curve) {
    // The ZAP handler must be bound before the first CURVE connection can arrive.
    zap_ = zmq::socket_t(ctx_, zmq::socket_type::rep);
    zap_.bind("inproc://zeromq.zap.01");
    // Peers that never reach ZAP (no CURVE at all, garbage handshakes) are seen only by the
    // socket monitor; the ZAP thread logs those too. ZAP refusals are logged by ZAP itself.
    if (zmq_socket_monitor(
            sock_.handle(), "inproc://ffsi-coupler-monitor",
            ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL) == 0) {
      monitor_ = zmq::socket_t(ctx_, zmq::socket_type::pair);
      monitor_.connect("inproc://ffsi-coupler-monitor");
    }
    zap_thread_ = std::thread([this] { zap_loop(); });
    sock_.set(zmq::sockopt::zap_domain, "ffsi");
    sock_.set(zmq::sockopt::curve_server, 1);
    sock_.set(zmq::sockopt::curve_secretkey, o_.security.own.secret_key);
    std::fprintf(stderr, "coupler: CURVE on (%s), %zu authorised keys from %s\n", o_.bind.c_str(),
                 o_.security.authorised.size(), o_.security.key_dir.c_str());
  }
  try {
    sock_.bind(o_.bind);
  } catch (const zmq::error_t& e) {
    // The destructor does not run for a half-built object: stop the ZAP thread here.
    zap_stop_ = true;
    if (zap_thread_.joinable()) zap_thread_.join();
    throw CouplingError("coupler: cannot bind '" + o_.bind + "': " + e.what());
  }
  started_ = Clock::now();
}

Coupler::~Coupler() {
  zap_stop_ = true;
  if (zap_thread_.joinable()) zap_thread_.join();
}

void Coupler::zap_loop() {
  // ZAP (RFC 27): one request per CURVE handshake. Frames: version, request id, domain, address,
  // routing id, mechanism, then (CURVE) the client's 32-byte public key. This thread owns zap_.
  while (!zap_stop_) {
    zmq::pollitem_t items[2] = {{zap_.handle(), 0, ZMQ_POLLIN, 0},
                                {monitor_.handle(), 0, ZMQ_POLLIN, 0}};
    poll_retrying(items, monitor_ ? 2 : 1, std::chrono::milliseconds(100));
    if (monitor_ && (items[1].revents & ZMQ_POLLIN)) {
      // Monitor event: frame 1 = uint16 event + uint32 value, frame 2 = endpoint. libzmq's v1
      // monitor names our bound endpoint, not the peer: that is all it can say here.
      zmq::message_t ev, where;
      if (monitor_.recv(ev, zmq::recv_flags::dontwait) && ev.more() &&
          monitor_.recv(where, zmq::recv_flags::dontwait) && ev.size() >= 6) {
        uint16_t event;
        uint32_t value;
        std::memcpy(&event, ev.data(), 2);
        std::memcpy(&value, static_cast<const char*>(ev.data()) + 2, 4);
        // NO_DETAIL carries an errno (a peer without CURVE typically ends as EPIPE here).
        std::string why = event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL
                              ? (value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH
                                     ? std::string("peer does not use CURVE")
                                     : "protocol error " + std::to_string(value))
                              : std::string(std::strerror(static_cast<int>(value)));
        std::fprintf(stderr,
                     "coupler: refused a connection on %s: security handshake failed (%s); "
                     "a peer without CURVE or with a malformed handshake\n",
                     where.to_string().c_str(), why.c_str());
      }
    }
    if (!(items[0].revents & ZMQ_POLLIN)) continue;
    std::vector<std::string> f;
    for (bool more = true; more && f.size() < 16;) {
      zmq::message_t m;
      if (!zap_.recv(m, zmq::recv_flags::dontwait)) break;
      f.push_back(m.to_string());
      more = m.more();
    }
    if (f.size() < 2) continue;  // not a ZAP request; nothing sensible to answer
    std::string code = "400", text = "malformed ZAP request", user;
    std::string address = f.size() > 3 ? f[3] : "?";
    if (f.size() >= 7 && f[0] == "1.0" && f[5] == "CURVE" && f[6].size() == 32) {
      char z85[41];
      zmq_z85_encode(z85, reinterpret_cast<const uint8_t*>(f[6].data()), 32);
      auto it = o_.security.authorised.find(z85);
      if (it != o_.security.authorised.end()) {
        code = "200", text = "OK", user = it->second;
      } else {
        text = "public key not authorised";
        std::fprintf(stderr,
                     "coupler: refused a CURVE connection from %s: public key %s is not "
                     "authorised (not in %s/fluid.pub or structure.pub)\n",
                     address.c_str(), z85, o_.security.key_dir.c_str());
      }
    } else {
      std::fprintf(stderr, "coupler: refused a connection from %s: %s (mechanism %s)\n",
                   address.c_str(), text.c_str(), f.size() > 5 ? f[5].c_str() : "?");
    }
    const std::string reply[] = {"1.0", f[1], code, text, user, ""};
    for (int i = 0; i < 6; ++i)
      zap_.send(zmq::buffer(reply[i]), i < 5 ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }
}

void Coupler::send_raw(const std::string& identity, const Envelope& e) {
  std::string bytes = serialize(e);
  try {
    sock_.send(zmq::buffer(identity), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    sock_.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  } catch (const zmq::error_t& err) {
    // EHOSTUNREACH: the peer's connection is gone. Its silence will be reported by wait().
    if (err.num() != EHOSTUNREACH) throw;
  }
}

void Coupler::send_to(Peer& p, Envelope& e, int64_t step, Stage stage) {
  stamper_.stamp(e, step, stage);
  send_raw(p.identity, e);
  p.last_sent = Clock::now();
}

void Coupler::wait(std::vector<Expect*> ex, bool setup) {
  const auto& s = o_.section;
  const auto ordered = Clock::now();
  for (;;) {
    bool both = !fluid_.identity.empty() && !structure_.identity.empty();
    if ((both || !setup) && std::all_of(ex.begin(), ex.end(), [](Expect* x) { return x->done; }))
      return;
    // Progress watchdog: heartbeats come from a participant's own thread, so a solver stuck in
    // its step still looks alive; only an answer to the order proves progress.
    if (!setup && since(ordered) > s.stage_timeout())
      for (Expect* x : ex)
        if (!x->done) {
          const Peer& p = peer(x->role);
          abort(std::string(role_name(x->role)) + " participant (" + p.program +
                    ") did not answer the " + stage_name(x->stage) + " order of step " +
                    std::to_string(x->step) +
                    " within coupling.stage_timeout = " + std::to_string(s.stage_timeout()) +
                    " s, although it still heartbeats: its solver is hung",
                x->role);
        }
    for (Peer* p : {&fluid_, &structure_}) {
      if (p->identity.empty()) {
        if (setup && since(started_) > s.connect_timeout()) {
          Peer& other = p == &fluid_ ? structure_ : fluid_;
          abort(std::string(role_name(p->role)) + " participant did not connect to " + o_.bind +
                    " within " + std::to_string(s.connect_timeout()) + " s (" +
                    role_name(other.role) +
                    (other.identity.empty() ? " missing too)" : " connected)") +
                    (p->refused_handshake.empty()
                         ? std::string()
                         : "; a " + std::string(role_name(p->role)) +
                               " handshake that is not this run's was refused: " +
                               p->refused_handshake),
                p->role);
        }
        continue;
      }
      if (since(p->last_heard) > s.heartbeat_timeout())
        abort(std::string(role_name(p->role)) + " participant (" + p->program + ") silent for " +
                  std::to_string(since(p->last_heard)) + " s, limit " +
                  std::to_string(s.heartbeat_timeout()) + " s: it died or hung",
              p->role);
      if (since(p->last_sent) >= s.heartbeat_interval()) {
        Envelope hb;
        hb.mutable_heartbeat()->set_wall_time(since(started_));
        send_to(*p, hb, step_, stage_);
      }
    }
    zmq::pollitem_t item{sock_.handle(), 0, ZMQ_POLLIN, 0};
    poll_retrying(&item, 1,
                  std::chrono::milliseconds(std::max(1, int(s.heartbeat_interval() * 500))));
    while (true) {
      zmq::message_t id, payload;
      if (!sock_.recv(id, zmq::recv_flags::dontwait)) break;
      if (!id.more()) continue;
      (void)sock_.recv(payload, zmq::recv_flags::dontwait);
      while (payload.more()) {
        // A multi-frame message is not part of the protocol; drain and refuse it.
        zmq::message_t extra;
        (void)sock_.recv(extra, zmq::recv_flags::dontwait);
        payload.move(extra);
        payload.rebuild(0);
      }
      // ZAP's User-Id: the role whose key this connection authenticated with (CURVE only).
      std::string user;
      if (o_.security.curve) {
        try {
          user = payload.gets("User-Id");
        } catch (const zmq::error_t&) {
        }
      }
      handle(id.to_string(), payload, user, ex);
    }
  }
}

void Coupler::restore(double& t, double& next_write) {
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
    t = r.header().time;
    next_write = r.attribute_double("next_write");
    saved_dt_f_ = r.attribute_double("dt_fluid");
  } catch (const std::runtime_error& e) {
    throw CouplingError(std::string("coupler: cannot restart: ") + e.what());
  }
  std::fprintf(stderr, "coupler: restarting from %s (step %lld, t=%.17g)\n", path.c_str(),
               (long long)step_, t);
}

InterfaceLoads Coupler::fluid_loads(Stage stage) {
  Expect l{FLUID, Envelope::kInterfaceLoads, step_, stage};
  wait({&l}, false);
  return std::move(*l.got.mutable_interface_loads());
}

InterfaceState Coupler::structure_stage(InterfaceLoads loads, Envelope& control, Stage stage) {
  Envelope fl;
  *fl.mutable_interface_loads() = std::move(loads);
  send_to(structure_, fl, step_, stage);
  send_to(structure_, control, step_, stage);
  Expect x{STRUCTURE, Envelope::kInterfaceState, step_, stage};
  wait({&x}, false);
  return std::move(*x.got.mutable_interface_state());
}

// How a run stopped by a step that did not converge goes on (restart_identity: these settings
// may change on restart).
constexpr const char* kResumeHint =
    "`ffsi run CASE --restart RUN_DIR` resumes from it, with coupling.iterations tolerance, "
    "max_iterations or on_non_convergence changed if wanted";

Coupler::StepOutcome Coupler::iterate_step(Envelope& c, const InterfaceState& predicted, double t,
                                           double dt) {
  const auto& it = o_.section.iterations();
  const int dim = int(dimension_);
  const std::vector<double> z_committed = interface_vector(committed_, dt);
  InterfaceState trial = extrapolated_end(committed_, predicted, t + dt, dim);
  std::vector<double> history;
  accelerator_->begin_step();
  step_start_accelerator_.reset();
  for (int k = 0;; ++k) {
    // The fluid repeats its step with the wall moving from the committed to the trial end
    // state; the structure repeats its step from t^n under the loads the fluid answers.
    Envelope end;
    *end.mutable_interface_state() = trial;
    c.mutable_step_control()->set_iteration(uint32_t(k));
    send_to(fluid_, end, step_, CORRECT);
    send_to(fluid_, c, step_, CORRECT);
    InterfaceLoads loads = fluid_loads(CORRECT);
    InterfaceState out = structure_stage(loads, c, CORRECT);
    const std::vector<double> z_in = interface_vector(trial, dt), z_out = interface_vector(out, dt);
    const double r = distance(z_out, z_in), scale = distance(z_out, z_committed);
    residual_ = r == 0 ? 0 : (scale > 0 ? r / scale : std::numeric_limits<double>::infinity());
    history.push_back(residual_);
    iterations_ = k + 1;
    const bool converged = residual_ <= it.tolerance();
    if (converged || iterations_ >= it.max_iterations()) {
      iterations_total_ += iterations_;
      iterations_max_ = std::max(iterations_max_, iterations_);
      if (converged) {
        // The converged pair is one more secant of this step's map: filed for the next steps.
        (void)accelerator_->next(z_in, z_out);
        accelerator_->end_step();
        last_loads_ = std::move(loads);
        return {std::move(out), {}};
      }
      std::ostringstream h;  // 6 significant digits: a tolerance of 1e-12 stays readable
      h << "step " << step_ << " (t = " << t << "): the coupling iterations did not converge in "
        << iterations_ << " correctors (residual " << residual_
        << " > coupling.iterations.tolerance " << it.tolerance() << "; history ";
      for (std::size_t i = 0; i < history.size(); ++i) h << (i ? ", " : "") << history[i];
      h << ")";
      if (it.on_non_convergence() == casefile::CouplingSection::Iterations::ACCEPT) {
        // The step's columns describe a map the accelerator failed on: not kept for reuse.
        std::fprintf(stderr, "coupler: warning: %s; the last iterate is committed\n",
                     h.str().c_str());
        ++unconverged_steps_;
        last_loads_ = std::move(loads);
        return {std::move(out), {}};
      }
      return {{}, h.str()};
    }
    // A stall (iterations_stalled): the accelerator starts again from a relaxed step.
    if (iterations_stalled(history)) {
      auto fresh = std::make_unique<Accelerator>(accelerator_->settings(), z_in.size());
      if (!step_start_accelerator_) step_start_accelerator_ = std::move(accelerator_);
      accelerator_ = std::move(fresh);
      accelerator_->begin_step();
      ++accelerator_restarts_;
      std::fprintf(stderr,
                   "coupler: step %lld: the iterations stalled (residual %.3g after %d "
                   "correctors); accelerator restarted\n",
                   (long long)step_, residual_, iterations_);
    }
    trial = state_of(accelerator_->next(z_in, z_out), dt, out, t + dt, dim);
  }
}

void Coupler::abandon_step(Envelope& c, const std::string& failure, double t, double next_write,
                           double dt_f, double dt_s) {
  const bool can_write = !o_.checkpoint_dir.empty() && fluid_.checkpoints &&
                         structure_.checkpoints && fluid_.abandons && structure_.abandons;
  if (!can_write)
    // Where to resume with other settings (restart_identity: these may change on restart).
    abort(failure + (checkpoint_step_ >= 0
                         ? "; the last checkpoint is step " + std::to_string(checkpoint_step_) +
                               ": " + kResumeHint
                         : "; no checkpoint was written before this step to resume from"),
          COUPLER);
  // The step is given up: both go back to t^n and write the checkpoint of step_ - 1 there,
  // before they answer (docs/protocol.md, "Implicit coupling").
  stage_ = COMMIT;
  auto* sc = c.mutable_step_control();
  sc->set_iteration(0);
  sc->set_abandon_step(true);
  sc->set_write_output(false);
  sc->set_write_checkpoint(true);
  sc->set_stop(true);
  sc->set_stop_reason(failure);
  Envelope at_start;
  *at_start.mutable_interface_state() = committed_;
  send_to(fluid_, at_start, step_, COMMIT);
  send_to(fluid_, c, step_, COMMIT);
  send_to(structure_, c, step_, COMMIT);
  std::fprintf(stderr, "coupler: step %lld abandoned; waiting for the state of step %lld\n",
               (long long)step_, (long long)step_ - 1);
  Expect af{FLUID, Envelope::kDtProposal, step_, COMMIT};
  Expect as{STRUCTURE, Envelope::kDtProposal, step_, COMMIT};
  wait({&af, &as}, false);
  if (af.got.dt_proposal().dt() != dt_f)
    std::fprintf(stderr,
                 "coupler: warning: back at t=%.17g the fluid proposes dt=%.17g, at the commit "
                 "of step %lld it proposed %.17g: its state was not restored exactly\n",
                 t, af.got.dt_proposal().dt(), (long long)step_ - 1, dt_f);
  if (step_start_accelerator_) accelerator_ = std::move(step_start_accelerator_);
  accelerator_->abandon_step();
  --step_;
  write_checkpoint(t, next_write, dt_f, dt_s);
  // The participants were told by the order's stop_reason and have ended: no fatal Error.
  throw CouplingError("coupler: " + failure + "; the state of the last committed step " +
                      std::to_string(step_) + " is written: " + kResumeHint);
}

void Coupler::restore_accelerator() {
  const std::string path = io::checkpoint_path(o_.checkpoint_dir, "coupler", o_.restart_step);
  try {
    io::CheckpointReader r(path);
    std::vector<double> a, f;
    r.get("accelerator", a);
    accelerator_->restore(a);
    r.get("last_loads", f);
    last_loads_.Clear();
    last_loads_.set_kind(load_kind());
    for (double v : f) last_loads_.add_force(v);
  } catch (const std::exception& e) {
    throw CouplingError(std::string("coupler: cannot restart the coupling iterations: ") +
                        e.what());
  }
}

void Coupler::write_checkpoint(double t, double next_write, double dt_f, double dt_s) {
  const std::string path = io::checkpoint_path(o_.checkpoint_dir, "coupler", step_);
  try {
    io::CheckpointWriter w(path, {"coupler", o_.run_id, step_, t});
    w.attribute("case_hash", o_.case_hash);
    w.attribute("next_write", next_write);
    w.attribute("dt_fluid", dt_f);
    w.attribute("dt_structure", dt_s);
    // The accelerator's history from earlier steps (IQN-ILS columns, Aitken's factor) shapes the
    // next steps: without it a restart would not be bit-identical.
    if (accelerator_) {
      w.put("accelerator", accelerator_->state());
      w.put("last_loads",
            std::vector<double>(last_loads_.force().begin(), last_loads_.force().end()));
    }
    w.commit();
    // Both peers acknowledged this COMMIT after writing theirs: the step is complete.
    io::CheckpointManifest m{o_.run_id, o_.case_hash, step_, t, {}};
    for (const char* p : {"coupler", "fluid", "shell"})
      m.files[p] = std::filesystem::path(io::checkpoint_path(".", p, step_)).filename().string();
    io::write_manifest(o_.checkpoint_dir, m);
    io::prune_checkpoints(o_.checkpoint_dir, "coupler", 2);
  } catch (const std::runtime_error& e) {
    abort(std::string("cannot write the checkpoint: ") + e.what(), COUPLER);
  }
  last_checkpoint_ = Clock::now();
  checkpoint_step_ = step_;
  std::fprintf(stderr, "coupler: checkpoint at step %lld, t=%.17g\n", (long long)step_, t);
}

void Coupler::run(const std::atomic<bool>& stop_requested) {
  stop_requested_ = &stop_requested;
  const auto& s = o_.section;
  double t = 0;
  double next_write = o_.field_interval;
  const bool restarting = o_.restart_step >= 0;
  if (restarting) {
    if (o_.checkpoint_dir.empty()) throw CouplingError("coupler: restart without a checkpoint dir");
    restore(t, next_write);
    checkpoint_step_ = o_.restart_step;
    if ((s.max_steps() > 0 && step_ >= s.max_steps()) ||
        (o_.end_time > 0 && t >= o_.end_time * (1 - 1e-12)))
      throw CouplingError(
          "coupler: cannot restart: the checkpoint is at the end of the run (step " +
          std::to_string(step_) + ", t=" + std::to_string(t) + ")");
    io::remove_checkpoints_after(o_.checkpoint_dir, "coupler", step_);
  }
  last_checkpoint_ = Clock::now();
  // SETUP: the structure hands over its interface (in this order); both must have joined.
  Expect def{STRUCTURE, Envelope::kInterfaceDefinition, 0, SETUP};
  Expect st0{STRUCTURE, Envelope::kInterfaceState, 0, SETUP};
  Expect sdt{STRUCTURE, Envelope::kDtProposal, 0, SETUP};
  wait({&def, &st0, &sdt}, true);
  Expect fdt{FLUID, Envelope::kDtProposal, 0, SETUP};
  {
    Envelope d;
    *d.mutable_interface_definition() = def.got.interface_definition();
    send_to(fluid_, d, 0, SETUP);
    Envelope x;
    *x.mutable_interface_state() = st0.got.interface_state();
    send_to(fluid_, x, 0, SETUP);
  }
  wait({&fdt}, true);
  double dt_f = fdt.got.dt_proposal().dt(), dt_s = sdt.got.dt_proposal().dt();
  committed_ = st0.got.interface_state();
  if (s.has_iterations()) {
    const auto& it = s.iterations();
    AccelerationSettings a;
    a.kind = it.acceleration() == casefile::CouplingSection::Iterations::CONSTANT
                 ? AccelerationKind::kConstant
             : it.acceleration() == casefile::CouplingSection::Iterations::AITKEN
                 ? AccelerationKind::kAitken
                 : AccelerationKind::kIqnIls;
    a.relaxation = it.relaxation();
    a.reuse_steps = it.reuse_steps();
    a.filter = it.filter();
    accelerator_ = std::make_unique<Accelerator>(
        a, std::size_t(committed_.position_size() + committed_.velocity_size()));
    if (restarting) restore_accelerator();
  }
  if (restarting && st0.got.interface_state().time() != t)
    abort("structure resumed at t=" + std::to_string(st0.got.interface_state().time()) +
              ", the coupler's checkpoint is at t=" + std::to_string(t),
          STRUCTURE);
  if (restarting && dt_f != saved_dt_f_)
    // Not fatal (the run is still valid), but the result will not be bit-identical.
    std::fprintf(stderr,
                 "coupler: warning: the restored fluid proposes dt=%.17g, at the checkpoint it "
                 "proposed %.17g: its state was not restored exactly\n",
                 dt_f, saved_dt_f_);

  std::ofstream csv;
  if (!o_.out_dir.empty()) {
    const std::string path = o_.out_dir + "/coupling_steps.csv",
                      header = "step,time,dt,wall_us,iterations,residual\n";
    if (restarting) {
      resume_csv(path, header, step_);
      csv.open(path, std::ios::app);
    } else {
      csv.open(path);
      csv << header;
    }
  }
  std::printf("coupler: run %s, end_time=%.9g, stage_timeout=%g s\n", o_.run_id.c_str(),
              o_.end_time, s.stage_timeout());
  std::fflush(stdout);
  bool checkpoints = !o_.checkpoint_dir.empty() &&
                     (s.checkpoint_every_steps() > 0 || s.checkpoint_every_seconds() > 0);
  for (Peer* p : {&fluid_, &structure_})
    if (checkpoints && !p->checkpoints) {
      // A manifest naming a file that was never written would make a broken restart point.
      std::fprintf(stderr,
                   "coupler: warning: the %s participant (%s) does not write checkpoints: "
                   "none will be ordered in this run\n",
                   role_name(p->role), p->program.c_str());
      checkpoints = false;
    }
  for (;;) {
    ++step_;
    double dt = std::min(dt_f, dt_s);
    if (s.max_dt() > 0) dt = std::min(dt, s.max_dt());
    if (!std::isfinite(dt))
      abort("no participant proposed a finite dt and coupling.max_dt is 0", COUPLER);
    // Land exactly on end_time instead of overshooting it.
    if (o_.end_time > 0 && t + dt > o_.end_time) dt = o_.end_time - t;
    auto t0 = Clock::now();
    stage_ = PREDICT;
    Envelope c;
    auto* sc = c.mutable_step_control();
    sc->set_time(t);
    sc->set_dt(dt);
    send_to(fluid_, c, step_, PREDICT);
    InterfaceLoads at_start = fluid_loads(PREDICT);
    if (accelerator_ && last_loads_.force_size() > 0) {
      // Coupled implicitly, the fluid answers PREDICT without running its predictor (after its
      // first step); the structure's predictor, which gives only the first trial, takes the
      // loads of the last step's last iteration instead.
      at_start = last_loads_;
      at_start.set_time(t);
    }
    InterfaceState predicted = structure_stage(std::move(at_start), c, PREDICT);

    stage_ = CORRECT;
    Envelope fs;
    InterfaceState end_state;
    if (accelerator_) {
      StepOutcome outcome = iterate_step(c, predicted, t, dt);
      if (!outcome.failure.empty()) abandon_step(c, outcome.failure, t, next_write, dt_f, dt_s);
      end_state = std::move(outcome.end);
      sc->set_iteration(0);  // the COMMIT's order is not an iteration
    } else {
      *fs.mutable_interface_state() = std::move(predicted);
      send_to(fluid_, fs, step_, CORRECT);
      send_to(fluid_, c, step_, CORRECT);
      end_state = structure_stage(fluid_loads(CORRECT), c, CORRECT);
    }

    stage_ = COMMIT;
    double t1 = t + dt;
    bool end = o_.end_time > 0 && t1 >= o_.end_time * (1 - 1e-12);
    bool stop = end || (s.max_steps() > 0 && step_ >= s.max_steps()) || stop_requested;
    bool write = stop;
    if (o_.field_interval > 0 && t1 >= next_write * (1 - 1e-12)) {
      write = true;
      while (next_write <= t1 * (1 + 1e-12)) next_write += o_.field_interval;
    }
    sc->set_write_output(write);
    const bool checkpoint =
        checkpoints &&
        ((s.checkpoint_every_steps() > 0 && step_ % s.checkpoint_every_steps() == 0) ||
         (s.checkpoint_every_seconds() > 0 &&
          since(last_checkpoint_) >= s.checkpoint_every_seconds()));
    sc->set_write_checkpoint(checkpoint);
    sc->set_stop(stop);
    if (stop)
      sc->set_stop_reason(end              ? "end time reached"
                          : stop_requested ? "stopped by signal"
                                           : "coupling.max_steps reached");
    if (accelerator_) committed_ = end_state;
    *fs.mutable_interface_state() = std::move(end_state);
    send_to(fluid_, fs, step_, COMMIT);
    send_to(fluid_, c, step_, COMMIT);
    send_to(structure_, c, step_, COMMIT);
    // Said before the last answers arrive: a participant that dies from here on dies in its
    // final output or shutdown, and the other may already have finished with 0 (the fault
    // trials tell such a late kill from one mid-run by this line).
    if (stop)
      std::fprintf(stderr, "coupler: step %lld: stop ordered (%s); waiting for the last answers\n",
                   (long long)step_, sc->stop_reason().c_str());
    Expect af{FLUID, Envelope::kDtProposal, step_, COMMIT};
    Expect as{STRUCTURE, Envelope::kDtProposal, step_, COMMIT};
    wait({&af, &as}, false);
    dt_f = af.got.dt_proposal().dt();
    dt_s = as.got.dt_proposal().dt();
    double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    t = t1;
    if (csv)
      csv << step_ << ',' << t << ',' << dt << ',' << us << ',' << iterations_ << ',' << residual_
          << '\n'
          << std::flush;
    if (checkpoint) write_checkpoint(t, next_write, dt_f, dt_s);
    std::printf("progress step=%lld t=%.9g dt=%.6g\n", (long long)step_, t, dt);
    std::fflush(stdout);
    if (stop) {
      if (accelerator_) {
        const long long steps = step_ - (restarting ? o_.restart_step : 0);
        std::fprintf(stderr,
                     "coupler: correctors per step: mean %.3f, max %d (%lld steps, %lld "
                     "committed without converging, %lld accelerator restarts)\n",
                     double(iterations_total_) / double(steps), iterations_max_, steps,
                     unconverged_steps_, accelerator_restarts_);
      }
      std::fprintf(stderr, "coupler: stopped at step %lld, t=%.9g: %s\n", (long long)step_, t,
                   sc->stop_reason().c_str());
      return;
    }
  }
}

}  // namespace ffsi::coupling
