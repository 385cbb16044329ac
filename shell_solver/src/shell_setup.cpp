#include "ffsi/shell/shell_setup.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace ffsi::shell {

using casefile::LoadedCase;
using casefile::ShellSection;

Material resolve_material(const LoadedCase& lc, double L) {
  const ShellSection& s = lc.get().shell();
  Material m;
  m.nu = s.poisson_ratio();
  if (s.has_material() == s.has_nondimensional())
    lc.fail(s, "material", "give exactly one of `material` and `nondimensional`");
  const double plane =
      (lc.get().dimension() == 3 || s.section_model() == ShellSection::PLANE_STRAIN)
          ? 1.0 / (1.0 - m.nu * m.nu)
          : 1.0;
  if (s.has_material()) {
    const auto& mm = s.material();
    if (!mm.has_density()) lc.fail(mm, "density", "required");
    if (!mm.has_youngs_modulus()) lc.fail(mm, "youngs_modulus", "required");
    if (!mm.has_thickness()) lc.fail(mm, "thickness", "required");
    m.E = mm.youngs_modulus(), m.density = mm.density(), m.thickness = mm.thickness();
  } else {
    // lambda = rho_s d / (rho_f L) and K_B = E' I / (rho_f U0^2 L^3), I = d^3/12 per unit
    // width: the bending stiffness E' d^3/12 of the model is what is matched (E' = E for a 2D
    // BEAM, E/(1-nu^2) otherwise), so the derived E depends on the section model.
    const auto& g = s.nondimensional();
    m.from_groups = true;
    m.thickness = g.thickness();
    m.density = g.mass_ratio() * g.fluid_density() * L / m.thickness;
    const double EI = g.bending_stiffness() * g.fluid_density() *
                      std::pow(g.reference_velocity(), 2) * std::pow(L, 3);
    m.E = EI * 12.0 / std::pow(m.thickness, 3) / plane;
  }
  m.bending_stiffness = m.E * plane * std::pow(m.thickness, 3) / 12.0;
  return m;
}

namespace {

Constraint to_constraint(ShellSection::Support s) {
  switch (s) {
    case ShellSection::CLAMPED:
      return Constraint::kClamped;
    case ShellSection::PINNED:
      return Constraint::kPinned;
    case ShellSection::PRESCRIBED:
      return Constraint::kPrescribed;
    default:
      return Constraint::kFree;
  }
}

template <int Dim>
VecD<Dim> vec_of(const google::protobuf::RepeatedField<double>& r) {
  VecD<Dim> v = VecD<Dim>::Zero();
  for (int k = 0; k < Dim && k < r.size(); ++k) v(k) = r.Get(k);
  return v;
}

}  // namespace

std::vector<double> edge_extrapolation(double sg, const std::vector<double>& sk, int degree) {
  const int K = static_cast<int>(sk.size()), P = std::min(degree, K);
  Eigen::MatrixXd A(K, P);
  Eigen::RowVectorXd e(P);
  for (int p = 0; p < P; ++p) {
    e(p) = std::pow(sg, p + 1);
    for (int k = 0; k < K; ++k) A(k, p) = std::pow(sk[k], p + 1);
  }
  const Eigen::MatrixXd pinv = A.completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::RowVectorXd w = e * pinv;
  return std::vector<double>(w.data(), w.data() + K);
}

