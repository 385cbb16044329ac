// The coupler's admission of messages: handshakes, refusals and the end of a run. A refusal of
// this run's own participant ends the run at once, with the refusal as the reason, in every
// process (docs/protocol.md, "Refusals"); only connections that are not this run's participants
// (another run id, a seat already taken, a key of another role, no handshake) are refused while
// the run carries on, so that a stray process cannot end it.
#include <algorithm>
#include <cstdio>

#include "coupler.hpp"
#include "ffsi/coupling/config.hpp"
#include "ffsi/coupling/poll.hpp"

namespace ffsi::coupling {

using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
LoadKind load_kind_of(const casefile::CouplingSection& s) {
  return s.force_model() == casefile::CouplingSection::PAIRWISE_ACTION_REACTION ? PER_PARTICLE
                                                                                : PER_AREA;
}
// A restarted run is only consistent when every process resumes from the same step: the
// participants announce theirs as a capability (restart.step=N), a fresh one announces none.
std::optional<std::string> restart_mismatch(const Handshake& h, long long restart_step) {
  std::string got;
  for (const auto& c : h.capabilities())
    if (c.rfind("restart.step=", 0) == 0) got = c;
  const std::string want = restart_step >= 0 ? restart_capability(restart_step) : "";
  if (got == want) return std::nullopt;
  return std::string(role_name(h.role())) + " " +
         (got.empty() ? "starts fresh" : "resumes from step " + got.substr(13)) + ", the coupler " +
         (restart_step >= 0 ? "resumes from step " + std::to_string(restart_step) : "starts fresh");
}
}  // namespace

LoadKind Coupler::load_kind() const {
  return load_kind_of(o_.section);
}

void Coupler::reject(const std::string& identity, const std::string& who, const std::string& reason,
                     Role about) {
  std::fprintf(stderr, "coupler: rejected a message from %s: %s\n", who.c_str(), reason.c_str());
  Envelope e;
  e.mutable_error()->set_reason(reason);
  e.mutable_error()->set_about(about);
  stamper_.stamp(e, step_, stage_);
  send_raw(identity, e);
}

void Coupler::abort(const std::string& reason, Role about, bool refused) {
  Envelope e;
  e.mutable_error()->set_fatal(true);
  e.mutable_error()->set_reason(reason);
  e.mutable_error()->set_about(about);
  // Every connected participant is told, the one the error is about too: a slow one that
  // comes back reads why the run ended; to a dead one the send fails quietly (send_raw).
  for (Peer* p : {&fluid_, &structure_}) {
    if (p->identity.empty()) continue;
    Envelope copy = e;
    send_to(*p, copy, step_, stage_);
    p->told = true;
  }
  if (stage_ == SETUP) tell_late_joiners(reason);
  if (refused) throw ParticipantRefused("coupler: " + reason);
  throw CouplingError("coupler: " + reason);
}

void Coupler::tell_late_joiners(const std::string& reason) {
  // A participant that has not sent its Handshake yet (still setting up) would otherwise wait
  // for a reply until its connect timeout: answer its Handshake with the reason instead, for as
  // long as the coupler would have waited for it anyway.
  const auto pending = [&] {
    return (fluid_.identity.empty() && !fluid_.told) ||
           (structure_.identity.empty() && !structure_.told);
  };
  // Said now, not only on exit: the launcher reads it should it stop this wait (ffsi run).
  if (pending())
    std::fprintf(stderr,
                 "coupler: run aborted: %s; telling a participant that has not joined yet, for up "
                 "to the connect timeout\n",
                 reason.c_str());
  // A stop signal (the launcher's, once a participant process has exited) ends the wait.
  while (pending() && since(started_) < o_.section.connect_timeout() &&
         !(stop_requested_ && *stop_requested_)) {
    zmq::pollitem_t item{sock_.handle(), 0, ZMQ_POLLIN, 0};
    poll_retrying(&item, 1, std::chrono::milliseconds(100));
    zmq::message_t id, payload;
    while (sock_.recv(id, zmq::recv_flags::dontwait)) {
      if (!id.more()) continue;
      (void)sock_.recv(payload, zmq::recv_flags::dontwait);
      Envelope e;
      if (!e.ParseFromArray(payload.data(), static_cast<int>(payload.size())) || !e.has_handshake())
        continue;
      const Handshake& h = e.handshake();
      Envelope r;
      r.mutable_handshake_reply()->set_accepted(false);
      r.mutable_handshake_reply()->set_reason("the run was aborted before it started: " + reason);
      stamper_.stamp(r, 0, SETUP);
      r.set_run_id(e.run_id());
      send_raw(id.to_string(), r);
      std::fprintf(stderr,
                   "coupler: told the %s participant (%s) that joined late why the run "
                   "was aborted\n",
                   role_name(h.role()), h.program().c_str());
      if ((h.role() == FLUID || h.role() == STRUCTURE) && h.run_id() == o_.run_id)
        peer(h.role()).told = true;
    }
  }
}

