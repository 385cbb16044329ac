// ffsi validate NAME [--out DIR] [--backend cpu|cuda] [--resolution K] [--ci]
// ffsi validate --list
// Runs the executable the case needs on cases/validation/NAME.case, reads DIR/metrics.json,
// compares with the case's validation block, prints the table, writes DIR/summary.json, and
// exits 0 only when the solver succeeded and every metric is present and within tolerance.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <string>

#include "commands.hpp"
#include "ffsi/case/case_loader.hpp"
#include "process.hpp"
#include "validation_report.hpp"

#ifndef FFSI_SOURCE_DIR_DEFAULT
#define FFSI_SOURCE_DIR_DEFAULT "."
#endif

namespace fs = std::filesystem;
using ffsi::casefile::Case;
using ffsi::casefile::LoadedCase;

namespace ffsi::driver {
namespace {

fs::path cases_dir() {
  return fs::path(source_dir(FFSI_SOURCE_DIR_DEFAULT)) / "cases/validation";
}

const char* kind_of(const Case& c) {
  if (c.has_fluid() && c.has_shell()) return "coupled";
  if (c.has_fluid()) return "fluid";
  if (c.has_shell()) return "shell";
  return "none";
}

// What a schema cannot say about a validation block; located like every other case error.
void check_validation_block(const LoadedCase& lc) {
  const Case& c = lc.get();
  if (!c.has_validation() || c.validation().metric_size() == 0)
    lc.fail(c, "validation", "a validation case needs at least one metric");
  std::set<std::string> names;
  for (int i = 0; i < c.validation().metric_size(); ++i) {
    const auto& m = c.validation().metric(i);
    if (!names.insert(m.name()).second)
      lc.fail(c.validation(), "metric", "metric name '" + m.name() + "' appears twice", i);
    if (m.comparison() == Metric::RELATIVE && m.reference() == 0)
      lc.fail(m, "reference", "a RELATIVE comparison needs a nonzero reference");
  }
  if (std::string(kind_of(c)) == "none")
    lc.fail(c, "name", "the case has neither a fluid nor a shell section: nothing to run");
}

int list_cases() {
  std::vector<fs::path> files;
  if (fs::is_directory(cases_dir()))
    for (const auto& e : fs::directory_iterator(cases_dir()))
      if (e.path().extension() == ".case") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  int status = 0;
  std::printf("%-24s %-8s %-4s %s\n", "case", "solver", "gpu", "description");
  for (const auto& f : files) {
    std::string name = f.stem().string();
    try {
      auto lc = ffsi::casefile::load_case(f.string());
      check_validation_block(lc);
      std::printf("%-24s %-8s %-4s %s\n", name.c_str(), kind_of(lc.get()),
                  lc.get().validation().gpu() ? "yes" : "", lc.get().description().c_str());
    } catch (const ffsi::casefile::CaseError& e) {
      std::string first = e.what();
      first = first.substr(0, first.find('\n'));
      std::printf("%-24s INVALID  %s\n", name.c_str(), first.c_str());
      status = 1;
    }
  }
  if (files.empty()) std::printf("(no cases in %s)\n", cases_dir().c_str());
  return status;
}

// What the command line asks for.
struct ValidateArgs {
  std::string name, out, backend = "cpu", resolution;
  bool ci = false, allow_known_failure = false;
};

// Each step either goes on (returns kGoOn) or ends `ffsi validate` with the status it returns.
constexpr int kGoOn = -1;

int parse_validate_args(int argc, char** argv, ValidateArgs& a) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    bool has_value = i + 1 < argc;
    if (arg == "--list") return list_cases();
    if (arg == "--help" || arg == "-h") {
      std::printf(
          "usage: ffsi validate NAME [--out DIR] [--backend cpu|cuda] [--resolution K] [--ci] "
          "[--allow-known-failure] | --list\n");
      return 0;
    }
    if (arg == "--ci") {
      a.ci = true;
    } else if (arg == "--allow-known-failure") {
      a.allow_known_failure = true;
    } else if (arg == "--out" && has_value) {
      a.out = argv[++i];
    } else if (arg == "--backend" && has_value) {
      a.backend = argv[++i];
    } else if (arg == "--resolution" && has_value) {
      a.resolution = argv[++i];
    } else if (arg[0] == '-' || !a.name.empty()) {
      std::fprintf(stderr, "ffsi validate: unexpected argument '%s'\n", arg.c_str());
      return 2;
    } else {
      a.name = arg;
    }
  }
  if (a.name.empty()) {
    std::fprintf(stderr,
                 "usage: ffsi validate NAME [--out DIR] [--backend cpu|cuda] "
                 "[--resolution K] [--ci] [--allow-known-failure] | --list\n");
    return 2;
  }
  if (a.backend != "cpu" && a.backend != "cuda") {
    std::fprintf(stderr, "ffsi validate: --backend must be cpu or cuda, got '%s'\n",
                 a.backend.c_str());
    return 2;
  }
  return kGoOn;
}

// Sets case_path to cases/validation/NAME.case, which must exist.
int find_case(const std::string& name, fs::path& case_path) {
  case_path = cases_dir() / (name + ".case");
  if (name.find('/') != std::string::npos || !fs::exists(case_path)) {
    std::fprintf(stderr,
                 "ffsi validate: no validation case '%s' (looked for %s); "
                 "`ffsi validate --list` lists them\n",
                 name.c_str(), case_path.c_str());
    return 1;
  }
  return kGoOn;
}

