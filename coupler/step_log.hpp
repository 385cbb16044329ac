// coupling_steps.csv: one row per committed step (step, time, dt, wall_us, iterations,
// residual; docs/run-directory.md).
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

namespace ffsi::coupling {

class StepLog {
 public:
  // Into OUT_DIR/coupling_steps.csv ("" = nowhere). `resumed_rows` >= 0: a restart from that
  // step's checkpoint, which keeps the header and the first resumed_rows rows (a partial last
  // line of a killed run is dropped) and appends; -1: a fresh file.
  StepLog(const std::string& out_dir, long long resumed_rows);
  void row(int64_t step, double time, double dt, double wall_us, int iterations, double residual);

 private:
  std::ofstream csv_;
};

}  // namespace ffsi::coupling