namespace {

// How particles sit against a held edge and what stands beyond it, checked for consistency.
struct EdgeLayout {
  bool nodal, extrapolate, mirror;
  int ghost_layers;
  int degree, points;  // of the EXTRAPOLATED ghosts' fit
};

EdgeLayout resolve_edge_layout(const LoadedCase& lc, const ShellSection& s) {
  EdgeLayout edges;
  edges.nodal = s.placement() == ShellSection::NODAL;
  // Ghost layers beyond a held edge; by default (rigid ghosts) enough for the first free
  // particle's full kernel support (2h).
  edges.extrapolate = s.clamp_model() == ShellSection::EXTRAPOLATED;
  edges.mirror = s.clamp_model() == ShellSection::MIRROR;
  // Layers inside a particle's support 2h, and the ghosts MIRROR needs: those inside the
  // support of a structure particle must have complete stencils themselves.
  const int inside = static_cast<int>(std::ceil(2.0 * s.smoothing_ratio() - 1e-9)) - 1;
  const int ng =
      s.has_ghost_layers()
          ? s.ghost_layers()
          : (edges.mirror ? 2 * inside : static_cast<int>(std::ceil(2.0 * s.smoothing_ratio())));
  edges.ghost_layers = ng;
  if (edges.mirror && !edges.nodal)
    lc.fail(s, "clamp_model", "MIRROR ghosts need placement: NODAL (a particle on the edge line)");
  if (edges.mirror && ng < 2 * inside)
    lc.fail(s, "ghost_layers",
            "MIRROR needs at least " + std::to_string(2 * inside) +
                " ghost layers at this "
                "smoothing_ratio (the ghosts inside 2h need complete stencils)");
  if (edges.extrapolate && edges.nodal)
    lc.fail(s, "clamp_model", "EXTRAPOLATED ghosts are defined for CELL_CENTRED placement only");
  if (edges.extrapolate && ng == 0) lc.fail(s, "ghost_layers", "EXTRAPOLATED needs ghost layers");
  if (!edges.nodal && ng == 0)
    lc.fail(s, "ghost_layers",
            "CELL_CENTRED placement needs ghost layers (no particle lies on the edge line)");
  edges.degree = s.clamp_degree(), edges.points = s.clamp_points();
  return edges;
}

bool is_held(Constraint q) {
  return q == Constraint::kClamped || q == Constraint::kPrescribed;
}

// The 2D beam's particles, in the order of their index i from `first` to `end`.
struct BeamLine {
  int n;
  double dx;
  VecD<2> t, nrm, o;
  Constraint root, tip;
  bool root_ghosts, tip_ghosts;
  int first, last, end;
};

BeamLine resolve_beam_line(const LoadedCase& lc, const EdgeLayout& edges) {
  const casefile::Case& c = lc.get();
  const ShellSection& s = c.shell();
  const auto& bm = s.beam();
  BeamLine line;
  line.n = static_cast<int>(std::lround(c.resolution()));
  if (line.n < 3) lc.fail(c, "resolution", "at least 3 particles along the beam are needed");
  line.dx = bm.length() / line.n;
  line.t = VecD<2>(std::cos(bm.angle()), std::sin(bm.angle()));
  line.nrm = VecD<2>(-line.t(1), line.t(0));
  line.o = vec_of<2>(bm.origin());
  line.root = to_constraint(bm.root_support());
  line.tip = to_constraint(bm.tip_support());
  if (line.tip != Constraint::kFree && line.tip != Constraint::kPinned)
    lc.fail(bm, "tip_support", "only FREE or PINNED is available at the far end");
  // A pin holds the point of the beam on its support line, so a particle must sit there:
  // with CELL_CENTRED placement the nearest particle is half a cell inside (a pin there
  // shortens the span by a spacing, a first-order error), hence NODAL only.
  if (!edges.nodal && (line.root == Constraint::kPinned || line.tip == Constraint::kPinned))
    lc.fail(s, "placement",
            "a PINNED end needs a particle on the support line: use placement: NODAL");
  // CELL_CENTRED: particle i at (i + 1/2) dx, ghosts i < 0 carry a clamped/prescribed support
  // (the clamp line s = 0 lies between particles). NODAL: particle i at i dx up to i = n (the
  // far end), the support is i <= 0 (the particle on the clamp line and ng ghosts). Pinned
  // (NODAL): the end particle is pinned, no ghosts (position fixed, rotation free).
  // MIRROR: ghosts beyond a pinned end too, and the end particles on a mirror line stand for
  // a full cell of which half is the structure's.
  const int ng = edges.ghost_layers;
  line.root_ghosts = is_held(line.root) || (edges.mirror && line.root == Constraint::kPinned);
  line.tip_ghosts = edges.mirror && line.tip == Constraint::kPinned;
  if (edges.mirror && line.n < ng)
    lc.fail(c, "resolution", "MIRROR needs at least ghost_layers particles");
  line.first = line.root_ghosts ? -ng : 0, line.last = edges.nodal ? line.n : line.n - 1;
  line.end = line.tip_ghosts ? line.last + ng : line.last;
  return line;
}

void place_beam_particles(const EdgeLayout& edges, const BeamLine& line, ShellBuild<2>& b) {
  ShellSetup<2>& st = b.setup;
  const double shift = edges.nodal ? 0.0 : 0.5;
  for (int i = line.first; i <= line.end; ++i) {
    st.position.push_back(line.o + (i + shift) * line.dx * line.t);
    st.normal.push_back(line.nrm);
    // NODAL: a particle on a physical end (nothing beyond it) stands for half a cell.
    const bool end = edges.nodal && (i == line.end || i == line.first);
    st.area.push_back(end ? 0.5 * line.dx : line.dx);
    // Only an end with ghosts lies on a mirror line (a free end's half cell is its area).
    if (edges.mirror)
      st.share.push_back(i < 0 || i > line.last ? 0.0
                         : (i == 0 && line.root_ghosts) || (i == line.last && line.tip_ghosts)
                             ? 0.5
                             : 1.0);
    Constraint ci = Constraint::kFree;
    if (line.root_ghosts && (edges.nodal ? i <= 0 : i < 0)) ci = line.root;
    if (line.root == Constraint::kPinned && i == 0) ci = line.root;
    if (line.tip == Constraint::kPinned && i >= line.last) ci = line.tip;
    st.constraint.push_back(ci);
    if (ci == Constraint::kFree)
      b.free_particles.push_back(static_cast<int>(st.position.size()) - 1);
  }
  st.spacing = line.dx;
}

void add_beam_mirrors(const EdgeLayout& edges, const BeamLine& line, ShellSetup<2>& st) {
  // Clamp/prescribed: reflection across the end's normal line (u_t odd, w even, rotation
  // odd); pin: the point reflection (u odd, rotation even).
  auto image = [&](Constraint q) {
    typename ShellSetup<2>::Mirror mr{
        0, 0, MatD<2>(-line.t * line.t.transpose() + line.nrm * line.nrm.transpose()), VecD<1>(-1)};
    if (q == Constraint::kPinned) mr.S = -MatD<2>::Identity(), mr.rot_sign(0) = 1;
    return mr;
  };
  for (int g = 1; g <= edges.ghost_layers; ++g) {
    if (line.root_ghosts) {
      auto mr = image(line.root);
      mr.ghost = -g - line.first, mr.source = g - line.first;
      st.mirror.push_back(mr);
    }
    if (line.tip_ghosts) {
      auto mr = image(line.tip);
      mr.ghost = line.last + g - line.first, mr.source = line.last - g - line.first;
      st.mirror.push_back(mr);
    }
  }
}

void add_beam_extrapolation(const LoadedCase& lc, const EdgeLayout& edges, const BeamLine& line,
                            ShellSetup<2>& st) {
  const int ng = edges.ghost_layers, points = edges.points;
  if (line.n < points)
    lc.fail(lc.get().shell(), "clamp_points", "more than the particles along the beam");
  std::vector<double> sk;
  for (int k = 0; k < points; ++k) sk.push_back((k + 0.5) * line.dx);
  for (int g = 0; g < ng; ++g) {
    const std::vector<double> w = edge_extrapolation(-(g + 0.5) * line.dx, sk, edges.degree);
    typename ShellSetup<2>::Extrapolation ex{ng - 1 - g, {}};
    for (int k = 0; k < points; ++k) ex.source.push_back({ng + k, w[k]});
    st.extrapolation.push_back(ex);
  }
}

void build_beam(const LoadedCase& lc, const EdgeLayout& edges, ShellBuild<2>& b) {
  const ShellSection& s = lc.get().shell();
  if (!s.has_beam()) lc.fail(s, "beam", "a 2D shell needs a `beam`");
  const auto& bm = s.beam();
  b.reference_length = bm.length();
  const BeamLine line = resolve_beam_line(lc, edges);
  b.root = line.o;
  place_beam_particles(edges, line, b);
  if (edges.mirror) add_beam_mirrors(edges, line, b.setup);
  if (line.first < 0 && edges.extrapolate) add_beam_extrapolation(lc, edges, line, b.setup);
  b.tip = line.last - line.first;
  b.root_particle = -line.first;
  b.tip_offset = edges.nodal ? VecD<2>::Zero() : VecD<2>(0.5 * line.dx * line.t);
  double best = 1e300;  // the particle nearest the beam's midpoint
  for (int i : b.free_particles) {
    const double dm = (b.setup.position[i] - line.o - 0.5 * bm.length() * line.t).norm();
    if (dm < best) best = dm, b.center = i;
  }
}

// The 3D plate's grid of cells [x0, x1) x [y0, y1), ghosts included.
struct PlateGrid {
  int nx, ny, nxe, nye, x0, x1, y0, y1;
  double dx;
  VecD<3> o;
  Constraint sup[4];  // x=0, x=length_x, y=0, y=length_y
  bool ghosts[4];     // ghost layers beyond the edge
  // Particle id of grid cell (i, j), ghosts included.
  int id(int i, int j) const { return (j - y0) * (x1 - x0) + (i - x0); }
};

PlateGrid resolve_plate_grid(const LoadedCase& lc, const EdgeLayout& edges) {
  const casefile::Case& c = lc.get();
  const auto& pl = c.shell().plate();
  PlateGrid grid;
  grid.nx = static_cast<int>(std::lround(c.resolution()));
  grid.dx = pl.length_x() / grid.nx;
  grid.ny = static_cast<int>(std::lround(pl.length_y() / grid.dx));
  if (grid.nx < 3 || grid.ny < 3)
    lc.fail(c, "resolution", "at least 3 particles along each side are needed");
  for (int k = 0; k < 4; ++k)
    grid.sup[k] = pl.edge_support_size() ? to_constraint(pl.edge_support(k)) : Constraint::kFree;
  // CELL_CENTRED has no particle on an edge line; a pinned edge would hold nothing (it was
  // silently free before this check).
  for (int k = 0; k < 4 && !edges.nodal; ++k)
    if (grid.sup[k] == Constraint::kPinned)
      lc.fail(pl, "edge_support",
              "a PINNED edge needs particles on the edge line: use placement: NODAL");
  // Cells i in [x0, x1) x [y0, y1): CELL_CENTRED at (i + 1/2) dx with ghosts outside
  // [0, nx) x [0, ny); NODAL at i dx for i in [0, nx] (a particle on each edge line) with the
  // edge-line particles of held edges supported too. Edge supports apply in the order
  // x=0, x=length_x, y=0, y=length_y (a later one wins at corners).
  // MIRROR: ghosts beyond pinned edges too.
  for (int k = 0; k < 4; ++k)
    grid.ghosts[k] = is_held(grid.sup[k]) || (edges.mirror && grid.sup[k] == Constraint::kPinned);
  const int ng = edges.ghost_layers;
  if (edges.mirror && (grid.nx < ng || grid.ny < ng))
    lc.fail(c, "resolution", "MIRROR needs at least ghost_layers particles along each side");
  grid.nxe = edges.nodal ? grid.nx + 1 : grid.nx, grid.nye = edges.nodal ? grid.ny + 1 : grid.ny;
  grid.x0 = grid.ghosts[0] ? -ng : 0, grid.x1 = grid.ghosts[1] ? grid.nxe + ng : grid.nxe;
  grid.y0 = grid.ghosts[2] ? -ng : 0, grid.y1 = grid.ghosts[3] ? grid.nye + ng : grid.nye;
  grid.o = vec_of<3>(pl.origin());
  return grid;
}

void place_plate_particles(const LoadedCase& lc, const EdgeLayout& edges, const PlateGrid& grid,
                           ShellBuild<3>& b) {
  const auto& pl = lc.get().shell().plate();
  ShellSetup<3>& st = b.setup;
  const bool nodal = edges.nodal, mirror = edges.mirror;
  const int nx = grid.nx, ny = grid.ny, nxe = grid.nxe, nye = grid.nye;
  const double shift = nodal ? 0.0 : 0.5, dx = grid.dx;
  const int on = nodal ? 1 : 0;  // NODAL: the edge line itself belongs to a held edge
  double best = 1e300;
  for (int j = grid.y0; j < grid.y1; ++j)
    for (int i = grid.x0; i < grid.x1; ++i) {
      Constraint ci = Constraint::kFree;
      auto edge = [&](bool on_or_beyond, int k) {
        if (on_or_beyond && grid.sup[k] != Constraint::kFree) ci = grid.sup[k];
      };
      edge(i < on, 0), edge(i >= nxe - on, 1), edge(j < on, 2), edge(j >= nye - on, 3);
      // Pinned edge lines hold the director's tilt along themselves. The initial local frame
      // of normal +z is (x, y, z): rot(0) tilts the normal along y, rot(1) along x. So an
      // edge x = const holds rot(0), an edge y = const rot(1); a corner on both holds both.
      VecD<2> free(1, 1);
      auto pin = [&](bool on_line, int k, int held_angle) {
        if (on_line && grid.sup[k] == Constraint::kPinned) free(held_angle) = 0;
      };
      if (mirror)  // without mirror ghosts the one-sided w_t at the edge would lock the twist
        pin(i < on, 0, 0), pin(i >= nxe - on, 1, 0), pin(j < on, 2, 1), pin(j >= nye - on, 3, 1);
      st.pinned_rotation_free.push_back(free);
      if (mirror) {
        const bool gx = i < 0 || i > nx, gy = j < 0 || j > ny;
        double sh = (gx || gy) ? 0.0 : 1.0;
        if ((i == 0 && grid.ghosts[0]) || (i == nx && grid.ghosts[1])) sh *= 0.5;
        if ((j == 0 && grid.ghosts[2]) || (j == ny && grid.ghosts[3])) sh *= 0.5;
        st.share.push_back(sh);
      }
      const VecD<3> p = grid.o + VecD<3>((i + shift) * dx, (j + shift) * dx, 0);
      st.position.push_back(p);
      st.normal.push_back(VecD<3>(0, 0, 1));
      // NODAL: particles on a physical edge (nothing beyond) stand for half a cell per side.
      double area = dx * dx;
      if (nodal && (i == grid.x0 || i == grid.x1 - 1)) area *= 0.5;
      if (nodal && (j == grid.y0 || j == grid.y1 - 1)) area *= 0.5;
      st.area.push_back(area);
      st.constraint.push_back(ci);
      const int id = static_cast<int>(st.position.size()) - 1;
      if (ci == Constraint::kFree) {
        b.free_particles.push_back(id);
        const double dc =
            (p - grid.o - VecD<3>(0.5 * pl.length_x(), 0.5 * pl.length_y(), 0)).norm();
        if (dc < best) best = dc, b.center = id;
      }
    }
  st.spacing = dx;
}

// Image of a ghost cell: reflect i about the edge line it lies beyond (x = 0 or x = nx),
// likewise j; the maps of the two directions compose at corners. In the plate's frame
// (x, y, z; rot(0) tilts the normal along y, rot(1) along x): a clamp across x = const is
// diag(-1, 1, 1) with rot(1) odd, a pin about the line x = const diag(-1, 1, -1) with
// rot(0) odd; likewise for y.
void add_plate_mirrors(const PlateGrid& grid, ShellSetup<3>& st) {
  const int nx = grid.nx, ny = grid.ny;
  for (int j = grid.y0; j < grid.y1; ++j)
    for (int i = grid.x0; i < grid.x1; ++i) {
      typename ShellSetup<3>::Mirror mr{grid.id(i, j), 0, MatD<3>::Identity(), VecD<2>(1, 1)};
      int si = i, sj = j;
      auto apply = [&](int k, int axis) {
        const bool pin = grid.sup[k] == Constraint::kPinned;
        mr.S(axis, axis) *= -1;
        if (pin) mr.S(2, 2) *= -1;
        // rot(0) tilts along y, rot(1) along x: a clamp flips the tilt across its line, a
        // pin the tilt along it.
        const int tilt_across = axis == 0 ? 1 : 0;
        mr.rot_sign(pin ? 1 - tilt_across : tilt_across) *= -1;
      };
      if (i < 0) si = -i, apply(0, 0);
      if (i > nx) si = 2 * nx - i, apply(1, 0);
      if (j < 0) sj = -j, apply(2, 1);
      if (j > ny) sj = 2 * ny - j, apply(3, 1);
      if (si == i && sj == j) continue;  // a structure particle
      mr.source = grid.id(si, sj);
      st.mirror.push_back(mr);
    }
}

void add_plate_extrapolation(const LoadedCase& lc, const EdgeLayout& edges, const PlateGrid& grid,
                             ShellSetup<3>& st) {
  const int nx = grid.nx, ny = grid.ny, ng = edges.ghost_layers, points = edges.points;
  if (nx < points || ny < points)
    lc.fail(lc.get().shell(), "clamp_points", "more than the particles along a plate side");
  std::vector<double> sk;
  for (int k = 0; k < points; ++k) sk.push_back((k + 0.5) * grid.dx);
  std::vector<std::vector<double>> wg(ng);
  for (int g = 0; g < ng; ++g) wg[g] = edge_extrapolation(-(g + 0.5) * grid.dx, sk, edges.degree);
  // The ghost at cell `ghost` extrapolated from the cells source(0..points-1) inside.
  auto add = [&](int g, int ghost, auto source) {
    typename ShellSetup<3>::Extrapolation ex{ghost, {}};
    for (int k = 0; k < points; ++k) ex.source.push_back({source(k), wg[g][k]});
    st.extrapolation.push_back(ex);
  };
  // x-edges first (rows j inside the plate), then y-edges over all columns: corner ghosts
  // extrapolate in y from the x-edge ghosts already set.
  for (int j = 0; j < ny; ++j)
    for (int g = 0; g < ng; ++g) {
      if (is_held(grid.sup[0])) add(g, grid.id(-1 - g, j), [&](int k) { return grid.id(k, j); });
      if (is_held(grid.sup[1]))
        add(g, grid.id(nx + g, j), [&](int k) { return grid.id(nx - 1 - k, j); });
    }
  for (int i = grid.x0; i < grid.x1; ++i)
    for (int g = 0; g < ng; ++g) {
      if (is_held(grid.sup[2])) add(g, grid.id(i, -1 - g), [&](int k) { return grid.id(i, k); });
      if (is_held(grid.sup[3]))
        add(g, grid.id(i, ny + g), [&](int k) { return grid.id(i, ny - 1 - k); });
    }
}

void build_plate(const LoadedCase& lc, const EdgeLayout& edges, ShellBuild<3>& b) {
  const ShellSection& s = lc.get().shell();
  if (!s.has_plate()) lc.fail(s, "plate", "a 3D shell needs a `plate`");
  const auto& pl = s.plate();
  if (pl.edge_support_size() != 0 && pl.edge_support_size() != 4)
    lc.fail(pl, "edge_support", "give 4 supports (x=0, x=length_x, y=0, y=length_y) or none");
  b.reference_length = pl.length_x();
  const PlateGrid grid = resolve_plate_grid(lc, edges);
  b.root = grid.o;
  place_plate_particles(lc, edges, grid, b);
  if (edges.mirror) add_plate_mirrors(grid, b.setup);
  if (edges.extrapolate) add_plate_extrapolation(lc, edges, grid, b.setup);
}

// The material, the solver's settings and the static solve.
template <int Dim>
void set_material_and_solver(const LoadedCase& lc, ShellBuild<Dim>& b) {
  const casefile::Case& c = lc.get();
  const ShellSection& s = c.shell();
  ShellSetup<Dim>& st = b.setup;
  b.material = resolve_material(lc, b.reference_length);
  st.smoothing_ratio = s.smoothing_ratio();
  st.density = b.material.density;
  st.thickness = b.material.thickness;
  st.material.E = b.material.E;
  st.material.nu = b.material.nu;
  st.material.kappa = s.shear_correction();
  st.material.plane_strain = s.section_model() == ShellSection::PLANE_STRAIN;
  st.hourglass_factor = s.hourglass_factor();
  st.hourglass_variational = s.hourglass_model() == ShellSection::VARIATIONAL;
  st.cfl = s.cfl();
  if (c.gravity_size()) st.gravity = vec_of<Dim>(c.gravity());
  if (s.has_static_solve()) {
    st.damping_time = s.static_solve().damping_time();
    if (std::none_of(st.constraint.begin(), st.constraint.end(),
                     [](Constraint q) { return q != Constraint::kFree; }))
      lc.fail(s, "static_solve",
              "a damped static solve needs a support (clamped, pinned or prescribed); this "
              "structure has none");
    if (s.static_solve().scale_rotational_inertia()) {
      // Equilibrium does not depend on inertia: raise the director's rotational inertia until
      // its shear mode is no faster than the particle-scale wave (a static-solve speed-up only).
      const double G = st.material.G(), c2 = st.material.in_plane_modulus(Dim) / st.density;
      const double ws2 = 12 * st.material.kappa * G / (st.density * st.thickness * st.thickness);
      st.rotational_inertia_scale = std::max(1.0, ws2 / (4 * c2 / (st.spacing * st.spacing)));
    }
  }
}

template <int Dim>
void set_prescribed_motion(const LoadedCase& lc, ShellSetup<Dim>& st) {
  const ShellSection& s = lc.get().shell();
  const bool any_prescribed =
      std::any_of(st.constraint.begin(), st.constraint.end(),
                  [](Constraint q) { return q == Constraint::kPrescribed; });
  if (any_prescribed && !s.has_prescribed_motion())
    lc.fail(s, "prescribed_motion", "a PRESCRIBED support needs `prescribed_motion`");
  if (!any_prescribed && s.has_prescribed_motion())
    lc.fail(s.prescribed_motion(), "velocity",
            "`prescribed_motion` is given but no support is PRESCRIBED");
  if (s.has_prescribed_motion()) {
    const VecD<Dim> vel = vec_of<Dim>(s.prescribed_motion().velocity());
    const VecD<Dim> amp = vec_of<Dim>(s.prescribed_motion().amplitude());
    const double f = s.prescribed_motion().frequency();
    st.prescribed_displacement = [vel, amp, f](double t) -> VecD<Dim> {
      return vel * t + amp * std::sin(2 * M_PI * f * t);
    };
    st.prescribed_velocity = [vel, amp, f](double t) -> VecD<Dim> {
      return vel + amp * (2 * M_PI * f * std::cos(2 * M_PI * f * t));
    };
  } else {
    st.prescribed_displacement = [](double) -> VecD<Dim> { return VecD<Dim>::Zero(); };
  }
}

// Each point load goes to the free particle nearest its position.
template <int Dim>
void place_point_loads(const LoadedCase& lc, ShellBuild<Dim>& b) {
  const ShellSection& s = lc.get().shell();
  const ShellSetup<Dim>& st = b.setup;
  for (int k = 0; k < s.point_load_size(); ++k) {
    const VecD<Dim> p = vec_of<Dim>(s.point_load(k).position());
    int best = -1;
    double bd = 1e300;
    for (int i : b.free_particles)
      if ((st.position[i] - p).norm() < bd) bd = (st.position[i] - p).norm(), best = i;
    if (best < 0 || bd > st.spacing)
      lc.fail(s.point_load(k), "position", "no free particle within one spacing of this point");
    b.load_index.push_back(best);
    b.load_force.push_back(vec_of<Dim>(s.point_load(k).force()));
    b.load_offset.push_back(p - st.position[best]);
  }
}

}  // namespace

