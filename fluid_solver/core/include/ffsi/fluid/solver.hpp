// The WCSPH fluid stepper, a template over the backend (Cpu/Cuda) and the dimension.
//
// One step, for standalone runs and for the coupler alike:
//     s.set_wall_state(...)   // walls at t^n      (optional; walls keep their last state)
//     s.predict(dt);          // rates at t^n -> state at t^n+1/2, wall loads at t^n
//     s.set_wall_state(...)   // walls at t^n+1/2
//     s.correct(dt);          // rates at t^n+1/2 -> state at t^n+1, loads at t^n+1/2
//     s.commit();             // checks the state, advances time, next dt
// Fluid particles are re-sorted by cell at the start of each predict; a grid skin of 0.1 h
// keeps the corrector's neighbour search valid although particles moved half a step.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ffsi/core/backend.hpp"
#include "ffsi/core/neighbor_search.hpp"
#include "ffsi/fluid/k_epsilon_sph.hpp"
#include "ffsi/fluid/open_boundary.hpp"

namespace ffsi::fluid {

// Waits for the backend (no-op on the CPU); defined for Cuda in solver_cuda.cu.
inline void device_sync(Cpu) {}
void device_sync(Cuda);

// Host-side description of one wall set (original order, as the caller knows it).
template <int D>
struct WallSetHost {
  std::string name;
  std::vector<V<D>> x, u, n;
  std::vector<Real> area, reach_plus, reach_minus;
  bool no_slip = true, two_sided = false;
  // Two-sided walls: whether the end along +t (reach_plus -> 0) and the one along -t lie free in
  // the fluid (a filament's ends) or on another wall (a membrane across a box); only a free end
  // casts the shadow edge of physics.hpp's shadow_edge_term.
  bool free_end_plus = true, free_end_minus = true;
};

// Host copies of the fluid state (cell-sorted order; `id` is the particle's permanent id).
template <int D>
struct FluidHost {
  std::vector<V<D>> x, u;
  std::vector<Real> rho;
  std::vector<std::uint32_t> id;
  std::vector<std::uint8_t> kind;
  // k-epsilon fields; empty on the laminar path. Given empty to set_fluid: the inflow values.
  std::vector<Real> k, eps;
};

// What a later step reads, for restart (checkpoints): the particles in their current
// (cell-sorted) order, the delta-SPH density gradient the next predictor starts from, and the
// scalars (amax limits the next dt). Walls are not included: their owner adds them again.
template <int D>
struct FluidState {
  FluidHost<D> fluid;
  std::vector<V<D>> grad_rho;
  double time = 0;
  long step = 0, guard_hits = 0;
  Real amax = 0, last_dt = 0;
  Real inflow_p_mean = 0;  // the non-reflecting inlet's running mean pressure (open_boundary.hpp)
};

// How close the fluid came to the walls: the smallest distance (in dx) of a fluid particle to a
// wall patch it lies over at the end of the last step, before the penetration guard acted;
// the guard's corrections in that step; fluid particles found on the far side of a two-sided
// wall in that step (each put back by the guard; 0 expected). Per step, so a restart needs
// none of it.
struct WallStats {
  double step_min_gap = 1e30;
  long step_guard_hits = 0, step_crossings = 0;
};

struct PhaseTimes {
  double sort = 0, prepass = 0, rates = 0, update = 0, loads = 0;
  double total() const { return sort + prepass + rates + update + loads; }
};

template <class Exec, int D>
class FluidSolver {
 public:
  using Vd = V<D>;
  template <class T>
  using Arr = DeviceArray<Exec, T>;

  explicit FluidSolver(const FluidParams<D>& p);

  const FluidParams<D>& params() const { return P_; }
  void set_fluid(const FluidHost<D>& f);
  FluidHost<D> fluid_host() const;      // current state
  FluidHost<D> last_good_host() const;  // state at the start of the step (x0, u0, rho0)
  int num_fluid() const { return n_; }  // all particles in the fluid arrays, buffers included
  // Between steps only (after commit): the state that makes the next steps bit-identical.
  FluidState<D> state() const;
  void set_state(const FluidState<D>& s);

  // Inflow/outflow buffers (open_boundary.hpp); the buffer particles must already be in the
  // fluid state with kinds kBuffer/kOutflow. Particles are then created and deleted at the
  // start of each predict; ids of new particles continue after the largest id so far.
  void set_open_boundaries(const OpenBoundaries<D>& ob);
  const OpenBoundaries<D>& open_boundaries() const { return ob_; }
  long emitted() const { return emitted_; }
  long removed() const { return removed_; }
  // Rates of the last stage (cell-sorted order, like fluid_host()).
  std::vector<Vd> acceleration_host() const { return acc_.to_host(); }
  std::vector<Real> density_rate_host() const { return drho_.to_host(); }
  // The shifting's concentration gradient grad C of the last stage (cell-sorted).
  std::vector<Vd> concentration_gradient_host() const { return grad_c_.to_host(); }
  // Eddy viscosity nu_t of the last stage (cell-sorted); empty on the laminar path.
  std::vector<Real> eddy_viscosity_host() const;
  // Production P of k of the last stage (cell-sorted); empty on the laminar path.
  std::vector<Real> production_host() const;
  bool k_epsilon() const { return ke_ != nullptr; }
  // Source steps whose k or eps had to be held at the floor (diffusion-driven; 0 expected).
  long k_eps_floor_events() const { return ke_floor_events_; }