int load_validation_case(const ValidateArgs& a, const fs::path& case_path, LoadedCase& lc) {
  try {
    lc = ffsi::casefile::load_case(case_path.string());
    check_validation_block(lc);
    // The effective resolution, for the summary; the solver applies the same rules itself.
    if (a.ci) lc.apply_ci();
    if (!a.resolution.empty()) {
      double k;
      if (!parse_resolution(a.resolution.c_str(), &k)) return 2;
      lc.override_resolution(k);
    }
  } catch (const ffsi::casefile::CaseError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return kGoOn;
}

void clear_out_dir(const std::string& out) {
  fs::create_directories(out);
  // A metrics.json from an earlier run must never be read as this run's result.
  fs::remove(fs::path(out) / "metrics.json");
  fs::remove(fs::path(out) / "summary.json");
}

// The command line of the executable the case needs; sets run.solver.
std::vector<std::string> solver_command(const ValidateArgs& a, const Case& c,
                                        const fs::path& case_path, RunInfo& run) {
  std::vector<std::string> args;
  std::string kind = kind_of(c);
  if (kind == "coupled") {
    run.solver = "ffsi run";
    args = {self_path(), "run"};
  } else {
    run.solver = kind == "fluid" ? "ffsi-fluid" : "ffsi-shell";
    args = {solver_dir() + "/" + run.solver};
  }
  args.insert(args.end(), {case_path.string(), "--out", a.out, "--backend", a.backend});
  if (!a.resolution.empty()) args.insert(args.end(), {"--resolution", a.resolution});
  if (a.ci) args.push_back("--ci");
  return args;
}

// Runs the solver, timed; its failure (or absence) is recorded in run, not thrown. `ffsi run`
// is this executable itself, so only a solver executable is looked for first.
void run_solver(const std::vector<std::string>& args, bool coupled, RunInfo& run) {
  std::printf("ffsi validate %s: running %s (backend %s)\n", run.case_name.c_str(),
              run.solver.c_str(), run.backend.c_str());
  std::fflush(stdout);
  auto t0 = std::chrono::steady_clock::now();
  if (!coupled && !fs::exists(args[0])) {
    run.error = args[0] + " not found (build the " + run.solver + " target)";
    run.solver_exit_code = -1;
  } else {
    run.solver_exit_code = run_process(args, &run.error);
    if (run.solver_exit_code != 0 && run.error.empty())
      run.error = run.solver + " exited with status " + std::to_string(run.solver_exit_code);
  }
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// OUT/metrics.json, or none with the reason in run.error (unless the run already failed).
std::map<std::string, double> read_run_metrics(const std::string& out, RunInfo& run) {
  std::map<std::string, double> metrics;
  fs::path metrics_path = fs::path(out) / "metrics.json";
  if (fs::exists(metrics_path)) {
    try {
      metrics = read_metrics(metrics_path.string());
    } catch (const ffsi::io::JsonError& e) {
      if (run.error.empty()) run.error = e.what();
    }
  } else if (run.error.empty()) {
    run.error = run.solver + " wrote no " + metrics_path.string();
  }
  return metrics;
}

// Compares, writes OUT/summary.json, prints the table and the verdict; returns the exit status.
int report(const ValidateArgs& a, const ffsi::casefile::Validation& V,
           const std::map<std::string, double>& metrics, const RunInfo& run) {
  auto results = compare(V, metrics);
  bool pass = run.error.empty() && all_pass(results);
  const std::string& known =
      a.ci && V.has_ci_known_failure() ? V.ci_known_failure() : V.known_failure();
  auto sum = summary(run, results, pass);
  if (!known.empty()) sum.set("known_failure", known);
  ffsi::io::write_json_file((fs::path(a.out) / "summary.json").string(), sum);

  std::cout << format_table(results);
  if (!run.error.empty()) std::cout << "error: " << run.error << "\n";
  std::printf("%s: %s (backend %s, %.2f s wall, summary in %s/summary.json)\n",
              pass ? "PASS" : "FAIL", a.name.c_str(), a.backend.c_str(), run.wall_seconds,
              a.out.c_str());
  if (!known.empty()) {
    if (pass) {
      std::printf("note: %s passes now; remove its validation.%s\n", a.name.c_str(),
                  a.ci && V.has_ci_known_failure() ? "ci_known_failure" : "known_failure");
    } else if (run.error.empty() && a.allow_known_failure) {
      // The metrics were produced and compared; only the documented gap is excused.
      std::printf("KNOWN FAILURE (allowed by --allow-known-failure): %s\n", known.c_str());
      return 0;
    } else {
      std::printf("known failure: %s\n", known.c_str());
    }
  }
  return pass ? 0 : 1;
}

}  // namespace

int validate_main(int argc, char** argv) {
  ValidateArgs a;
  fs::path case_path;
  LoadedCase lc;
  int status = parse_validate_args(argc, argv, a);
  if (status == kGoOn) status = find_case(a.name, case_path);
  if (status == kGoOn) status = load_validation_case(a, case_path, lc);
  if (status != kGoOn) return status;
  RunInfo run;
  run.case_name = a.name;
  run.backend = a.backend;
  run.ci = a.ci;
  run.has_resolution = lc.get().has_resolution();
  run.resolution = lc.get().resolution();

  if (a.out.empty()) a.out = "validation/" + a.name;
  clear_out_dir(a.out);
  const std::vector<std::string> args = solver_command(a, lc.get(), case_path, run);
  run_solver(args, std::string(kind_of(lc.get())) == "coupled", run);
  const std::map<std::string, double> metrics = read_run_metrics(a.out, run);
  return report(a, lc.get().validation(), metrics, run);
}

}  // namespace ffsi::driver
