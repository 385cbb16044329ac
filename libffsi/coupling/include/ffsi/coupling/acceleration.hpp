// Interface accelerators of the implicit coupling (docs/implicit-coupling.md): they turn the
// fixed-point problem of one coupled time step ("window"), z = H(z), into a convergent iteration
// even where the plain iteration z_{k+1} = H(z_k) diverges (light structures: the added-mass
// effect gives the interface map eigenvalues below -1).
//
// Conventions. z is the interface trial state of the window as one vector of n doubles (what
// the coupler hands to the solvers); H(z) is what the solvers return for it. Per iteration k the
// coupler calls next(z_k, H(z_k)) and gives the solvers the returned z_{k+1}; the residual is
// r_k = H(z_k) - z_k. The coupler, not the accelerator, decides convergence (it has r_k too).
//
//   Accelerator acc(settings, n);
//   for each window:
//     acc.begin_step();
//     z = predictor;
//     for (k = 0;; ++k) {
//       h = solvers(z);                  // H(z_k)
//       z_next = acc.next(z, h);         // also for the converged pair: IQN-ILS files its
//       if (converged(h - z)) break;     //   secant for the next windows (as preCICE does)
//       if (k == max) fail;
//       z = z_next;
//     }
//     acc.end_step();                    // the solvers commit the state of (z_k, H(z_k))
//
// Methods:
//   Accelerator(s, n)  validates the settings (std::invalid_argument naming the field) and is
//                      ready for the first window (begin_step() is then optional).
//   begin_step()       a new window: the in-step history (previous r, H and IQN's in-step
//                      columns) is discarded, also when the last window was not filed by
//                      end_step() (a failed window retried: its columns are not reused).
//   next(z_k, H(z_k))  returns z_{k+1}; throws std::invalid_argument (naming `input` or
//                      `output`) for a wrong size or a non-finite value, before changing anything,
//                      so a diverged solver does not poison the history.
//   end_step()         the window converged: IQN-ILS files the window's columns for reuse (a
//                      window without columns is not counted among reuse_steps), Aitken keeps
//                      its last omega for the next window's first iteration.
//   abandon_step()     the window is given up (it did not converge and is not committed): its
//                      in-step history is dropped, and state() is again what it was at
//                      begin_step(), the state after the last end_step().
//   columns()          IQN-ILS: columns in the last next()'s least-squares problem, after the cap
//                      and the filter (0 when that call relaxed instead, and for the others).
//   state()/restore()  everything later results depend on (the in-step history included, so a
//                      restore mid-window is bit-identical as well); restore() throws
//                      std::invalid_argument unless the state is this layout, kind and n.
//
// Schemes:
//   kConstant  z_{k+1} = z_k + omega r_k, omega = settings.relaxation.
//   kAitken    Kuettler & Wall (2008): omega_k = -omega_{k-1} r_{k-1}.(r_k - r_{k-1}) /
//              |r_k - r_{k-1}|^2, z_{k+1} = z_k + omega_k r_k. The first iteration of a window
//              uses sign(w) min(relaxation, |w|), w the last omega of the previous converged
//              window (relaxation in the first window), as preCICE does: the previous window's
//              omega estimates the same, slowly changing interface Jacobian, and the cap keeps
//              the first iteration at most as bold as the user asked. |omega| is clipped to
//              [1e-8, 10]: the lower bound keeps an exactly zero omega from stalling the
//              iteration forever, the upper bound keeps a secant taken on nearly equal
//              residuals (round-off near convergence) from throwing the state far away.
//   kIqnIls    Degroote, Bathe & Vierendeels (2009): V holds the columns r_i - r_{i-1}, W the
//              columns H_i - H_{i-1}, newest first, from this window and the last reuse_steps
//              converged windows; c = argmin |V c + r_k| by a QR factorisation of V (modified
//              Gram-Schmidt, reorthogonalised when needed, never the normal equations), and
//              z_{k+1} = H_k + W c. With no column (the first iteration of the first window,
//              or of any window with reuse_steps = 0) it relaxes like kConstant.
//              Filter: preCICE's QR2 filter. The QR factorisation is rebuilt from the newest
//              column to the oldest each iteration, and a column whose part orthogonal to the
//              newer kept columns has a norm below filter * its own norm (|R_ii| < filter
//              |R_:i|) is dropped from V and W for good; the newest column is dropped only when
//              it is zero. At most n columns (a full basis) are used; max_columns > 0 keeps
//              only the newest max_columns before filtering.
//              Cost: O(n m^2) per next() for m candidate columns, and 2n doubles per stored
//              column, in memory and in state(). Small interfaces do not notice (n = 1e3, m =
//              60: ~2 ms a call); for n ~ 1e5 (~0.3 s a call at m = 60) cap max_columns.
//              preCICE's QR3 filter updates the factorisation instead (O(n m)); not done here.
//
// Everything is sequential (no threaded reductions): the same inputs give bit-identical results,
// which the restart from a checkpoint relies on. The vectors are not scaled: when z mixes
// quantities of different units, the coupler should scale them to similar magnitudes first.
#pragma once

