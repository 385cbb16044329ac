#include "setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ffsi::fluid {

namespace {

V<2> vec2(const google::protobuf::RepeatedField<double>& r, const V<2>& fallback = V<2>::zero()) {
  if (r.size() < 2) return fallback;
  V<2> v;
  v[0] = static_cast<Real>(r.Get(0));
  v[1] = static_cast<Real>(r.Get(1));
  return v;
}

// Distance from x to the segment p0-p1.
double seg_distance(const V<2>& x, const V<2>& p0, const V<2>& p1) {
  const V<2> d = p1 - p0;
  double t = dot(x - p0, d) / dot(d, d);
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  return norm(x - (p0 + Real(t) * d));
}

// The turbulence section: the model's parameters and the initial k, eps of every particle.
void set_turbulence(const casefile::LoadedCase& loaded, Scene2& s) {
  const auto& F = loaded.get().fluid();
  const auto& T = F.turbulence();
  if (T.model() != casefile::Turbulence::K_EPSILON) return;
  auto& ke = s.params.ke;
  ke.on = true;
  ke.wall_functions = T.wall_functions();
  const bool direct = T.has_k0() || T.has_eps0(),
             paper = T.has_intensity() || T.has_viscosity_ratio();
  if (direct == paper)
    loaded.fail(
        T, direct ? "intensity" : "k0",
        "give either k0 and eps0, or intensity and viscosity_ratio (not both, not neither)");
  double k = 0, eps = 0;
  if (direct) {
    if (!T.has_k0() || !T.has_eps0())
      loaded.fail(T, T.has_k0() ? "eps0" : "k0", "k0 and eps0 go together");
    k = T.k0(), eps = T.eps0();
    if (k > 0 && !(eps > 0))
      loaded.fail(T, "eps0", "eps0 must be > 0 when k0 > 0 (nu_t = c_mu k^2 / eps)");
  } else {
    if (!T.has_intensity() || !T.has_viscosity_ratio())
      loaded.fail(T, T.has_intensity() ? "viscosity_ratio" : "intensity",
                  "intensity and viscosity_ratio go together");
    if (!(F.viscosity() > 0))
      loaded.fail(F, "viscosity", "viscosity_ratio needs a positive laminar viscosity");
    const auto st = inflow_from_ratio<double>(KEpsilonConstants<double>{}, F.reference_velocity(),
                                              T.intensity(), T.viscosity_ratio(), F.viscosity());
    k = st.k, eps = st.eps;
  }
  ke.k_in = Real(k);
  ke.eps_in = Real(eps);
  s.fluid.k.assign(s.fluid.x.size(), ke.k_in);
  s.fluid.eps.assign(s.fluid.x.size(), ke.eps_in);
}

using FS = casefile::FluidSection;

Extrapolation extrapolation(FS::Extrapolation e) {
  return e == FS::LINEAR      ? Extrapolation::kLinear
         : e == FS::REFERENCE ? Extrapolation::kReference
                              : Extrapolation::kZeroGradient;
}

// The inflow/outflow sections: checks a schema cannot express, then the solver's description.
// `msg` is the Inflow or Outflow message (for located errors).
OpenBoundary<2> open_boundary(const casefile::LoadedCase& loaded,
                              const google::protobuf::Message& msg, OpenType type, int axis,
                              FS::Face face, int layers, const FluidParams<2>& P) {
  const char* what = type == OpenType::kInflow ? "inflow" : "outflow";
  if (axis >= 2) loaded.fail(msg, "axis", std::string(what) + " axis must be 0 or 1 in 2D");
  if (P.periodic[axis])
    loaded.fail(msg, "axis",
                std::string(what) + " on axis " + std::to_string(axis) +
                    ", which is periodic: an open boundary needs a non-periodic axis");
  OpenBoundary<2> b;
  b.type = type;
  b.axis = axis;
  b.side = face == FS::HI ? 1 : -1;
  b.face = face == FS::HI ? P.hi[axis] : P.lo[axis];
  b.thick = Real(layers) * P.dx;
  const Real support = P.kernel().support();
  if (b.thick < support * Real(1 - 1e-6))
    loaded.fail(msg, "layers",
                std::string(what) + " buffer of " + std::to_string(layers) + " layers (" +
                    std::to_string(b.thick) + " m) is thinner than the kernel support 3h = " +
                    std::to_string(support) + " m: interior particles would lack neighbours");
  // Transverse extent (inflow lattice, parabolic profile): that of the fluid blocks, which for a
  // channel is the space between its walls.
  const auto& F = loaded.get().fluid();
  for (int a = 0; a < 2; ++a) {
    b.span_lo[a] = P.hi[a];
    b.span_hi[a] = P.lo[a];
    for (const auto& blk : F.block())
      if (blk.lo_size() == 2 && blk.hi_size() == 2) {
        b.span_lo[a] = std::min(b.span_lo[a], Real(blk.lo(a)));
        b.span_hi[a] = std::max(b.span_hi[a], Real(blk.hi(a)));
      }
    if (!(b.span_hi[a] > b.span_lo[a])) loaded.fail(F, "block", "no fluid block to span");
  }
  return b;
}

}  // namespace

