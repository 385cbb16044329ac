// FluidStepper over a concrete FluidSolver<Exec, D>; included by the one .cpp (Cpu) and the
// one .cu (Cuda) that instantiate it.
#pragma once

#include "ffsi/fluid/stepper.hpp"

namespace ffsi::fluid {

template <class Exec, int D>
class StepperImpl final : public FluidStepper<D> {
 public:
  explicit StepperImpl(const FluidParams<D>& p) : s_(p) {}
  const char* backend() const override { return Exec::name; }
  void set_fluid(const FluidHost<D>& f) override { s_.set_fluid(f); }
  FluidHost<D> fluid_host() const override { return s_.fluid_host(); }
  FluidHost<D> last_good_host() const override { return s_.last_good_host(); }
  int num_fluid() const override { return s_.num_fluid(); }
  FluidState<D> state() const override { return s_.state(); }
  void set_state(const FluidState<D>& st) override { s_.set_state(st); }
  void add_wall_set(const WallSetHost<D>& w) override { s_.add_wall_set(w); }
  void set_wall_state(const std::string& name, const std::vector<V<D>>& x,
                      const std::vector<V<D>>& u, const std::vector<V<D>>& n) override {
    s_.set_wall_state(name, x, u, n);
  }
  void wall_loads(const std::string& name, std::vector<V<D>>& force, std::vector<V<D>>& ap,
                  std::vector<V<D>>& am) const override {
    s_.wall_loads(name, force, ap, am);
  }
  std::vector<V<D>> wall_viscous_loads(const std::string& name) const override {
    return s_.wall_viscous_loads(name);
  }
  WallStats wall_stats() const override { return s_.wall_stats(); }
  void wall_event_counts(const std::string& name, std::vector<long long>& hits,
                         std::vector<long long>& crossings) const override {
    s_.wall_event_counts(name, hits, crossings);
  }
  void set_compute_wall_loads(bool on) override { s_.compute_wall_loads = on; }
  void set_open_boundaries(const OpenBoundaries<D>& ob) override { s_.set_open_boundaries(ob); }
  Real estimate_dt() const override { return s_.estimate_dt(); }
  void predict(Real dt) override { s_.predict(dt); }
  void correct(Real dt) override { s_.correct(dt); }
  void set_step_repeats(bool on) override { s_.set_step_repeats(on); }
  void repredict(Real dt) override { s_.repredict(dt); }
  void begin_step() override { s_.begin_step(); }
  void abandon_step() override { s_.abandon_step(); }
  void commit() override { s_.commit(); }
  double time() const override { return s_.time(); }
  long step() const override { return s_.step(); }
  long guard_hits() const override { return s_.guard_hits(); }
  bool k_epsilon() const override { return s_.k_epsilon(); }
  long k_eps_floor_events() const override { return s_.k_eps_floor_events(); }
  PhaseTimes phase_times() const override { return s_.times; }
  void linear_field_gradient(const V<D>& G, std::vector<V<D>>& corrected,
                             std::vector<V<D>>& uncorrected) override {
    s_.linear_field_gradient(G, corrected, uncorrected);
  }

 private:
  FluidSolver<Exec, D> s_;
};

}  // namespace ffsi::fluid
