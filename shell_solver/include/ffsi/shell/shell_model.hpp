// The TL-SPH shell: particles, neighbour lists and correction matrices fixed in the initial
// configuration (total Lagrangian), the momentum and pseudo-normal equations (Eqs. 26-30),
// hourglass control and velocity-Verlet time stepping with sub-cycling.
//
// Participant API (what the coupler drives):
//   interface_state()       positions, velocities, pseudo-normals, areas of all particles
//   set_external_load(f)    force per unit mid-surface area (3D) / per unit length (2D), N/m^2 |
//   N/m advance(tau)            from the committed state, by tau, sub-cycled at the stable step
//   commit()                the advanced state becomes the committed one
//   discard()               the advanced state is dropped (a step given up)
//   committed_time()
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "ffsi/shell/shell_kinematics.hpp"

namespace ffsi::shell {

enum class Constraint { kFree = 0, kClamped = 1, kPinned = 2, kPrescribed = 3 };

// Everything needed to build a shell; filled from a case file (shell_setup.cpp) or by tests.
template <int Dim>
struct ShellSetup {
  std::vector<VecD<Dim>> position;     // initial mid-surface positions
  std::vector<VecD<Dim>> normal;       // initial unit normals
  std::vector<double> area;            // mid-surface area (3D) / length (2D) per particle
  std::vector<Constraint> constraint;  // per particle
  // kPinned particles only, per particle (empty: all free): 1 for a rotation angle left free,
  // 0 for one held at zero. A pinned plate edge holds the director's tilt along the edge (the
  // edge line cannot tilt: w = 0 along it), the hard simple support of a Mindlin plate; a 2D
  // pin holds nothing.
  std::vector<VecD<Dim - 1>> pinned_rotation_free;
  double spacing = 0, smoothing_ratio = 1.15;
  double density = 0, thickness = 0;
  ElasticSection material;
  double hourglass_factor = 0.002, cfl = 0.5;
  bool hourglass_variational = false;  // true: forces are the gradient of a penalty energy
  VecD<Dim> gravity = VecD<Dim>::Zero();
  double damping_time = 0;              // 0: no damping
  double rotational_inertia_scale = 1;  // > 1 only for static solves
  // Prescribed displacement of kPrescribed particles at time t, and its rate (if unset, the
  // rate is a central difference of the displacement).
  std::function<VecD<Dim>(double)> prescribed_displacement;
  std::function<VecD<Dim>(double)> prescribed_velocity;
  // Ghost particles beyond a clamped/prescribed edge that carry the smooth continuation of the
  // free field instead of the rigid support motion: u_g = u_p + sum_k w_k (u_k - u_p) and
  // rot_g = sum_k w_k rot_k, with weights of a polynomial extrapolation that vanishes on the
  // edge (u = u_p, rot = 0 there). Ghosts with rigid support values only kink the rotation
  // field at the edge, which the wide SPH stencil smears into a rotational compliance of
  // O(h M / EI): a first-order soft clamp. Applied in the listed order, so a ghost may use
  // ghosts listed before it (plate corners). Particles not listed stay rigid.
  struct Extrapolation {
    int ghost;
    std::vector<std::pair<int, double>> source;
  };
  std::vector<Extrapolation> extrapolation;
  // Mirror ghosts beyond a clamped, pinned or prescribed edge: each carries the image of a
  // free particle under the edge's symmetry, u_g = u_p + S (u_k - u_p) (u_p: the support's
  // displacement) and rot_g = rot_sign .* rot_k. A clamp is the reflection across the edge
  // (w even, rotation odd), a pin the 180-degree turn about the edge line (w odd, rotation
  // even). The supported structure is then exactly the symmetric half of a larger free one:
  // every stencil near the edge is complete, and the operator stays variational.
  struct Mirror {
    int ghost, source;
    MatD<Dim> S;
    VecD<Dim - 1> rot_sign;
  };
  std::vector<Mirror> mirror;
  // Share of each particle's mass and energy that belongs to the structure (empty: 1 for all).
  // A particle on a mirror line stands for a full cell of the symmetric structure in every sum
  // but owns half of it (a quarter at a mirrored corner).
  std::vector<double> share;
};

template <int Dim>
struct InterfaceState {
  std::vector<VecD<Dim>> position, velocity, normal;
  std::vector<double> area;
};

template <int Dim>
class ShellModel {
 public:
  static constexpr int R = Dim - 1;  // rotational degrees of freedom
  using Vec = VecD<Dim>;
  using Mat = MatD<Dim>;
  using VecR = Eigen::Matrix<double, R, 1>;

