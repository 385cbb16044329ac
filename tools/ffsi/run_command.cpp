// `ffsi run CASE [options]` (usage() below): starts ffsi-coupler and the two participants on
// this host, shows progress, turns Ctrl-C into a clean stop, and ends with every process's exit
// status and, on failure, the true reason (the coupler's when it aborted the run). The
// participants are the built ffsi-fluid / ffsi-shell next to this executable, or
// FFSI_FLUID_EXE / FFSI_SHELL_EXE, or any command given with --fluid / --structure
// (docs/replace-structure.md says what they receive). `--restart DIR` resumes the run in DIR
// from its last complete checkpoint (DIR/checkpoint/manifest.json), appending to it.
#include "run_command.hpp"

#include <fcntl.h>
#include <google/protobuf/text_format.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ffsi/case/case_loader.hpp"
#include "ffsi/coupling/config.hpp"
#include "ffsi/io/checkpoint.hpp"
#include "ffsi/io/progress.hpp"
#include "launch_plan.hpp"

namespace {

volatile sig_atomic_t g_interrupts = 0;
void on_sigint(int) {
  ++g_interrupts;
}

using ffsi::driver::Child;

// After a participant fails: how long the coupler may take to end the run itself (it does
// within a second when it refused the participant), and how long any process gets to exit
// after SIGTERM before SIGKILL.
constexpr double kCouplerGrace = 2, kTermGrace = 2;

std::string env_or(const char* name, const std::string& def) {
  const char* v = std::getenv(name);
  return v && *v ? v : def;
}

std::string self_dir() {
  char buf[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string p(buf, n);
  return p.substr(0, p.rfind('/'));
}

std::string last_line(const std::string& path) {
  std::ifstream f(path);
  std::string line, last;
  while (std::getline(f, line))
    if (!line.empty()) last = line;
  return last;
}

// Starts `c` in its own process group (so a terminal Ctrl-C reaches only the launcher, which
// then asks the coupler for a clean stop, and a kill reaches a command's children too) with
// stdout+stderr to its log, or stdout to `pipe_w`. A restart appends to the logs, so the stopped
// run's last words stay readable.
void spawn(Child& c, const std::vector<std::pair<std::string, std::string>>& env, int pipe_w,
           bool append) {
  const std::vector<std::string> args = c.argv();
  c.pid = fork();
  if (c.pid < 0) throw std::runtime_error("fork failed for " + c.name);
  if (c.pid > 0) {
    setpgid(c.pid, c.pid);  // also here: a kill of the group must not race the child's own call
    return;
  }
  setpgid(0, 0);
  int fd = open(c.log.c_str(), O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
  if (fd >= 0) {
    dup2(pipe_w >= 0 ? pipe_w : fd, 1);
    dup2(fd, 2);
  }
  for (auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  std::fprintf(stderr, "ffsi run: cannot execute %s: %s\n", argv[0], std::strerror(errno));
  _exit(127);
}

void usage(FILE* to) {
  std::fputs(
      "usage: ffsi run CASE [--out DIR] [--backend cpu|cuda] [--resolution K] [--ci]\n"
      "                [--fluid COMMAND] [--structure COMMAND] [--print-commands]\n"
      "                [--restart DIR]\n"
      "  --out DIR            run directory (default runs/NAME)\n"
      "  --backend B          the fluid's backend (passed to the fluid only)\n"
      "  --resolution K, --ci resolve the case once into DIR/case.resolved.case, which all\n"
      "                       three processes then read\n"
      "  --fluid COMMAND      run COMMAND (a /bin/sh command line) as the fluid participant,\n"
      "                       with CASE --out DIR/fluid --backend B appended\n"
      "  --structure COMMAND  run COMMAND as the structure participant, with\n"
      "                       CASE --out DIR/shell appended\n"
      "  --print-commands     print the three command lines that run the case by hand\n"
      "  --restart DIR        resume the run in DIR from its last complete checkpoint\n"
      "Participants get FFSI_RUN_ID, FFSI_COUPLING_ENDPOINT and FFSI_CHECKPOINT_DIR (and\n"
      "FFSI_RESTART_STEP on --restart) in their environment; logs go to DIR/coupler.log,\n"
      "DIR/fluid.log, DIR/shell.log. When a participant fails and the coupler has not ended\n"
      "the run 2 s later, the launcher stops the others (SIGTERM, SIGKILL 2 s later). When the\n"
      "coupler has ended it, the participants get the heartbeat timeout + 5 s to exit (the\n"
      "connect timeout + 5 s before the first step), then are stopped the same way.\n"
      "Exit status: 0 done; 1 a process failed and the coupler gave no reason; 2 bad arguments\n"
      "or case; 3 the coupler aborted the run; 4 a participant was refused at its handshake;\n"
      "130 stopped by Ctrl-C. FFSI_COUPLER_EXE, FFSI_FLUID_EXE, FFSI_SHELL_EXE name other\n"
      "executables (no arguments: --fluid/--structure take whole command lines).\n"
      "docs/replace-structure.md: how to plug in another solver.\n",
      to);
}

// The coupler's own words for an aborted run ("ffsi-coupler: run aborted: coupler: ...").
std::string abort_reason(const std::string& coupler_log) {
  std::ifstream f(coupler_log);
  std::string line, reason;
  const std::string tag = "run aborted: ";
  while (std::getline(f, line)) {
    const auto at = line.find(tag);
    if (at != std::string::npos) reason = line.substr(at + tag.size());
  }
  if (reason.rfind("coupler: ", 0) == 0) reason = reason.substr(9);
  return reason;
}

// Coupled cases with a validation block: the filament analysis (tools/plots/filament_plots.py,
// figures + metrics with one convention for the run and the published curves) writes
// OUT/metrics.json for `ffsi validate`.
int postprocess(const ffsi::casefile::Case& c, const std::string& out) {
  if (!c.has_validation() || !c.has_fluid() || !c.has_shell()) return 0;
  const char* src = std::getenv("FFSI_SOURCE_DIR");
  std::string root = src ? src : FFSI_SOURCE_DIR_DEFAULT;
  const auto& F = c.fluid();
  char end_time[32];
  std::snprintf(end_time, sizeof end_time, "%.17g", c.end_time());
  std::string cmd = "/usr/bin/python3 '" + root + "/tools/plots/filament_plots.py' '" + out +
                    "/fluid' --L " + std::to_string(F.reference_length()) + " --U0 " +
                    std::to_string(F.reference_velocity()) + " --end-time " + end_time +
                    " --metrics-out '" + out + "/metrics.json' > '" + out +
                    "/postprocess.log' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "ffsi run: post-processing failed (see %s/postprocess.log)\n",
                 out.c_str());
    return 1;
  }
  return 0;
}

// Refuses a restart directory that cannot give a consistent restart, with the reason: no
// manifest, a checkpoint of another run or case, or files that disagree on the step.
ffsi::io::CheckpointManifest check_restart(const std::string& out, const ffsi::casefile::Case& c) {
  const std::string dir = out + "/checkpoint";
  ffsi::io::CheckpointManifest m = ffsi::io::read_manifest(dir);
  const std::string case_hash = ffsi::io::fnv1a_hex(ffsi::casefile::restart_identity(c));
  if (m.case_hash != case_hash &&
      m.case_hash != ffsi::io::fnv1a_hex(ffsi::casefile::restart_identity_v1(c)))
    throw std::runtime_error(dir + "/manifest.json: the checkpoint belongs to another case (hash " +
                             m.case_hash + ", this one " + case_hash +
                             "): give the same case file and the same --ci / --resolution");
  const char* env_id = std::getenv("FFSI_RUN_ID");
  if (env_id && *env_id && m.run_id != env_id)
    throw std::runtime_error(dir + "/manifest.json: run id '" + m.run_id + "', FFSI_RUN_ID is '" +
                             env_id + "'");
  const auto& cs = c.coupling();
  if ((cs.max_steps() > 0 && m.step >= cs.max_steps()) ||
      (c.end_time() > 0 && m.time >= c.end_time() * (1 - 1e-12)))
    throw std::runtime_error(dir +
                             "/manifest.json: nothing to resume: the run had finished (step " +
                             std::to_string(m.step) + ", t = " + std::to_string(m.time) +
                             " s); a later end_time or coupling.max_steps extends it");
  for (const auto& [process, file] : m.files) {
    ffsi::io::CheckpointReader r(dir + "/" + file);
    r.expect({process, m.run_id, m.step, 0});
  }
  return m;
}

// What the command line asks for.
struct RunArgs {
  std::string case_path, out, backend = "cpu", restart_dir, fluid_command, structure_command;
  bool print_commands = false, ci = false;
  double resolution = 0;
};

// The parse either goes on (returns -1) or ends `ffsi run` with the status it returns.
constexpr int kGoOn = -1;

int parse_run_args(int argc, char** argv, RunArgs& a) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if ((arg == "--out" || arg == "--backend" || arg == "--restart") && i + 1 < argc) {
      (arg == "--out" ? a.out : arg == "--backend" ? a.backend : a.restart_dir) = argv[++i];
    } else if ((arg == "--fluid" || arg == "--structure") && i + 1 < argc) {
      std::string& command = arg == "--fluid" ? a.fluid_command : a.structure_command;
      command = argv[++i];
      if (command.empty()) {
        std::fprintf(stderr, "ffsi run: %s needs a command\n", arg.c_str());
        return 2;
      }
    } else if (arg == "--help" || arg == "-h") {
      usage(stdout);
      return 0;
    } else if (arg == "--resolution" && i + 1 < argc) {
      a.resolution = std::atof(argv[++i]);
      if (!(a.resolution > 0)) {
        std::fprintf(stderr, "ffsi run: --resolution needs a positive number\n");
        return 2;
      }
    } else if (arg == "--ci") {
      a.ci = true;
    } else if (arg == "--print-commands") {
      a.print_commands = true;
    } else if (a.case_path.empty() && !arg.empty() && arg[0] != '-' && arg != "run") {
      a.case_path = arg;
    } else if (arg != "run") {
      std::fprintf(stderr, "ffsi run: unknown or incomplete argument '%s'\n", arg.c_str());
      return 2;
    }
  }
  if (a.case_path.empty()) {
    std::fprintf(stderr, "ffsi run: no case file given\n");
    usage(stderr);
    return 2;
  }
  if (a.backend != "cpu" && a.backend != "cuda") {
    std::fprintf(stderr, "ffsi run: --backend must be cpu or cuda, got '%s'\n", a.backend.c_str());
    return 2;
  }
  return kGoOn;
}

