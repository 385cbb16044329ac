// A backend-erased handle on the fluid stepper, so host code compiled by the host compiler
// (the executable, the coupling adapter) can drive the CUDA instantiation without seeing CUDA
// types. The physics stays in FluidSolver<Exec, D>; this is only the thin dispatch layer.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ffsi/fluid/solver.hpp"  // host-side types; FluidSolver<Cuda, D> is only named

namespace ffsi::fluid {

template <int D>
class FluidStepper {
 public:
  virtual ~FluidStepper() = default;
  virtual const char* backend() const = 0;
  virtual void set_fluid(const FluidHost<D>& f) = 0;
  virtual FluidHost<D> fluid_host() const = 0;
  virtual FluidHost<D> last_good_host() const = 0;
  virtual int num_fluid() const = 0;
  // Checkpoint/restart (between steps): through host copies, so both backends write and read
  // the same files.
  virtual FluidState<D> state() const = 0;
  virtual void set_state(const FluidState<D>& s) = 0;
  virtual void add_wall_set(const WallSetHost<D>& w) = 0;
  virtual void set_wall_state(const std::string& name, const std::vector<V<D>>& x,
                              const std::vector<V<D>>& u, const std::vector<V<D>>& n) = 0;
  virtual void wall_loads(const std::string& name, std::vector<V<D>>& force,
                          std::vector<V<D>>& accel_plus, std::vector<V<D>>& accel_minus) const = 0;
  virtual std::vector<V<D>> wall_viscous_loads(const std::string& name) const = 0;
  virtual WallStats wall_stats() const = 0;
  virtual void wall_event_counts(const std::string& name, std::vector<long long>& hits,
                                 std::vector<long long>& crossings) const = 0;
  virtual void set_compute_wall_loads(bool on) = 0;
  virtual void set_open_boundaries(const OpenBoundaries<D>& ob) = 0;
  virtual Real estimate_dt() const = 0;
  virtual void predict(Real dt) = 0;
  virtual void correct(Real dt) = 0;
  // Implicit coupling (FluidSolver): keep the step's start state and predict again from it.
  virtual void set_step_repeats(bool on) = 0;
  virtual void repredict(Real dt) = 0;
  virtual void begin_step() = 0;
  virtual void abandon_step() = 0;
  virtual void commit() = 0;
  virtual double time() const = 0;
  virtual long step() const = 0;
  virtual long guard_hits() const = 0;
  virtual bool k_epsilon() const = 0;
  virtual long k_eps_floor_events() const = 0;
  virtual PhaseTimes phase_times() const = 0;
  // Eq. 5 on the linear field G.x (the wall_gradient check; see FluidSolver).
  virtual void linear_field_gradient(const V<D>& G, std::vector<V<D>>& corrected,
                                     std::vector<V<D>>& uncorrected) = 0;
};

// backend "cpu" (OpenMP) or "cuda"; throws std::invalid_argument for an unknown backend or one
// this build lacks (with the reason), std::runtime_error when no CUDA device is visible.
template <int D>
std::unique_ptr<FluidStepper<D>> make_fluid_stepper(const std::string& backend,
                                                    const FluidParams<D>& params);

}  // namespace ffsi::fluid