  // The dynamic state; committed and working copies of it.
  struct State {
    double time = 0;
    std::vector<Vec> x, v, a;
    std::vector<VecR> rot, omega, alpha;
  };

  explicit ShellModel(ShellSetup<Dim> setup);

  int size() const { return static_cast<int>(X0_.size()); }
  double stable_dt() const { return dt_stable_; }
  double smoothing_length() const { return h_; }
  const ShellSetup<Dim>& setup() const { return s_; }

  InterfaceState<Dim> interface_state() const;
  void set_external_load(const std::vector<Vec>& force_per_area);
  // Point forces (N) acting at X0[index] + offset (reference configuration): applied to the
  // particle together with the moment of the deformed offset (F_m Q0 offset) on its rotation; in
  // 3D the moment's drilling part (along the normal) is dropped (no drilling rotation).
  void set_point_loads(std::vector<int> index, std::vector<Vec> force, std::vector<Vec> offset);
  void set_pressure(double p) { pressure_ = p; }
  void advance(double tau);
  void commit() { committed_ = work_; }
  // The advanced state is given up: the committed one is the working state again.
  void discard() { work_ = committed_; }
  double committed_time() const { return committed_.time; }

  // Direct state access (initial conditions, prescribed rigid motions in tests).
  State& working_state() { return work_; }
  const State& state() const { return work_; }
  // Recomputes accelerations and diagnostics of the working state (after editing it).
  void refresh();

  Vec normal(int i) const { return normal_of(i, work_.rot[i]); }
  const Vec& reference_position(int i) const { return X0_[i]; }
  const Mat& Fm(int i) const { return Fm_[i]; }
  double max_stress() const;  // max |sigma_ij| over particles and Gauss points (Pa)
  double kinetic_energy() const;
  double strain_energy() const;
  // Energy stored by the hourglass-control penalty (its forces are the gradient of this).
  double hourglass_energy() const;
  // Correction-matrix-corrected gradient of a field given per particle, at particle i, in the
  // initial local frame (tangent components; exposed for the consistency test).
  template <class F>
  Vec local_gradient(int i, F&& field) const;

 private:
  struct Neighbor {
    int j;
    Vec gradW;  // grad_i W(X_i - X_j), global
    Vec Bgrad;  // B_i Q0_i gradW: corrected gradient in i's initial local frame (normal comp 0)
    double W, r0;
  };
  Vec normal_of(int i, const VecR& rot) const;
  // Hourglass penalty stiffnesses (k_x on positions, k_n on the director), see compute_rates.
  std::pair<double, double> hourglass_stiffness() const;
  void build_neighbors();
  void compute_rates(State& s);
  // The steps of compute_rates, in order; nrm holds every particle's director.
  void compute_deformation_gradients(const State& s, const std::vector<Vec>& nrm);
  void compute_stress_resultants(const State& s, const std::vector<Vec>& nrm, double k_x,
                                 double k_n);
  void compute_internal_accelerations(const State& s, const std::vector<Vec>& nrm, double k_x,
                                      double k_n, double inertia, std::vector<Vec>& acc_int,
                                      std::vector<VecR>& gen) const;
  // 3D only: in 2D the offset moment acts on the rotation directly (add_point_loads).
  void add_point_load_director_forces(const State& s, const std::vector<Vec>& nrm, double inertia,
                                      std::vector<VecR>& gen) const;
  // External loads and damping, and the rotation metric that turns gen into alpha.
  void set_accelerations(State& s, const std::vector<Vec>& nrm, const std::vector<Vec>& acc_int,
                         const std::vector<VecR>& gen) const;
  void add_point_loads(State& s, double inertia) const;
  void apply_constraints(State& s) const;
  Vec support_velocity(double t) const;  // of kPrescribed particles

  ShellSetup<Dim> s_;
  double h_ = 0, dt_stable_ = 0, pressure_ = 0;
  std::vector<Vec> X0_;
  // 1 for particles whose strain energy (and mass) belongs to the structure, 0 for
  // extrapolated ghosts (kinematic only).
  std::vector<double> carries_;
  std::vector<Mat> Q0_, BQ_;
  std::vector<std::vector<Neighbor>> nbr_;
  std::vector<Vec> f_ext_;  // per unit area
  std::vector<int> pl_index_;
  std::vector<Vec> pl_force_;
  std::vector<Vec> pl_offset_;
  // Per-step work arrays.
  std::vector<Mat> Fm_, Fn_, NB_, MB_;
  std::vector<Vec> Nz_;
  std::vector<double> energy_density_, max_stress_, hg_energy_;
  State committed_, work_;
};

}  // namespace ffsi::shell

#include "ffsi/shell/shell_model.inl"
