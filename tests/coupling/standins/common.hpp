// Shared bits of the stand-in participants: the solvers' command line (CASE --out DIR
// [--backend B]), environment knobs, and the participant configuration from the case.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include "ffsi/case/case_loader.hpp"
#include "ffsi/coupling/config.hpp"
#include "ffsi/coupling/participant.hpp"

namespace standin {

struct Args {
  std::string case_path, out = ".";
};

inline Args parse(int argc, char** argv, const char* prog) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      std::printf("usage: %s CASE [--out DIR] [--backend cpu|cuda]\n", prog);
      std::exit(0);
    }
    if ((s == "--out" || s == "--backend") && i + 1 < argc) {
      if (s == "--out") a.out = argv[i + 1];
      ++i;
    } else if (a.case_path.empty() && s[0] != '-') {
      a.case_path = s;
    } else {
      std::fprintf(stderr, "%s: unknown argument '%s'\n", prog, s.c_str());
      std::exit(2);
    }
  }
  if (a.case_path.empty()) {
    std::fprintf(stderr, "usage: %s CASE [--out DIR] [--backend cpu|cuda]\n", prog);
    std::exit(2);
  }
  return a;
}

inline double env_double(const char* name, double def) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : def;
}

// The same configuration path the real solvers use (endpoint, run id, CURVE keys). Both
// stand-ins can repeat their corrector and announce it (coupling.implicit), unless
// FFSI_STANDIN_NO_IMPLICIT=1: a participant that cannot, for the coupler's refusal.
inline ffsi::coupling::ParticipantConfig config(const ffsi::casefile::Case& c,
                                                ffsi::coupling::Role role, const char* prog) {
  auto cfg = ffsi::coupling::participant_config(c, role, prog);
  if (env_double("FFSI_STANDIN_NO_IMPLICIT", 0) == 0)
    cfg.capabilities.push_back(ffsi::coupling::kImplicitCapability);
  return cfg;
}

}  // namespace standin
