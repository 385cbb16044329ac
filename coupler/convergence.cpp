#include "convergence.hpp"

#include <limits>
#include <sstream>

#include "ffsi/coupling/acceleration.hpp"
#include "interface_vector.hpp"

namespace ffsi::coupling {

void RelativeInterfaceResidual::begin_step(std::vector<double> committed) {
  committed_ = std::move(committed);
  history_.clear();
}

bool RelativeInterfaceResidual::measure(const std::vector<double>& input,
                                        const std::vector<double>& output) {
  const double r = distance(output, input), scale = distance(output, committed_);
  // A step that does not move the interface has no scale: only an exact fixed point converges.
  history_.push_back(r == 0 ? 0
                            : (scale > 0 ? r / scale : std::numeric_limits<double>::infinity()));
  return history_.back() <= tolerance_;
}

bool RelativeInterfaceResidual::stalled() const {
  return iterations_stalled(history_);
}

std::string RelativeInterfaceResidual::non_convergence(int64_t step, double time) const {
  std::ostringstream h;
  h << "step " << step << " (t = " << time << "): the coupling iterations did not converge in "
    << iterations() << " correctors (residual " << residual() << " > coupling.iterations.tolerance "
    << tolerance_ << "; history ";
  for (std::size_t i = 0; i < history_.size(); ++i) h << (i ? ", " : "") << history_[i];
  h << ")";
  return h.str();
}

}  // namespace ffsi::coupling
