#include "coupler.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "ffsi/coupling/poll.hpp"

namespace ffsi::coupling {

using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

Coupler::Coupler(CouplerOptions o)
    : o_(std::move(o)),
      ctx_(1),
      sock_(ctx_, zmq::socket_type::router),
      stamper_(COUPLER, o_.run_id),
      checkpoints_(o_.section, !o_.checkpoint_dir.empty()) {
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

void Coupler::send_state(Peer& p, const InterfaceState& state, Stage stage) {
  Envelope e;
  *e.mutable_interface_state() = state;
  send_to(p, e, step_, stage);
}

void Coupler::send_order(Peer& p, const StepControl& order, Stage stage) {
  Envelope e;
  *e.mutable_step_control() = order;
  send_to(p, e, step_, stage);
}

InterfaceLoads Coupler::fluid_stage(Stage stage, const StepControl& order,
                                    const InterfaceState* wall) {
  stage_ = stage;
  if (wall) send_state(fluid_, *wall, stage);
  send_order(fluid_, order, stage);
  Expect l{FLUID, Envelope::kInterfaceLoads, step_, stage};
  wait({&l}, false);
  return std::move(*l.got.mutable_interface_loads());
}

InterfaceState Coupler::structure_stage(Stage stage, const StepControl& order,
                                        InterfaceLoads loads) {
  stage_ = stage;
  Envelope fl;
  *fl.mutable_interface_loads() = std::move(loads);
  send_to(structure_, fl, step_, stage);
  send_order(structure_, order, stage);
  Expect x{STRUCTURE, Envelope::kInterfaceState, step_, stage};
  wait({&x}, false);
  return std::move(*x.got.mutable_interface_state());
}

}  // namespace ffsi::coupling
