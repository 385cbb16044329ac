// ffsi-coupler CASE [--out DIR] [--bind ENDPOINT] [--checkpoint-dir DIR] [--restart STEP]
// Checkpoints go to --checkpoint-dir (else $FFSI_CHECKPOINT_DIR, else OUT/checkpoint; none
// without --out); --restart STEP (or $FFSI_RESTART_STEP) resumes from that step's checkpoint.
// Exit status: 0 clean stop (end time or max_steps), 130 clean stop on SIGINT/SIGTERM (at the
// next commit, outputs flushed; a signal that interrupts a poll is retried, coupling/poll.hpp),
// 2 bad command line or case file, 3 the run was aborted (a participant died, hung, failed or
// sent a message that was refused), 4 the run was aborted because a participant was refused at
// its handshake (protocol version, dimension, interface size, restart step).
#include <google/protobuf/text_format.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "coupler.hpp"
#include "ffsi/case/case_loader.hpp"
#include "ffsi/coupling/config.hpp"
#include "ffsi/coupling/security.hpp"
#include "ffsi/io/checkpoint.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace ffsi::coupling;
  std::string case_path, out, bind, checkpoint_dir, restart;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if ((a == "--out" || a == "--bind" || a == "--checkpoint-dir") && i + 1 < argc) {
      (a == "--out" ? out : a == "--bind" ? bind : checkpoint_dir) = argv[++i];
    } else if (a == "--restart" && i + 1 < argc) {
      restart = argv[++i];
    } else if (a == "--help" || a == "-h") {
      std::printf(
          "usage: ffsi-coupler CASE [--out DIR] [--bind ENDPOINT] [--checkpoint-dir DIR] "
          "[--restart STEP]\n");
      return 0;
    } else if (!a.empty() && a[0] != '-' && case_path.empty()) {
      case_path = a;
    } else {
      std::fprintf(stderr, "ffsi-coupler: unknown or incomplete argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if (case_path.empty()) {
    std::fprintf(stderr,
                 "usage: ffsi-coupler CASE [--out DIR] [--bind ENDPOINT] [--checkpoint-dir DIR] "
                 "[--restart STEP]\n");
    return 2;
  }
  CouplerOptions o;
  try {
    auto loaded = ffsi::casefile::load_case(case_path);
    const auto& c = loaded.get();
    o.section = c.coupling();
    o.run_id = run_id(c);
    o.bind = bind.empty() ? bind_endpoint(c) : bind;
    o.security = coupler_security(c, o.bind);
    // The participants take the same settings from FFSI_CHECKPOINT_DIR / FFSI_RESTART_STEP;
    // the flags override them for the coupler.
    if (!checkpoint_dir.empty()) setenv("FFSI_CHECKPOINT_DIR", checkpoint_dir.c_str(), 1);
    if (!restart.empty()) setenv("FFSI_RESTART_STEP", restart.c_str(), 1);
    if (!out.empty() || std::getenv("FFSI_CHECKPOINT_DIR")) {
      const RestartSettings rs = restart_settings(out);
      o.checkpoint_dir = rs.dir;
      o.restart_step = rs.step;
    } else if (std::getenv("FFSI_RESTART_STEP")) {
      throw std::invalid_argument("--restart needs --out or --checkpoint-dir");
    }
    o.case_hash = ffsi::io::fnv1a_hex(ffsi::casefile::restart_identity(c));
    o.case_hash_v1 = ffsi::io::fnv1a_hex(ffsi::casefile::restart_identity_v1(c));
    o.end_time = c.end_time();
    o.field_interval = c.output().field_interval();
    if (o.end_time <= 0 && o.section.max_steps() <= 0)
      throw std::invalid_argument(case_path +
                                  ": neither end_time nor coupling.max_steps is set: the run "
                                  "would never stop");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ffsi-coupler: %s\n", e.what());
    return 2;
  }
  o.out_dir = out;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    Coupler coupler(o);
    coupler.run(g_stop);
  } catch (const ParticipantRefused& e) {
    std::fprintf(stderr, "ffsi-coupler: run aborted: %s\n", e.what());
    return 4;
  } catch (const CouplingError& e) {
    std::fprintf(stderr, "ffsi-coupler: run aborted: %s\n", e.what());
    return 3;
  }
  return g_stop ? 130 : 0;
}
