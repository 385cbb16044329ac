// Stand-in STRUCTURE: a free chain of N point masses joined by springs (internal forces only,
// so its momentum changes exactly by the impulse of the loads). Follows the protocol exactly:
// every PREDICT/CORRECT restarts from the committed state, a repeated CORRECT of an implicitly
// coupled run (coupling.implicit, common.hpp) included. Knobs: FFSI_STANDIN_N (16),
// FFSI_STANDIN_DT (1e-3 s, its dt proposal), FFSI_STANDIN_SUBSTEPS (4).
#include <cmath>
#include <fstream>
#include <vector>

#include "common.hpp"

using namespace ffsi::coupling;

int main(int argc, char** argv) {
  auto args = standin::parse(argc, argv, "standin-structure");
  std::ofstream out;
  try {
    auto loaded = ffsi::casefile::load_case(args.case_path);
    const auto& c = loaded.get();
    const int d = c.dimension();
    const int n = int(standin::env_double("FFSI_STANDIN_N", 16));
    const double dt0 = standin::env_double("FFSI_STANDIN_DT", 1e-3);
    const int sub = int(standin::env_double("FFSI_STANDIN_SUBSTEPS", 4));
    const double m = 0.01, k = 50.0, spacing = 0.01, area = spacing;
    std::vector<double> x(n * d, 0.0), v(n * d, 0.0);
    for (int i = 0; i < n; ++i) x[i * d] = i * spacing;
    std::vector<double> x0 = x, xc = x, vc = v;  // committed state

    InterfaceDefinition def;
    for (int i = 0; i < n; ++i) {
      for (int a = 0; a < d; ++a) def.add_reference_position(x0[i * d + a]);
      def.add_area(area);
      def.add_thickness(0.001);
      def.add_id(i);
    }
    auto state_msg = [&](double t) {
      InterfaceState s;
      s.set_time(t);
      for (int i = 0; i < n * d; ++i) {
        s.add_position(x[i]);
        s.add_velocity(v[i]);
        s.add_normal(i % d == 1 ? 1.0 : 0.0);
      }
      return s;
    };
    Participant p(standin::config(c, STRUCTURE, "standin-structure"));
    p.initialize_structure(def, state_msg(0), dt0);
    out.open(args.out + "/structure.csv");
    out.precision(17);
    for (;;) {
      Command cmd = p.next();
      if (cmd.stage == COMMIT) {
        xc = x, vc = v;
        if (cmd.write_output) {
          out << cmd.target_time();
          for (double q : x) out << ',' << q;
          out << '\n';
          out.flush();
        }
        p.committed(dt0);
        if (cmd.stop) break;
        continue;
      }
      x = xc, v = vc;  // restart from t^n
      const auto& f = p.loads().force();
      const double scale = p.load_kind() == PER_AREA ? area : 1.0;
      const double tau = cmd.target_time() - cmd.time, h = tau / sub;
      for (int s = 0; s < sub; ++s) {
        std::vector<double> acc(n * d);
        for (int i = 0; i < n * d; ++i) acc[i] = f[i] * scale / m;
        for (int i = 0; i + 1 < n; ++i) {
          double len2 = 0, e[3];
          for (int a = 0; a < d; ++a) {
            e[a] = x[(i + 1) * d + a] - x[i * d + a];
            len2 += e[a] * e[a];
          }
          double len = std::sqrt(len2), fs = k * (len - spacing) / len;
          for (int a = 0; a < d; ++a) {
            acc[i * d + a] += fs * e[a] / m;
            acc[(i + 1) * d + a] -= fs * e[a] / m;
          }
        }
        for (int i = 0; i < n * d; ++i) v[i] += h * acc[i], x[i] += h * v[i];
      }
      p.send_state(state_msg(cmd.target_time()));
    }
    std::ofstream mom(args.out + "/structure_momentum.txt");
    mom.precision(17);
    for (int a = 0; a < d; ++a) {
      double pm = 0;
      for (int i = 0; i < n; ++i) pm += m * vc[i * d + a];
      mom << pm << '\n';
    }
    p.finalize();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "standin-structure: %s\n", e.what());
    return 3;
  }
  return 0;
}