template <int Dim>
ShellBuild<Dim> build_shell(const LoadedCase& lc) {
  const casefile::Case& c = lc.get();
  if (!c.has_shell()) lc.fail(c, "shell", "this case has no shell section");
  if (!c.has_resolution())
    lc.fail(c, "resolution", "required by the shell (particles along the reference length)");
  ShellBuild<Dim> b;
  const EdgeLayout edges = resolve_edge_layout(lc, c.shell());
  if constexpr (Dim == 2)
    build_beam(lc, edges, b);
  else
    build_plate(lc, edges, b);
  set_material_and_solver(lc, b);
  set_prescribed_motion(lc, b.setup);
  place_point_loads(lc, b);
  return b;
}

template <int Dim>
std::vector<casefile::DerivedQuantity> derived_quantities(const ShellBuild<Dim>& b,
                                                          const ShellModel<Dim>& m) {
  return {{"shell.youngs_modulus", b.material.E, "Pa"},
          {"shell.density", b.material.density, "kg/m^3"},
          {"shell.thickness", b.material.thickness, "m"},
          {"shell.bending_stiffness_per_width", b.material.bending_stiffness, "N m"},
          {"shell.particles", double(m.size()), "1"},
          {"shell.free_particles", double(b.free_particles.size()), "1"},
          {"shell.spacing", b.setup.spacing, "m"},
          {"shell.smoothing_length", m.smoothing_length(), "m"},
          {"shell.stable_dt", m.stable_dt(), "s"},
          {"shell.rotational_inertia_scale", b.setup.rotational_inertia_scale, "1"}};
}

template ShellBuild<2> build_shell<2>(const LoadedCase&);
template ShellBuild<3> build_shell<3>(const LoadedCase&);
template std::vector<casefile::DerivedQuantity> derived_quantities<2>(const ShellBuild<2>&,
                                                                      const ShellModel<2>&);
template std::vector<casefile::DerivedQuantity> derived_quantities<3>(const ShellBuild<3>&,
                                                                      const ShellModel<3>&);

}  // namespace ffsi::shell