// Loads the case with the command line's overrides.
int load_run_case(const RunArgs& a, ffsi::casefile::Case& c) {
  try {
    auto loaded = ffsi::casefile::load_case(a.case_path);
    if (a.ci) loaded.apply_ci();
    if (a.resolution > 0) loaded.override_resolution(a.resolution);
    c = loaded.get();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ffsi run: %s\n", e.what());
    return 2;
  }
  return kGoOn;
}

// Sets a.out to the absolute run directory (the restart's own one on --restart), created.
int resolve_run_dir(RunArgs& a, const ffsi::casefile::Case& c) {
  if (!a.restart_dir.empty()) {
    if (!a.out.empty() && a.out != a.restart_dir) {
      std::fprintf(stderr, "ffsi run: --restart resumes in its own directory; drop --out\n");
      return 2;
    }
    struct stat st {};
    if (stat(a.restart_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
      std::fprintf(stderr, "ffsi run: --restart %s: no such run directory\n",
                   a.restart_dir.c_str());
      return 2;
    }
    a.out = a.restart_dir;
  }
  if (a.out.empty()) a.out = "runs/" + c.name();
  std::error_code mkdir_error;
  std::filesystem::create_directories(a.out, mkdir_error);
  char abs[PATH_MAX];
  if (!realpath(a.out.c_str(), abs)) {
    std::fprintf(stderr, "ffsi run: cannot create output directory '%s'\n", a.out.c_str());
    return 2;
  }
  a.out = abs;
  return kGoOn;
}

// With --ci or --resolution, all three processes read one resolved case, so they cannot
// disagree on the overrides: writes it and points a.case_path at it.
void write_resolved_case(RunArgs& a, const ffsi::casefile::Case& c) {
  if (!a.ci && !(a.resolution > 0)) return;
  std::string text;
  google::protobuf::TextFormat::PrintToString(c, &text);
  a.case_path = a.out + "/case.resolved.case";
  std::ofstream(a.case_path) << "# " << a.case_path << ": written by ffsi run with"
                             << (a.ci ? " --ci" : "")
                             << (a.resolution > 0 ? " --resolution " + std::to_string(a.resolution)
                                                  : "")
                             << "\n"
                             << text;
}

// On --restart: the checkpoint to resume from, refused with the reason when it cannot give a
// consistent restart.
int check_restart_dir(const RunArgs& a, const ffsi::casefile::Case& c,
                      ffsi::io::CheckpointManifest& manifest) {
  if (a.restart_dir.empty()) return kGoOn;
  try {
    manifest = check_restart(a.out, c);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ffsi run: cannot restart: %s\n", e.what());
    return 2;
  }
  std::fprintf(stderr, "ffsi run: restarting %s from step %lld (t = %.9g s)\n", a.out.c_str(),
               (long long)manifest.step, manifest.time);
  return kGoOn;
}

// The run id, the endpoints and the three processes' command lines.
int make_launch_plan(const RunArgs& a, const ffsi::casefile::Case& c,
                     const ffsi::io::CheckpointManifest& manifest, ffsi::driver::LaunchPlan& plan) {
  plan.case_path = a.case_path;
  plan.out = a.out;
  const std::string& out = a.out;
  // A restart keeps the run id: every message and checkpoint of the run carries it.
  std::string run_id =
      a.restart_dir.empty() ? env_or("FFSI_RUN_ID", c.coupling().run_id()) : manifest.run_id;
  if (run_id.empty())
    run_id = c.name() + "-" + std::to_string(time(nullptr)) + "-" + std::to_string(getpid());
  std::string endpoint = env_or("FFSI_COUPLING_ENDPOINT", "");
  bool tcp = c.coupling().transport() == ffsi::casefile::CouplingSection::TCP;
  if (endpoint.empty() && !tcp && c.coupling().endpoint().empty() &&
      c.coupling().ipc_path().empty()) {
    endpoint = "ipc://" + out + "/coupler.sock";
    // Unix socket paths are limited to 107 bytes.
    if (endpoint.size() > 6 + 107) endpoint = "ipc:///tmp/ffsi-" + run_id + ".sock";
  }
  if (endpoint.empty()) endpoint = ffsi::coupling::connect_endpoint(c);
  setenv("FFSI_COUPLING_ENDPOINT", endpoint.c_str(), 1);
  try {
    plan.bind = ffsi::coupling::bind_endpoint(c);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ffsi run: %s\n", e.what());
    return 2;
  }
  plan.run_id = run_id;
  plan.endpoint = endpoint;
  std::string dir = self_dir();
  plan.kids.resize(3);
  plan.kids[0] = {"coupler",
                  env_or("FFSI_COUPLER_EXE", dir + "/ffsi-coupler"),
                  "",
                  out + "/coupler.log",
                  {a.case_path, "--out", out, "--bind", plan.bind}};
  plan.kids[1] = {"fluid",
                  a.fluid_command.empty() ? env_or("FFSI_FLUID_EXE", dir + "/ffsi-fluid") : "",
                  a.fluid_command,
                  out + "/fluid.log",
                  {a.case_path, "--out", out + "/fluid", "--backend", a.backend}};
  plan.kids[2] = {"shell",
                  a.structure_command.empty() ? env_or("FFSI_SHELL_EXE", dir + "/ffsi-shell") : "",
                  a.structure_command,
                  out + "/shell.log",
                  {a.case_path, "--out", out + "/shell"}};
  return kGoOn;
}

// Refuses to start when an executable to start directly is missing.
int check_executables(const std::vector<Child>& kids) {
  for (auto& k : kids)
    if (k.command.empty() && access(k.exe.c_str(), X_OK) != 0) {
      std::fprintf(stderr, "ffsi run: %s executable '%s' not found (%s)\n", k.name.c_str(),
                   k.exe.c_str(),
                   k.name == "coupler" ? "set FFSI_COUPLER_EXE"
                   : k.name == "fluid" ? "give --fluid COMMAND or set FFSI_FLUID_EXE"
                                       : "give --structure COMMAND or set FFSI_SHELL_EXE");
      return 2;
    }
  return kGoOn;
}

// Starts the three processes, the coupler's stdout to a pipe whose read end goes to
// progress_fd; Ctrl-C and SIGTERM are counted in g_interrupts from here on.
int launch(ffsi::driver::LaunchPlan& plan, const ffsi::casefile::Case& c, bool restarting,
           const ffsi::io::CheckpointManifest& manifest, int& progress_fd) {
  auto& kids = plan.kids;
  std::vector<std::pair<std::string, std::string>> env{
      {"FFSI_RUN_ID", plan.run_id},
      {"FFSI_COUPLING_ENDPOINT", plan.endpoint},
      {"FFSI_CHECKPOINT_DIR", plan.out + "/checkpoint"}};
  if (restarting) env.push_back({"FFSI_RESTART_STEP", std::to_string(manifest.step)});
  int p[2];
  if (pipe(p) != 0) return 2;
  struct sigaction sa {};
  sa.sa_handler = on_sigint;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  spawn(kids[0], env, p[1], restarting);
  close(p[1]);
  spawn(kids[1], env, -1, restarting);
  spawn(kids[2], env, -1, restarting);
  std::fprintf(stderr, "ffsi run: %s, run id %s, %s, logs in %s\n", c.name().c_str(),
               plan.run_id.c_str(), plan.endpoint.c_str(), plan.out.c_str());
  progress_fd = p[0];
  return kGoOn;
}

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Watches the running processes until all have exited: shows the coupler's progress, forwards
// Ctrl-C, and after a failure stops the survivors that the coupler does not end.
class Supervisor {
 public:
  Supervisor(std::vector<Child>& kids, const ffsi::casefile::Case& c, int progress_fd)
      : kids_(kids),
        c_(c),
        progress_fd_(progress_fd),
        progress_("  ffsi run:", c.end_time()),
        stopped_(kids.size(), false) {}

  void run() {
    for (;;) {
      forward_interrupts();
      read_progress();
      if (reap()) break;
      if (failed_ >= 0 && !termed_) stop_survivors_when_due();
      if (termed_ && !killed_ && seconds_since(term_at_) > kTermGrace) kill_survivors();
    }
    progress_.finish();
  }

  // The exit status of `ffsi run` once all have exited, with the summary and the reason.
  int report() const;

  long steps() const { return steps_; }
  double time() const { return t_; }

 private:
  void forward_interrupts();
  void read_progress();
  bool reap();
  void stop_survivors_when_due();
  void kill_survivors();

  std::vector<Child>& kids_;
  const ffsi::casefile::Case& c_;
  int progress_fd_;
  ffsi::io::ProgressLine progress_;
  long steps_ = 0;
  double t_ = 0;
  std::string buf_;
  int forwarded_ = 0, failed_ = -1;
  // After the first failure: when the coupler ended (it tells the participants why), when the
  // survivors were sent SIGTERM, and which of them the launcher stopped.
  Clock::time_point fail_at_, coupler_end_at_, term_at_;
  bool pipe_open_ = true, termed_ = false, killed_ = false;
  std::vector<bool> stopped_;
  std::string coupler_reason_at_stop_;  // the coupler's abort reason when the launcher stopped it
};

void Supervisor::forward_interrupts() {
  if (g_interrupts <= forwarded_) return;
  // First Ctrl-C: clean stop at the coupler's next commit. Second: kill everything.
  if (forwarded_ == 0) {
    std::fprintf(stderr, "\nffsi run: stopping cleanly at the next step (Ctrl-C again to kill)\n");
    kill(kids_[0].pid, SIGINT);
  } else {
    for (auto& k : kids_)
      if (!k.done) kill(-k.pid, SIGKILL);
  }
  forwarded_ = g_interrupts;
}

// Waits up to 200 ms for the coupler's "progress step=N t=T" lines.
void Supervisor::read_progress() {
  struct pollfd pf {
    progress_fd_, POLLIN, 0
  };
  if (pipe_open_ && poll(&pf, 1, 200) > 0) {
    char chunk[4096];
    ssize_t n = read(progress_fd_, chunk, sizeof chunk);
    if (n <= 0) {
      pipe_open_ = false;
      return;
    }
    buf_.append(chunk, n);
    size_t nl;
    while ((nl = buf_.find('\n')) != std::string::npos) {
      std::string line = buf_.substr(0, nl);
      buf_.erase(0, nl + 1);
      long s;
      double tt;
      if (std::sscanf(line.c_str(), "progress step=%ld t=%lf", &s, &tt) == 2) {
        steps_ = s, t_ = tt;
        progress_.update(steps_, t_);
      }
    }
  } else if (!pipe_open_) {
    usleep(100000);
  }
}

// Collects the processes that exited; true once all have.
bool Supervisor::reap() {
  bool all = true;
  for (size_t i = 0; i < kids_.size(); ++i) {
    auto& k = kids_[i];
    if (k.done) continue;
    int st;
    if (waitpid(k.pid, &st, WNOHANG) == k.pid) {
      k.done = true;
      k.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      if (i == 0) coupler_end_at_ = Clock::now();
      if (stopped_[i])
        // The process's own log says nothing of why it ended: say it there too (written once
        // it has exited, so that its own last writes cannot overwrite it).
        std::ofstream(k.log, std::ios::app)
            << "ffsi run: stopped " << k.name << " (exit " << k.status << ") because "
            << kids_[failed_].name << " exited with status " << kids_[failed_].status
            << " before the run ended\n";
      if (k.status != 0 && !(i == 0 && k.status == 130) && failed_ < 0) {
        failed_ = int(i);
        fail_at_ = Clock::now();
        progress_.finish();
        std::fprintf(stderr, "ffsi run: %s exited with status %d: %s\n", k.name.c_str(), k.status,
                     last_line(k.log).c_str());
      }
    }
    all = all && k.done;
  }
  return all;
}

// A participant failed and the coupler is still running 2 s later: the coupler did not end
// the run (it does so at once when it refused the participant), so it does not know, e.g.
// of a participant that died before its Handshake, which the coupler would only notice
// at the connect timeout (in a run, at the heartbeat limit). The launcher ends the run.
// Once the coupler has ended, it has told the participants why: they get the heartbeat
// limit + 5 s (the connect timeout + 5 s before the first step, when one may still be
// starting) to read it and exit.
void Supervisor::stop_survivors_when_due() {
  const bool coupler_running = !kids_[0].done;
  const double told_grace =
      (steps_ == 0 ? c_.coupling().connect_timeout() : c_.coupling().heartbeat_timeout()) + 5;
  const bool due = coupler_running ? seconds_since(fail_at_) > kCouplerGrace
                                   : seconds_since(coupler_end_at_) > told_grace;
  if (!due) return;
  std::string names;
  for (size_t i = 0; i < kids_.size(); ++i)
    if (!kids_[i].done) {
      names += (names.empty() ? "" : ", ") + kids_[i].name;
      kill(-kids_[i].pid, SIGTERM);
      stopped_[i] = true;
    }
  if (coupler_running)
    std::fprintf(stderr,
                 "ffsi run: %s exited with status %d and the coupler did not end the run "
                 "within %.0f s: stopping %s\n",
                 kids_[failed_].name.c_str(), kids_[failed_].status, kCouplerGrace, names.c_str());
  else
    std::fprintf(stderr, "ffsi run: %s still running %.0f s after the coupler ended: stopping it\n",
                 names.c_str(), told_grace);
  termed_ = true;
  term_at_ = Clock::now();
  if (coupler_running) coupler_reason_at_stop_ = abort_reason(kids_[0].log);
}

void Supervisor::kill_survivors() {
  for (auto& k : kids_)
    if (!k.done) {
      std::fprintf(stderr, "ffsi run: %s still running %.0f s after SIGTERM, killing it\n",
                   k.name.c_str(), kTermGrace);
      kill(-k.pid, SIGKILL);
    }
  killed_ = true;
}

int Supervisor::report() const {
  for (auto& k : kids_)
    if (k.status != 0 && !(&k == &kids_[0] && k.status == 130))
      std::fprintf(stderr, "ffsi run: %s: exit %d (log %s)\n", k.name.c_str(), k.status,
                   k.log.c_str());
  std::fprintf(stderr, "ffsi run: exit status: coupler %d, fluid %d, shell %d\n", kids_[0].status,
               kids_[1].status, kids_[2].status);
  if (g_interrupts && failed_ < 0) return 130;
  const int coupler_status = kids_[0].status;
  if (failed_ > 0)
    // A participant failed first: its last words are the cause (it died on its own) or repeat
    // the coupler's reason (it was refused).
    std::fprintf(stderr, "ffsi run: first to fail: %s (status %d): %s\n",
                 kids_[failed_].name.c_str(), kids_[failed_].status,
                 last_line(kids_[failed_].log).c_str());
  // The coupler's reason is the cause unless the launcher had to stop it before it gave one:
  // then the coupler's later words are a consequence (e.g. the stopped fluid's "silence").
  if ((coupler_status == 3 || coupler_status == 4) &&
      (!stopped_[0] || !coupler_reason_at_stop_.empty())) {
    std::fprintf(stderr, "ffsi run: run aborted: %s\n", abort_reason(kids_[0].log).c_str());
    return coupler_status;
  }
  if (stopped_[0])
    std::fprintf(stderr, "ffsi run: the launcher ended the run: %s exited with status %d\n",
                 kids_[failed_].name.c_str(), kids_[failed_].status);
  if (failed_ >= 0) return 1;
  if (g_interrupts) return 130;
  return kGoOn;
}

}  // namespace