namespace {

// The inflow buffer is filled here on its own lattice (aligned with the domain face, so that
// emitted particles continue it) over the domain's transverse extent, replacing block particles
// there; block particles in the outflow buffer become outflow particles.
template <class Keep>
void add_open_boundary_particles(const casefile::LoadedCase& loaded, Scene2& s, const Keep& keep) {
  const auto& P = s.params;
  FluidHost<2> out;
  for (std::size_t i = 0; i < s.fluid.x.size(); ++i) {
    std::uint8_t kind = kFluid;
    bool drop = false;
    for (int k = 0; k < s.open.count; ++k) {
      const auto& b = s.open.b[k];
      if (b.depth(s.fluid.x[i]) <= 0) continue;
      if (b.type == OpenType::kInflow)
        drop = true;
      else
        kind = kOutflow;
    }
    if (drop) continue;
    out.x.push_back(s.fluid.x[i]);
    out.u.push_back(s.fluid.u[i]);
    out.rho.push_back(s.fluid.rho[i]);
    out.kind.push_back(kind);
  }
  for (int k = 0; k < s.open.count; ++k) {
    const auto& b = s.open.b[k];
    if (b.type != OpenType::kInflow) continue;
    V<2> lo = b.span_lo, hi = b.span_hi;
    lo[b.axis] = b.side < 0 ? b.face : b.plane();
    hi[b.axis] = b.side < 0 ? b.plane() : b.face;
    auto buf = lattice<2>(lo, hi, P.dx, P.rho0, keep,
                          [&](const V<2>& x) { return b.inflow_velocity(x, 0); });
    if (buf.x.empty())
      loaded.fail(loaded.get().fluid().inflow(), "axis", "the inflow buffer holds no particles");
    out.x.insert(out.x.end(), buf.x.begin(), buf.x.end());
    out.u.insert(out.u.end(), buf.u.begin(), buf.u.end());
    out.rho.insert(out.rho.end(), buf.rho.begin(), buf.rho.end());
    out.kind.insert(out.kind.end(), buf.x.size(), kBuffer);
  }
  s.fluid = std::move(out);
}

// What the fluid solver needs of any case before it reads the fluid section.
void check_fluid_case(const casefile::LoadedCase& loaded) {
  const auto& c = loaded.get();
  if (!c.has_fluid()) loaded.fail(c, "fluid", "the case has no fluid section");
  const auto& F = c.fluid();
  if (c.dimension() != 2)
    loaded.fail(c, "dimension", "ffsi-fluid runs 2D cases only so far (the core compiles 3D)");
  if (!c.has_resolution()) loaded.fail(c, "resolution", "required by the fluid solver");
  if (!c.has_end_time() && F.analysis() != casefile::FluidSection::WALL_GRADIENT)
    loaded.fail(c, "end_time", "required by the fluid solver");
}

// Density, spacing, smoothing length, viscosity and the equation of state, whose sound speed
// must keep the flow weakly compressible.
void set_fluid_properties(const casefile::LoadedCase& loaded, Scene2& s) {
  const auto& c = loaded.get();
  const auto& F = c.fluid();
  auto& P = s.params;
  P.rho0 = F.density();
  P.dx = F.reference_length() / c.resolution();
  P.h = F.h_over_dx() * P.dx;
  P.mass = P.rho0 * P.dx * P.dx;
  P.nu = F.viscosity();
  P.c = F.has_sound_speed() ? F.sound_speed() : F.reference_velocity() / F.mach();
  P.B = P.rho0 * P.c * P.c / 7;  // Tait, gamma = 7 (the solver sets the same)
  s.mach = F.reference_velocity() / P.c;
  const char* mach_field = F.has_sound_speed() ? "sound_speed" : "mach";
  if (s.mach > 0.5 + 1e-12)
    loaded.fail(F, mach_field, "Mach number U/c = " + std::to_string(s.mach) + " exceeds 0.5");
  if (s.mach > 0.1 + 1e-12) {
    if (!F.allow_high_mach())
      loaded.fail(F, mach_field,
                  "Mach number U/c = " + std::to_string(s.mach) +
                      " exceeds 0.1 (set allow_high_mach: true for a study, docs/studies.md)");
    std::fprintf(stderr,
                 "ffsi-fluid: WARNING: Mach number U/c = %g > 0.1 accepted (allow_high_mach)\n",
                 s.mach);
  }
}

// The scheme's switches and coefficients.
void set_scheme_options(const casefile::LoadedCase& loaded, FluidParams<2>& P) {
  const auto& F = loaded.get().fluid();
  P.cfl = F.cfl();
  P.delta = F.delta_sph();
  P.shift_A = F.shifting();
  P.u_ref = F.reference_velocity();
  P.bulk_alpha = F.acoustic_bulk_viscosity();
  if (P.bulk_alpha > 0 && !F.has_turbulence())
    loaded.fail(F, "acoustic_bulk_viscosity",
                "needs the k-epsilon model (fluid.turbulence): its prepass supplies div u; the "
                "laminar path has none");
  P.normal_flux = F.normal_flux_correction();
  P.guard = F.guard_clearance();
  P.pressure_form =
      F.pressure_form() == casefile::FluidSection::SYMMETRIC         ? PressureForm::kSymmetric
      : F.pressure_form() == casefile::FluidSection::TENSILE_CONTROL ? PressureForm::kTensileControl
                                                                     : PressureForm::kDifference;
}

// Gravity on the fluid and the resistance term that balances it.
void set_body_force(const casefile::LoadedCase& loaded, FluidParams<2>& P) {
  const auto& c = loaded.get();
  const auto& F = c.fluid();
  if (!F.apply_gravity() && F.has_resistance_velocity())
    loaded.fail(F, "apply_gravity",
                "apply_gravity: false leaves the resistance term (resistance_velocity) without "
                "the gravity that balances it");
  if (c.gravity_size() >= 2 && F.apply_gravity()) P.g = vec2(c.gravity());
  if (F.has_resistance_velocity()) P.resist = norm(P.g) / F.resistance_velocity();
}

void set_domain(const casefile::LoadedCase& loaded, FluidParams<2>& P) {
  const auto& F = loaded.get().fluid();
  if (F.domain_lo_size() != 2 || F.domain_hi_size() != 2)
    loaded.fail(F, "domain_lo", "domain_lo and domain_hi need 2 values each");
  P.lo = vec2(F.domain_lo());
  P.hi = vec2(F.domain_hi());
  for (int a = 0; a < 2; ++a) {
    if (!(P.hi[a] > P.lo[a]))
      loaded.fail(F, "domain_hi", "domain_hi must exceed domain_lo on every axis");
    P.periodic[a] = a < F.periodic_size() && F.periodic(a);
  }
}

void check_neighbor_count(const casefile::LoadedCase& loaded, Scene2& s) {
  const auto& F = loaded.get().fluid();
  // Neighbours in a full support on the lattice: too few is bad input (min_neighbors).
  const double r = 3 * F.h_over_dx();
  s.neighbors = M_PI * r * r - 1;
  if (s.neighbors < F.min_neighbors())
    loaded.fail(
        F, "h_over_dx",
        "only ~" + std::to_string(int(s.neighbors)) + " neighbours, fewer than min_neighbors");
}

void add_inflow(const casefile::LoadedCase& loaded, Scene2& s) {
  const auto& in = loaded.get().fluid().inflow();
  auto b =
      open_boundary(loaded, in, OpenType::kInflow, in.axis(), in.face(), in.layers(), s.params);
  b.speed = Real(in.velocity());
  b.ramp = Real(in.ramp_time());
  b.profile =
      in.profile() == FS::Inflow::PARABOLIC ? InflowProfile::kParabolic : InflowProfile::kUniform;
  b.density = extrapolation(in.density());
  b.mean_time = Real(in.non_reflecting_time());
  if (b.mean_time > 0 && in.density() == FS::REFERENCE)
    loaded.fail(in, "non_reflecting_time",
                "a non-reflecting inlet needs the buffer's pressure: density REFERENCE fixes it");
  s.open.b[s.open.count++] = b;
}

void add_outflow(const casefile::LoadedCase& loaded, Scene2& s) {
  const auto& F = loaded.get().fluid();
  const auto& P = s.params;
  const auto& out = F.outflow();
  auto b = open_boundary(loaded, out, OpenType::kOutflow, out.axis(), out.face(), out.layers(), P);
  if (out.velocity() == FS::REFERENCE)
    loaded.fail(out, "velocity", "REFERENCE applies to the density only");
  b.velocity = extrapolation(out.velocity());
  b.density = extrapolation(out.density());
  if (out.has_pressure())
    b.rho_out = P.rho0 * std::pow(Real(out.pressure()) / P.B + 1, Real(1) / 7);
  if (F.has_inflow()) {
    const auto& in = s.open.b[0];
    if (in.axis == b.axis && in.side == b.side)
      loaded.fail(
          out, "face",
          "inflow and outflow on the same side (axis " + std::to_string(b.axis) + ", same face)");
    if (in.axis == b.axis && in.thick + b.thick >= P.hi[b.axis] - P.lo[b.axis])
      loaded.fail(out, "layers", "the inflow and outflow buffers leave no interior");
  }
  s.open.b[s.open.count++] = b;
}

// The region a wall takes from the fluid: a disc, or a segment a to b.
struct Solid {
  bool circle;
  V<2> a, b;
  double r;
};

// The walls' particles, and the solids they bound.
std::vector<Solid> add_walls(const casefile::LoadedCase& loaded, Scene2& s) {
  const auto& F = loaded.get().fluid();
  const auto& P = s.params;
  std::vector<Solid> solids;
  for (int i = 0; i < F.wall_size(); ++i) {
    const auto& w = F.wall(i);
    const V<2> vel = vec2(w.velocity());
    if (w.shape() == casefile::FluidSection::Wall::CIRCLE) {
      if (w.center_size() != 2 || !w.has_radius())
        loaded.fail(F, "wall", "a circle needs center (2) and radius", i);
      s.walls.push_back(wall_circle(w.name(), vec2(w.center()), w.radius(), P.dx, w.no_slip()));
      for (auto& u : s.walls.back().u) u = vel;
      solids.push_back({true, vec2(w.center()), V<2>::zero(), w.radius()});
    } else {
      if (w.p0_size() != 2 || w.p1_size() != 2)
        loaded.fail(F, "wall", "a segment needs p0 and p1 (2 values each)", i);
      if (w.side() == 0) loaded.fail(F, "wall", "side must be +1 or -1", i);
      if (norm(vec2(w.p1()) - vec2(w.p0())) < P.dx)
        loaded.fail(F, "wall", "segment shorter than one spacing", i);
      s.walls.push_back(wall_segment(w.name(), vec2(w.p0()), vec2(w.p1()), P.dx, Real(w.side()),
                                     vel, w.no_slip(), w.two_sided()));
      solids.push_back({false, vec2(w.p0()), vec2(w.p1()), 0});
    }
    for (auto& x : s.walls.back().x)
      for (int a = 0; a < 2; ++a)
        if (x[a] < P.lo[a] || x[a] > P.hi[a])
          loaded.fail(F, "wall", "wall particles outside the domain box", i);
  }
  return solids;
}

// Walls that cross each other (circles against segments or circles) are bad input; segments
// may meet at corners.
void check_walls_do_not_cross(const casefile::LoadedCase& loaded, const std::vector<Solid>& solids,
                              double dx) {
  const auto& F = loaded.get().fluid();
  for (std::size_t i = 0; i < solids.size(); ++i)
    for (std::size_t j = 0; j < solids.size(); ++j) {
      if (i == j || !solids[i].circle) continue;
      const auto& ci = solids[i];
      const double d = solids[j].circle ? norm(ci.a - solids[j].a) - solids[j].r
                                        : seg_distance(ci.a, solids[j].a, solids[j].b);
      if (d < ci.r + dx)
        loaded.fail(F, "wall",
                    "walls intersect: " + F.wall(int(i)).name() + " and " + F.wall(int(j)).name(),
                    int(i));
    }
}

// The blocks' lattice particles that `keep` accepts, at the blocks' velocity and pressure.
template <class Keep>
void add_fluid_blocks(const casefile::LoadedCase& loaded, Scene2& s, const Keep& keep) {
  const auto& F = loaded.get().fluid();
  const auto& P = s.params;
  if (F.block_size() == 0) loaded.fail(F, "block", "at least one fluid block is needed");
  for (int i = 0; i < F.block_size(); ++i) {
    const auto& b = F.block(i);
    if (b.lo_size() != 2 || b.hi_size() != 2)
      loaded.fail(F, "block", "lo and hi need 2 values each", i);
    const V<2> lo = vec2(b.lo()), hi = vec2(b.hi());
    for (int a = 0; a < 2; ++a)
      if (lo[a] < P.lo[a] - 1e-9 || hi[a] > P.hi[a] + 1e-9)
        loaded.fail(F, "block", "block outside the domain box", i);
    const V<2> vel = vec2(b.velocity());
    auto blk = lattice<2>(lo, hi, P.dx, P.rho0, keep, [&](const V<2>&) { return vel; });
    const Real B = P.rho0 * P.c * P.c / 7;
    for (auto& r : blk.rho) r = P.rho0 * std::pow(Real(b.pressure()) / B + 1, Real(1) / 7);
    if (b.init() == casefile::FluidSection::Block::TAYLOR_GREEN)
      taylor_green_init(blk, P, F.reference_length(), F.reference_velocity());
    s.fluid.x.insert(s.fluid.x.end(), blk.x.begin(), blk.x.end());
    s.fluid.u.insert(s.fluid.u.end(), blk.u.begin(), blk.u.end());
    s.fluid.rho.insert(s.fluid.rho.end(), blk.rho.begin(), blk.rho.end());
  }
  if (s.fluid.x.empty()) loaded.fail(F, "block", "the blocks contain no fluid particles");
}

}  // namespace