void Coupler::handshake(const std::string& identity, const Envelope& e, const std::string& user) {
  const Handshake& h = e.handshake();
  auto& s = o_.section;
  std::string why;
  const bool role_ok = h.role() == FLUID || h.role() == STRUCTURE;
  const bool seat_free = role_ok && peer(h.role()).identity.empty();
  // ZAP admitted the connection under the role its key belongs to: a stolen fluid key must not
  // be usable to impersonate the structure (or the reverse).
  const bool key_fits = !o_.security.curve || user == role_name(h.role());
  if (auto bad = check_handshake(e, o_.run_id, dimension_, role_ok && !seat_free))
    why = *bad;
  else if (auto r = restart_mismatch(h, o_.restart_step))
    why = *r;
  else if (!key_fits)
    why = std::string("CURVE key of the ") + (user.empty() ? "unknown peer" : user) +
          " cannot join as " + role_name(h.role());
  else if (s.has_iterations() &&
           std::find(h.capabilities().begin(), h.capabilities().end(),
                     std::string(kImplicitCapability)) == h.capabilities().end())
    why = std::string(
              "the case couples implicitly (coupling.iterations) and this participant "
              "does not announce the capability '") +
          kImplicitCapability + "' (it cannot repeat its corrector)";
  Envelope r;
  auto* rep = r.mutable_handshake_reply();
  rep->set_accepted(why.empty());
  rep->set_reason(why);
  rep->set_heartbeat_interval(s.heartbeat_interval());
  rep->set_heartbeat_timeout(s.heartbeat_timeout());
  rep->set_load_kind(load_kind_of(s));
  rep->set_implicit_coupling(why.empty() && s.has_iterations());
  stamper_.stamp(r, 0, SETUP);
  // A refused peer may not share our run id; answer in its own so that it can read the reason.
  if (!why.empty()) r.set_run_id(e.run_id());
  send_raw(identity, r);
  if (!why.empty()) {
    std::fprintf(stderr, "coupler: refused handshake from %s (%s): %s\n", role_name(h.role()),
                 h.program().c_str(), why.c_str());
    const bool this_runs_participant =
        seat_free && key_fits && h.run_id() == o_.run_id && e.run_id() == o_.run_id;
    if (!this_runs_participant) {
      // Kept for the connect-timeout message, should this role never join.
      if (role_ok) peer(h.role()).refused_handshake = why;
      return;
    }
    Peer& p = peer(h.role());
    p.told = true;  // the reply carries the reason
    abort(std::string(role_name(h.role())) + " participant (" + h.program() +
              ") refused at the handshake: " + why,
          h.role(), true);
  }
  Peer& p = peer(h.role());
  p.identity = identity;
  p.last_heard = p.last_sent = Clock::now();
  p.last_seq = e.sequence();
  p.count = h.interface_count();
  p.program = h.program();
  p.checkpoints = std::find(h.capabilities().begin(), h.capabilities().end(),
                            std::string(kCheckpointCapability)) != h.capabilities().end();
  p.abandons = std::find(h.capabilities().begin(), h.capabilities().end(),
                         std::string(kAbandonStepCapability)) != h.capabilities().end();
  dimension_ = h.dimension();
  std::fprintf(stderr, "coupler: %s joined (%s, N=%llu, %uD)\n", role_name(h.role()),
               h.program().c_str(), (unsigned long long)h.interface_count(), h.dimension());
}

void Coupler::refuse_participant(Peer& p, const std::string& what, const std::string& reason) {
  // The refusal itself first (the participant's own log then names what was wrong), then the
  // end of the run: a participant of this run that sends what cannot be accepted cannot go on.
  reject(p.identity, role_name(p.role), reason, p.role);
  abort(std::string(role_name(p.role)) + " participant (" + p.program + "): the coupler refused " +
            what + ": " + reason,
        p.role);
}

void Coupler::handle(const std::string& identity, const zmq::message_t& payload,
                     const std::string& user, std::vector<Expect*>& ex) {
  Peer* p = nullptr;
  for (Peer* q : {&fluid_, &structure_})
    if (!q->identity.empty() && q->identity == identity) p = q;
  Envelope e;
  if (!p) {
    // Unknown connection: only a handshake is acceptable.
    if (!e.ParseFromArray(payload.data(), static_cast<int>(payload.size())))
      return reject(identity, "an unregistered peer",
                    "malformed message: does not parse as an Envelope", ROLE_UNSPECIFIED);
    if (!e.has_handshake())
      return reject(
          identity, "an unregistered peer",
          "not registered: the first message must be a handshake, got " + body_name(e.body_case()),
          ROLE_UNSPECIFIED);
    return handshake(identity, e, user);
  }
  const std::string who = role_name(p->role);
  (void)user;  // checked once, at the handshake: a connection keeps its key
  if (auto bad = decode(payload.data(), payload.size(), o_.run_id, e, &p->last_seq))
    return refuse_participant(*p, "its message", *bad);
  if (e.sender() != p->role)
    return refuse_participant(*p, "its message",
                              std::string("sender field says ") + role_name(e.sender()));
  p->last_heard = Clock::now();
  if (e.has_heartbeat()) return;
  if (e.has_error()) {
    if (e.error().fatal()) abort(e.error().reason(), p->role);
    std::fprintf(stderr, "coupler: %s rejected a message of ours: %s\n", who.c_str(),
                 e.error().reason().c_str());
    abort(who + " rejected a coupler message: " + e.error().reason(), COUPLER);
  }
  const std::string what = "its " + body_name(e.body_case());
  std::string why;
  for (Expect* x : ex) {
    if (x->done || x->role != p->role) continue;
    auto bad = check_expected(e, x->body, x->step, x->stage);
    if (!bad) {
      bad = check_body(e, structure_.count, dimension_, load_kind());
      if (!bad) {
        x->got = std::move(e);
        x->done = true;
        return;
      }
    }
    why = *bad;
    break;
  }
  refuse_participant(*p, what,
                     why.empty() ? "out of order: nothing expected from " + who + " now, got " +
                                       body_name(e.body_case())
                                 : why);
}

}  // namespace ffsi::coupling
