// The convergence measure of implicit coupling (docs/implicit-coupling.md, "The implicit step"):
// the residual of iteration k relative to how far the step moves the interface,
//   |z(H(X_k)) - z(X_k)| / |z(H(X_k)) - z(X^n)|,
// so that one tolerance fits a slow and a fast interface alike. The coupler decides convergence
// with it; the accelerators only propose the next trial.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ffsi::coupling {

class RelativeInterfaceResidual {
 public:
  explicit RelativeInterfaceResidual(double tolerance) : tolerance_(tolerance) {}

  // A new step from the committed interface vector z(X^n); forgets the last step's residuals.
  void begin_step(std::vector<double> committed);
  // Measures iteration k: `input` = z(X_k) given to the solvers, `output` = z(H(X_k)) they
  // returned. Returns whether the residual is at most the tolerance.
  bool measure(const std::vector<double>& input, const std::vector<double>& output);

  double residual() const { return history_.empty() ? 0.0 : history_.back(); }
  int iterations() const { return int(history_.size()); }
  double tolerance() const { return tolerance_; }
  // Four iterations without halving the best earlier residual (iterations_stalled).
  bool stalled() const;
  // Why step `step` (starting at `time`) failed: the correctors, the residual against the
  // tolerance and the step's residual history, 6 significant digits (a tolerance of 1e-12
  // stays readable).
  std::string non_convergence(int64_t step, double time) const;

 private:
  double tolerance_;
  std::vector<double> committed_;
  std::vector<double> history_;  // this step's residuals, oldest first
};

}  // namespace ffsi::coupling