Scene2 build_scene(const casefile::LoadedCase& loaded) {
  check_fluid_case(loaded);
  const auto& c = loaded.get();
  const auto& F = c.fluid();
  Scene2 s;
  auto& P = s.params;
  set_fluid_properties(loaded, s);
  set_scheme_options(loaded, P);
  set_body_force(loaded, P);
  set_domain(loaded, P);
  check_neighbor_count(loaded, s);

  // Open boundaries (validated before any particle is placed).
  if (F.has_inflow()) add_inflow(loaded, s);
  if (F.has_outflow()) add_outflow(loaded, s);

  // Walls first: fluid is not placed inside solids or on top of walls.
  const std::vector<Solid> solids = add_walls(loaded, s);
  check_walls_do_not_cross(loaded, solids, P.dx);

  mark_attached_ends(s.walls, P.dx);
  const Real dmin = Real(0.45) * P.dx;  // lattice particles sit dx/2 from walls on cell faces
  auto keep = [&](const V<2>& x) {
    for (const auto& so : solids) {
      if (so.circle && norm(x - so.a) < so.r + dmin) return false;
      if (!so.circle && seg_distance(x, so.a, so.b) < dmin) return false;
    }
    return true;
  };
  add_fluid_blocks(loaded, s, keep);
  add_open_boundary_particles(loaded, s, keep);
  if (F.has_turbulence()) set_turbulence(loaded, s);
  s.end_time = c.has_end_time() ? c.end_time() : 0;
  return s;
}

