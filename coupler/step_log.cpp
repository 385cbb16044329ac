#include "step_log.hpp"

#include <iterator>

#include "ffsi/coupling/messages.hpp"
#include "ffsi/io/atomic_file.hpp"

namespace ffsi::coupling {

namespace {
constexpr const char* kHeader = "step,time,dt,wall_us,iterations,residual\n";

void keep_rows(const std::string& path, const std::string& header, long long rows) {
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

StepLog::StepLog(const std::string& out_dir, long long resumed_rows) {
  if (out_dir.empty()) return;
  const std::string path = out_dir + "/coupling_steps.csv";
  if (resumed_rows >= 0) {
    keep_rows(path, kHeader, resumed_rows);
    csv_.open(path, std::ios::app);
  } else {
    csv_.open(path);
    csv_ << kHeader;
  }
}

void StepLog::row(int64_t step, double time, double dt, double wall_us, int iterations,
                  double residual) {
  // Flushed per row: a killed run keeps every committed step but perhaps a partial last line.
  if (csv_)
    csv_ << step << ',' << time << ',' << dt << ',' << wall_us << ',' << iterations << ','
         << residual << '\n'
         << std::flush;
}

}  // namespace ffsi::coupling
