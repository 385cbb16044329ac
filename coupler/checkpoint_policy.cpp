#include "checkpoint_policy.hpp"

#include <cstdio>

namespace ffsi::coupling {

using Clock = std::chrono::steady_clock;

CheckpointPolicy::CheckpointPolicy(const casefile::CouplingSection& section, bool has_directory)
    : every_steps_(section.checkpoint_every_steps()),
      every_seconds_(section.checkpoint_every_seconds()),
      ordering_(has_directory && (every_steps_ > 0 || every_seconds_ > 0)) {}

void CheckpointPolicy::start(long long resumed_step) {
  last_step_ = resumed_step;
  last_written_ = Clock::now();
}

void CheckpointPolicy::require_participant(const char* role, const std::string& program,
                                           bool writes) {
  if (!ordering_ || writes) return;
  std::fprintf(stderr,
               "coupler: warning: the %s participant (%s) does not write checkpoints: none will "
               "be ordered in this run\n",
               role, program.c_str());
  ordering_ = false;
}

bool CheckpointPolicy::due(int64_t step) const {
  return ordering_ &&
         ((every_steps_ > 0 && step % every_steps_ == 0) ||
          (every_seconds_ > 0 &&
           std::chrono::duration<double>(Clock::now() - last_written_).count() >= every_seconds_));
}

void CheckpointPolicy::written(int64_t step) {
  last_written_ = Clock::now();
  last_step_ = step;
}

}  // namespace ffsi::coupling