std::vector<casefile::DerivedQuantity> derived_quantities(const Scene2& s) {
  const auto& P = s.params;
  std::size_t nw = 0;
  for (auto& w : s.walls) nw += w.x.size();
  Real dt = P.cfl * P.h / P.c;
  if (P.nu > 0) dt = std::min(dt, Real(0.125) * P.h * P.h / P.nu);
  std::vector<casefile::DerivedQuantity> q = {
      {"fluid_particles", double(s.fluid.x.size()), "1"},
      {"wall_particles", double(nw), "1"},
      {"dx", P.dx, "m"},
      {"h", P.h, "m"},
      {"sound_speed", P.c, "m/s"},
      {"mach", s.mach, "1"},
      {"neighbors_full_support", s.neighbors, "1"},
      {"dt_estimate", dt, "s"},
      {"steps_estimate", s.end_time > 0 ? std::ceil(s.end_time / dt) : 0.0, "1"}};
  if (norm(P.g) > 0 || P.resist > 0) {  // only where the fluid feels a body force
    q.push_back({"fluid_gravity", norm(P.g), "m/s^2"});
    q.push_back({"resistance_rate", P.resist, "1/s"});
  }
  if (P.ke.on) {  // only with the model: laminar cases print what they printed before
    q.push_back({"k_inflow", P.ke.k_in, "m^2/s^2"});
    q.push_back({"eps_inflow", P.ke.eps_in, "m^2/s^3"});
    q.push_back({"nut_over_nu_inflow",
                 P.nu > 0 ? eddy_viscosity(P.ke.c, P.ke.k_in, P.ke.eps_in) / P.nu : 0.0, "1"});
  }
  return q;
}

}  // namespace ffsi::fluid