int ffsi_run_main(int argc, char** argv) {
  RunArgs args;
  ffsi::casefile::Case c;
  ffsi::io::CheckpointManifest manifest;
  int status = parse_run_args(argc, argv, args);
  if (status == kGoOn) status = load_run_case(args, c);
  if (status == kGoOn) status = resolve_run_dir(args, c);
  if (status != kGoOn) return status;
  write_resolved_case(args, c);
  if ((status = check_restart_dir(args, c, manifest)) != kGoOn) return status;
  ffsi::driver::LaunchPlan plan;
  if ((status = make_launch_plan(args, c, manifest, plan)) != kGoOn) return status;
  if (args.print_commands) return ffsi::driver::print_commands(plan, c);
  mkdir((args.out + "/fluid").c_str(), 0755);
  mkdir((args.out + "/shell").c_str(), 0755);
  if ((status = check_executables(plan.kids)) != kGoOn) return status;
  int progress_fd = -1;
  const bool restarting = !args.restart_dir.empty();
  if ((status = launch(plan, c, restarting, manifest, progress_fd)) != kGoOn) return status;
  Supervisor supervisor(plan.kids, c, progress_fd);
  supervisor.run();
  if ((status = supervisor.report()) != kGoOn) return status;
  std::fprintf(stderr, "ffsi run: done, %ld steps to t = %.6g s\n", supervisor.steps(),
               supervisor.time());
  return postprocess(c, args.out);
}