#include <cstddef>
#include <deque>
#include <vector>

namespace ffsi::coupling {

enum class AccelerationKind { kConstant, kAitken, kIqnIls };

struct AccelerationSettings {
  AccelerationKind kind = AccelerationKind::kIqnIls;
  // kConstant: omega. kAitken: omega of the first iteration (see above). kIqnIls: omega while
  // there are no columns. In (0, 1] for every kind.
  double relaxation = 0.5;
  // kIqnIls: columns kept from this many previous converged windows (0 = none). >= 0.
  int reuse_steps = 8;
  // kIqnIls: QR2 filter limit (see above), in [1e-14, 1): below, round-off passes the filter.
  double filter = 1e-2;
  // kIqnIls: 0 = no cap beyond n; else at most the newest max_columns columns. >= 0.
  int max_columns = 0;
};

class Accelerator {
 public:
  Accelerator(AccelerationSettings settings, std::size_t n);

  void begin_step();
  // input = z_k (what was given to the solvers), output = H(z_k); returns z_{k+1}.
  std::vector<double> next(const std::vector<double>& input, const std::vector<double>& output);
  void end_step();
  void abandon_step();
  int columns() const { return columns_in_use_; }

  std::vector<double> state() const;
  void restore(const std::vector<double>& s);

  const AccelerationSettings& settings() const { return settings_; }
  std::size_t size() const { return n_; }

 private:
  // One secant pair of IQN-ILS: r_i - r_{i-1} (a column of V) and H_i - H_{i-1} (of W).
  struct Column {
    std::vector<double> delta_residual;
    std::vector<double> delta_output;
  };
  using Columns = std::vector<Column>;  // newest first

  std::vector<double> next_constant(const std::vector<double>& input,
                                    const std::vector<double>& residual) const;
  std::vector<double> next_aitken(const std::vector<double>& input,
                                  const std::vector<double>& residual);
  std::vector<double> next_iqn(const std::vector<double>& input, const std::vector<double>& output,
                               const std::vector<double>& residual);
  void clear_step_history();

  AccelerationSettings settings_;
  std::size_t n_;

  // In-step history (cleared by begin_step and end_step).
  bool has_previous_ = false;
  std::vector<double> previous_residual_;
  std::vector<double> previous_output_;
  double omega_ = 0;  // Aitken: the omega of the last next()
  Columns step_columns_;

  // Across windows.
  double omega_of_last_window_ = 0;  // Aitken: the last omega of the last converged window
  std::deque<Columns> reused_;       // IQN-ILS: newest window first, at most reuse_steps
  int columns_in_use_ = 0;
  int columns_at_begin_ = 0;  // columns_in_use_ at begin_step(), for abandon_step()
};

// A stall: the residuals of this step's iterations (oldest first) have not halved the best one
// before the last four in those four. Checked at 6, 10, 14, ... iterations, so that a restarted
// accelerator gets four iterations of its own before the next check. A fluid whose response is
// not smooth in the wall position (switches particle by particle) can hold the quasi-Newton
// step in such a cycle; the coupler then restarts the accelerator from a relaxed step.
bool iterations_stalled(const std::vector<double>& residuals);

}  // namespace ffsi::coupling
