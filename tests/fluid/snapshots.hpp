// Helpers of the CPU-vs-CUDA comparison tests: fixed-step snapshots of a run, and particle
// matching by id (the backends sort particles into cells independently).
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "ffsi/fluid/scene.hpp"

namespace ffsi::fluid::compare {

// Steps `s` with the fixed dt and returns its state after each step count in `at` (ascending).
template <class Solver>
std::vector<FluidHost<2>> snapshots(Solver& s, const std::vector<int>& at, Real dt) {
  std::vector<FluidHost<2>> out;
  int done = 0;
  for (int k : at) {
    for (; done < k; ++done) {
      s.predict(dt);
      s.correct(dt);
      s.commit();
    }
    out.push_back(s.fluid_host());
  }
  return out;
}

// Index of each particle id in `f`.
inline std::map<std::uint32_t, std::size_t> index_by_id(const FluidHost<2>& f) {
  std::map<std::uint32_t, std::size_t> where;
  for (std::size_t i = 0; i < f.id.size(); ++i) where[f.id[i]] = i;
  return where;
}

}  // namespace ffsi::fluid::compare
