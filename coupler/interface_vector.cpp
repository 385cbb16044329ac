#include "interface_vector.hpp"

#include <cmath>

namespace ffsi::coupling {

std::vector<double> interface_vector(const InterfaceState& s, double dt) {
  std::vector<double> z;
  z.reserve(s.position_size() + s.velocity_size());
  z.insert(z.end(), s.position().begin(), s.position().end());
  for (double u : s.velocity()) z.push_back(dt * u);
  return z;
}

namespace {
void set_normals(InterfaceState& s, const std::vector<double>& n, int dimension) {
  s.clear_normal();
  for (std::size_t i = 0; i < n.size(); i += dimension) {
    double len = 0;
    for (int a = 0; a < dimension; ++a) len += n[i + a] * n[i + a];
    len = std::sqrt(len);
    for (int a = 0; a < dimension; ++a) s.add_normal(len > 0 ? n[i + a] / len : 0.0);
  }
}

// w0 a + w1 b, component by component, for positions, velocities and (then normalised) normals.
InterfaceState combine(const InterfaceState& a, double w0, const InterfaceState& b, double w1,
                       double time, int dimension) {
  InterfaceState s;
  s.set_time(time);
  for (int i = 0; i < a.position_size(); ++i)
    s.add_position(w0 * a.position(i) + w1 * b.position(i));
  for (int i = 0; i < a.velocity_size(); ++i)
    s.add_velocity(w0 * a.velocity(i) + w1 * b.velocity(i));
  std::vector<double> n(a.normal_size());
  for (int i = 0; i < a.normal_size(); ++i) n[i] = w0 * a.normal(i) + w1 * b.normal(i);
  set_normals(s, n, dimension);
  return s;
}
}  // namespace

InterfaceState state_of(const std::vector<double>& z, double dt, const InterfaceState& normals,
                        double time, int dimension) {
  InterfaceState s;
  s.set_time(time);
  const std::size_t half = z.size() / 2;
  for (std::size_t i = 0; i < half; ++i) s.add_position(z[i]);
  for (std::size_t i = half; i < z.size(); ++i) s.add_velocity(z[i] / dt);
  set_normals(s, {normals.normal().begin(), normals.normal().end()}, dimension);
  return s;
}

InterfaceState extrapolated_end(const InterfaceState& committed, const InterfaceState& predicted,
                                double time, int dimension) {
  return combine(committed, -1.0, predicted, 2.0, time, dimension);
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

}  // namespace ffsi::coupling
