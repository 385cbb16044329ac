// ProgressLine: what a log file receives (stderr redirected to a file, as under CI).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "ffsi/io/progress.hpp"

namespace {

// Runs f with stderr redirected to a temporary file and returns what was written.
template <class F>
std::string capture_stderr(F f) {
  char path[] = "/tmp/ffsi_progress_XXXXXX";
  const int fd = ::mkstemp(path);
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO);
  ::dup2(fd, STDERR_FILENO);
  f();
  std::fflush(stderr);
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  ::close(fd);
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  ::unlink(path);
  return ss.str();
}

}  // namespace

// A run resumed at step 100000, t = 50 must not count the 100000 earlier steps as done in its
// first second: rate and ETA start at the first update.
TEST(ProgressLine, RateAndEtaCountFromTheFirstUpdate) {
  const std::string out = capture_stderr([] {
    ffsi::io::ProgressLine p("run:", 100.0, 0.0);  // a line at every update after the first
    p.update(100000, 50.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    p.update(100010, 51.0);
    p.finish();
  });
  ASSERT_NE(out.find("step 100010"), std::string::npos) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos) << "a log file gets no carriage returns";
  double rate = 0, eta = 0;
  const auto r = out.find("steps/s");
  ASSERT_NE(r, std::string::npos) << out;
  const auto r0 = out.rfind("  ", r - 2);
  rate = std::stod(out.substr(r0, r - r0));
  const auto e = out.find("ETA ");
  eta = std::stod(out.substr(e + 4));
  // 10 steps in >= 0.2 s: at most 50 steps/s (counted from step 0 it would be > 5e5).
  EXPECT_GT(rate, 0);
  EXPECT_LE(rate, 50.0) << out;
  // 1 s of simulated time per >= 0.2 s of wall, 49 s to go: ETA >= 9.8 s, not ~0.2 s.
  EXPECT_GE(eta, 9.0) << out;
}
