// Where the three processes meet, resolved from the case's coupling section and the
// environment (FFSI_COUPLING_ENDPOINT, FFSI_RUN_ID override the case, so a launcher can give all
// three the same values).
#pragma once

#include <string>

#include "ffsi/case.pb.h"
#include "ffsi/coupling.pb.h"
#include "ffsi/coupling/participant.hpp"

namespace ffsi::coupling {

// Endpoint the participants connect to: FFSI_COUPLING_ENDPOINT, else coupling.endpoint, else
// from transport: ipc://<ipc_path or /tmp/ffsi-<case name>.sock> or tcp://tcp_host:tcp_port.
std::string connect_endpoint(const casefile::Case& c);
// Endpoint the coupler binds: the same path for ipc; tcp://<tcp_bind_host>:<port of the connect
// endpoint> for tcp. Throws std::invalid_argument naming the endpoint when it is neither.
std::string bind_endpoint(const casefile::Case& c);
// FFSI_RUN_ID, else coupling.run_id. Throws std::invalid_argument when both are empty.
std::string run_id(const casefile::Case& c);

// Everything a solver needs to join the run described by `c` as `role`: endpoint, run id,
// dimension, connect timeout and, for tcp, the CURVE keys from the key directory
// (FFSI_KEY_DIR / coupling.key_dir, docs/security.md). Both solvers should build their
// ParticipantConfig with this. Throws std::invalid_argument with a clear reason (no run id,
// non-loopback tcp without keys, unreadable or malformed key files).
ParticipantConfig participant_config(const casefile::Case& c, Role role,
                                     const std::string& program);

// Checkpoint/restart settings of one process (docs/run-directory.md): FFSI_CHECKPOINT_DIR
// (default OUT_DIR/checkpoint) is where it writes DIR/<process>_<step>.h5 when the coupler
// orders a checkpoint; FFSI_RESTART_STEP=N (set by `ffsi run --restart`) makes it resume from
// DIR/<process>_<N>.h5 instead of the initial condition. Throws std::invalid_argument when
// FFSI_RESTART_STEP is not a non-negative integer.
struct RestartSettings {
  std::string dir;
  long long step = -1;  // -1: a fresh start
  bool restarting() const { return step >= 0; }
};
RestartSettings restart_settings(const std::string& out_dir);
// The Handshake capability a restarting participant announces ("restart.step=N"); the coupler
// refuses a participant that resumes from another step than itself, or a fresh one.
std::string restart_capability(long long step);
// The Handshake capability of a participant that writes its checkpoint when a COMMIT asks for
// one (before acknowledging it). The coupler orders checkpoints only when both announce it.
constexpr const char* kCheckpointCapability = "checkpoint";
// Announced by a participant that can repeat its corrector (implicit coupling,
// docs/protocol.md): a case with a coupling.iterations block refuses participants without it.
constexpr const char* kImplicitCapability = "coupling.implicit";
// Announced by a participant that, told so by a COMMIT (StepControl.abandon_step), gives up the
// step under way and writes the checkpoint of its committed state: a step that does not converge
// then stops the run with the last committed state written (docs/protocol.md).
constexpr const char* kAbandonStepCapability = "coupling.abandon_step";

}  // namespace ffsi::coupling
