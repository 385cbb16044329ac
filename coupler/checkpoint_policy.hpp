// When the coupler orders a checkpoint (docs/design.md, "Checkpoints and restart"): every
// coupling.checkpoint_every_steps steps and/or at the first COMMIT that comes
// coupling.checkpoint_every_seconds of wall time after the last one, and none at all unless the
// run has a checkpoint directory and both participants write their own. Wall time decides only
// when a checkpoint is taken, never what goes into it.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "ffsi/case.pb.h"

namespace ffsi::coupling {

class CheckpointPolicy {
 public:
  CheckpointPolicy(const casefile::CouplingSection& section, bool has_directory);
  // The run starts (or resumes from the checkpoint of `resumed_step`; -1: starts fresh) now.
  void start(long long resumed_step);
  // A participant that does not write checkpoints (`writes` false) turns ordering off, with a
  // warning: a manifest naming a file that was never written would make a broken restart point.
  void require_participant(const char* role, const std::string& program, bool writes);
  // Whether the COMMIT of `step` orders one.
  bool due(int64_t step) const;
  // The checkpoint of `step` is complete (all three files and the manifest).
  void written(int64_t step);
  // The step of the last complete checkpoint (-1: none).
  long long last_step() const { return last_step_; }

 private:
  long long every_steps_;
  double every_seconds_;
  bool ordering_;
  std::chrono::steady_clock::time_point last_written_;
  long long last_step_ = -1;
};

}  // namespace ffsi::coupling
