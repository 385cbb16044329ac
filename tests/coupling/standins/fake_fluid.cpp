// Stand-in FLUID: applies a known, state-dependent load to every interface particle,
// f_i = F0 - kf (x_i - X_i) - c v_i (per particle, or per unit area when the case says so),
// evaluated with the wall it was sent last: t^n at PREDICT, t^n + dt/2 at CORRECT or, coupled
// implicitly, midway between the committed state and the trial end state of each CORRECT
// iteration, moving at the chord velocity, as ffsi-fluid's corrector sees it (docs/protocol.md).
// It records the impulse it handed out, sum over steps of dt x the last CORRECT's loads (what the
// structure integrates over the step), and, in fluid_commit_gap.txt, the largest |load at the
// last trial state - load at the committed state| over the run relative to the largest load:
// about the converged residual when coupled implicitly. Knobs:
// FFSI_STANDIN_DT (1e-3 s), FFSI_STANDIN_STAGE_SLEEP (s slept before answering each PREDICT/CORRECT
// order, default 0: a slow solver), FFSI_STANDIN_HANG_STEP (at this step it sleeps an hour before
// answering: a hung solver whose heartbeat thread still runs; default -1 = never).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>
#include <vector>

#include "common.hpp"

using namespace ffsi::coupling;

int main(int argc, char** argv) {
  auto args = standin::parse(argc, argv, "standin-fluid");
  std::ofstream out;
  try {
    auto loaded = ffsi::casefile::load_case(args.case_path);
    const auto& c = loaded.get();
    const int d = c.dimension();
    const double dt0 = standin::env_double("FFSI_STANDIN_DT", 1e-3);
    const double stage_sleep = standin::env_double("FFSI_STANDIN_STAGE_SLEEP", 0);
    const long hang_step = long(standin::env_double("FFSI_STANDIN_HANG_STEP", -1));
    const double F0[3] = {0.3, -0.2, 0.1}, kf = 5.0, cd = 0.05;
    Participant p(standin::config(c, FLUID, "standin-fluid"));
    const auto& def = p.initialize_fluid(dt0);
    const int n = def.id_size();
    std::vector<double> impulse(d, 0.0), f_correct;
    InterfaceState committed, trial;  // implicit: the step's start and its last trial end state
    double gap = 0, f_max = 0;
    auto load = [&](const InterfaceState& s, int j, int a) {
      return F0[a] - kf * (s.position(j) - def.reference_position(j)) - cd * s.velocity(j);
    };
    out.open(args.out + "/fluid.csv");
    out.precision(17);
    for (;;) {
      Command cmd = p.next();
      if (cmd.stage == COMMIT) {
        for (int i = 0; i < n; ++i)
          for (int a = 0; a < d; ++a) {
            const int j = i * d + a;
            impulse[a] += cmd.dt * f_correct[j] * (p.load_kind() == PER_AREA ? def.area(i) : 1.0);
            if (p.implicit_coupling())
              gap = std::max(gap, std::abs(load(trial, j, a) - load(p.state(), j, a)));
            f_max = std::max(f_max, std::abs(f_correct[j]));
          }
        if (cmd.write_output) {
          out << cmd.target_time();
          for (double q : impulse) out << ',' << q;
          out << '\n';
          out.flush();
        }
        p.committed(dt0);
        if (cmd.stop) break;
        continue;
      }
      // Outside the library: the participant's heartbeat thread keeps the coupler informed.
      if (stage_sleep > 0) std::this_thread::sleep_for(std::chrono::duration<double>(stage_sleep));
      if (cmd.step == hang_step) std::this_thread::sleep_for(std::chrono::hours(1));
      InterfaceState s = p.state();
      if (cmd.stage == PREDICT) committed = s;
      if (cmd.stage == CORRECT && p.implicit_coupling()) {  // s is the trial end state
        trial = s;
        for (int j = 0; j < s.position_size(); ++j) {
          s.set_velocity(j, (trial.position(j) - committed.position(j)) / cmd.dt);
          s.set_position(j, 0.5 * (trial.position(j) + committed.position(j)));
        }
      }
      InterfaceLoads l;
      l.set_time(s.time());
      for (int i = 0; i < n; ++i)
        for (int a = 0; a < d; ++a) l.add_force(load(s, i * d + a, a));
      // A repeated CORRECT replaces the last one: the COMMIT counts only the committed loads.
      if (cmd.stage == CORRECT) f_correct.assign(l.force().begin(), l.force().end());
      p.send_loads(std::move(l));
    }
    std::ofstream mom(args.out + "/fluid_impulse.txt");
    mom.precision(17);
    for (double q : impulse) mom << q << '\n';
    std::ofstream(args.out + "/fluid_commit_gap.txt") << gap / f_max << '\n';
    p.finalize();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "standin-fluid: %s\n", e.what());
    return 3;
  }
  return 0;
}