  // Wall sets: add once; then move them (same particle count and order) every stage if needed.
  void add_wall_set(const WallSetHost<D>& w);
  void set_wall_state(const std::string& name, const std::vector<Vd>& x, const std::vector<Vd>& u,
                      const std::vector<Vd>& n);
  int num_walls() const { return nw_; }
  // Loads of the last stage on the set's particles, in the set's order (see WallLoadsFn).
  void wall_loads(const std::string& name, std::vector<Vd>& force, std::vector<Vd>& accel_plus,
                  std::vector<Vd>& accel_minus) const;
  // The no-slip (viscous) part of wall_loads' force, same order: the drag's friction share.
  std::vector<Vd> wall_viscous_loads(const std::string& name) const;
  bool compute_wall_loads = false;
  const WallStats& wall_stats() const { return wall_stats_; }
  // Per particle of the set (its own order): the fluid particles the penetration guard corrected
  // there, and of those the ones found across a two-sided wall, summed over the committed steps
  // since this solver started (a restart starts them again): where the walls leak.
  void wall_event_counts(const std::string& name, std::vector<long long>& hits,
                         std::vector<long long>& crossings) const;

  // Eq. 5 on the linear field G.x at the current positions (cell-sorted order; re-sorts).
  void linear_field_gradient(const Vd& G, std::vector<Vd>& corrected, std::vector<Vd>& uncorrected);

  Real estimate_dt() const;
  void predict(Real dt);
  void correct(Real dt);
  // Implicit coupling: the coupler may order the step again with a new interface state. With
  // repeats on, predict() keeps what the step's start state needs beyond the predictor's own
  // copy of x, u, rho (on the backend: no host copy), and repredict() starts the step from t^n
  // again: the k-th repredict() + correct() equals a first predict() + correct() run with the
  // k-th walls, bit for bit (the open boundaries emit only at predict()).
  void set_step_repeats(bool on) { repeats_ = on; }
  void repredict(Real dt);
  // predict() without its predictor: the open boundaries' emission, the sort and, with repeats
  // on, the step's start kept. What an implicit step needs before its first repredict().
  void begin_step();
  // A repeated step given up (it did not converge): back to t^n without stepping, so that
  // state() is the last committed state again (the open boundaries' emission and the sort of
  // the step stay: done again on the same state at the next predict(), they change nothing).
  void abandon_step();
  // Throws std::runtime_error naming step, particle id and field if the state is bad; the
  // caller can still write last_good_host().
  void commit();

  // Bytes held in backend memory by the fluid and wall arrays (grids included).
  std::size_t device_bytes() const;

  double time() const { return time_; }
  long step() const { return step_; }
  long guard_hits() const { return guard_hits_; }
  PhaseTimes times;

 private:
  using clock = std::chrono::steady_clock;
  double lap(clock::time_point& t0);
  void sort_fluid();
  void sort_walls();
  std::vector<Vd> set_values(const std::string& name, const Arr<Vd>& sorted) const;
  FluidView<D> fview() const;
  WallView<D> wview() const;
  void rates(double t);
  void predictor(Real dt);  // rates at t^n, then the half step (predict() and repredict())
  void ke_update(Real dt, bool predictor);
  void open_boundary_step();

  FluidParams<D> P_;
  CellGrid<D, Real> grid_;
  NeighborSearch<Exec, D, Real> fns_, wns_;
  int n_ = 0, nw_ = 0;
  // walls_dirty_ starts true so that an empty wall set still gets a valid cell table.
  bool has_thin_ = false, walls_dirty_ = true;
  double time_ = 0;
  long step_ = 0, guard_hits_ = 0, ke_floor_events_ = 0;
  Real amax_ = 0, last_dt_ = 0;
  WallStats wall_stats_;
  OpenBoundaries<D> ob_;
  std::uint32_t next_id_ = 0;
  long emitted_ = 0, removed_ = 0;

  // fluid (cell-sorted)
  Arr<Vd> x_, u_, x0_, u0_, acc_, grad_rho_, grad_rho_next_, grad_c_, vtmp_;
  Arr<Real> rho_, rho0_, drho_, rtmp_;
  Arr<Real> p_, vol_;  // pressure and volume of the current stage (PressureVolumeFn)
  Arr<std::uint32_t> id_, itmp_;
  Arr<std::uint8_t> kind_, ktmp_;
  Arr<int> near_thin_, hits_, crossed_, last_wall_;
  Arr<long long> wall_hits_, wall_crossings_;  // per wall particle, original order
  Arr<Real> gap_;
  Arr<std::uint32_t> ob_key_, ob_order_, ob_start_, ob_src_;
  // walls: original order (w*_) and cell-sorted copies (s*_)
  Arr<Vd> wx_, wu_, wn_, sx_, su_, sn_, force_s_, fvis_s_, accp_s_, accm_s_;
  Arr<Real> warea_, wrp_, wrm_, sarea_, srp_, srm_;
  Arr<std::uint8_t> wflags_, sflags_;
  std::map<std::string, std::pair<int, int>> sets_;  // name -> (begin, count)
  // k-epsilon fields, allocated only when params.ke.on (cell-sorted like the fluid).
  struct KEpsArrays {
    Arr<Real> k, eps, k0, eps0, nut, pt, prod, nu_w, wf_k, wf_eps, dk, deps;
    Arr<Grad<D>> grad_u;
    Arr<int> floored;
  };
  std::unique_ptr<KEpsArrays> ke_;
  // Implicit coupling: the step's start t^n that every repetition starts from again.
  bool repeats_ = false;
  struct StepStart {  // t^n, beside x0_, u0_, rho0_ (repeats only)
    Arr<Vd> grad_rho;
    Arr<Real> k, eps;
    long guard_hits = 0, ke_floor_events = 0;
    Real last_dt = 0;
  } start_;
  void restore_step_start();
  void update_inflow_mean_pressure();
  void count_wall_events();
};

}  // namespace ffsi::fluid

#include "ffsi/fluid/solver.inl"
