// The interface accelerators (acceleration.hpp) on a linear interface map H(z) = A z + b with a
// known fixed point z* = (I - A)^{-1} b. A is symmetric with eigenvalues in [-4, 0.5], as the
// added-mass effect of a light structure makes them: the plain iteration diverges (|-4| > 1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "ffsi/coupling/acceleration.hpp"

using namespace ffsi::coupling;

namespace {

using Vector = std::vector<double>;

double norm(const Vector& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

Vector difference(const Vector& a, const Vector& b) {
  Vector d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return d;
}

// Uniform in [-1, 1) from the raw 64-bit stream: the same numbers on every standard library
// (std::uniform_real_distribution is not specified bit for bit).
double uniform(std::mt19937_64& gen) {
  return static_cast<double>(gen() >> 11) * 0x1.0p-52 - 1.0;
}

// H(z) = A z + b with A = Q diag(lambda) Q^T, Q a seeded random orthogonal matrix.
class LinearMap {
 public:
  LinearMap(std::size_t n, double lambda_min, double lambda_max, std::uint64_t seed)
      : n_(n), q_(n * n), lambda_(n), b_(n) {
    std::mt19937_64 gen(seed);
    for (double& x : q_) x = uniform(gen);
    for (std::size_t j = 0; j < n; ++j) {  // Gram-Schmidt (twice) on the columns
      double* qj = &q_[j * n];
      for (int pass = 0; pass < 2; ++pass)
        for (std::size_t i = 0; i < j; ++i) {
          const double* qi = &q_[i * n];
          double h = 0;
          for (std::size_t k = 0; k < n; ++k) h += qi[k] * qj[k];
          for (std::size_t k = 0; k < n; ++k) qj[k] -= h * qi[k];
        }
      double s = 0;
      for (std::size_t k = 0; k < n; ++k) s += qj[k] * qj[k];
      for (std::size_t k = 0; k < n; ++k) qj[k] /= std::sqrt(s);
    }
    for (std::size_t i = 0; i < n; ++i)
      lambda_[i] = lambda_min +
                   (lambda_max - lambda_min) * static_cast<double>(i) / static_cast<double>(n - 1);
    for (double& x : b_) x = uniform(gen);
  }

  void set_b(const Vector& b) { b_ = b; }
  const Vector& b() const { return b_; }
  std::size_t size() const { return n_; }

  Vector operator()(const Vector& z) const {
    Vector h = spectral(z, [](double l) { return l; });
    for (std::size_t i = 0; i < n_; ++i) h[i] += b_[i];
    return h;
  }
  Vector fixed_point() const {
    return spectral(b_, [](double l) { return 1.0 / (1.0 - l); });
  }

 private:
  // Q diag(f(lambda)) Q^T x
  template <class F>
  Vector spectral(const Vector& x, F f) const {
    Vector y(n_, 0.0);
    for (std::size_t j = 0; j < n_; ++j) {
      const double* qj = &q_[j * n_];
      double c = 0;
      for (std::size_t k = 0; k < n_; ++k) c += qj[k] * x[k];
      c *= f(lambda_[j]);
      for (std::size_t k = 0; k < n_; ++k) y[k] += c * qj[k];
    }
    return y;
  }

  std::size_t n_;
  Vector q_, lambda_, b_;
};

constexpr std::size_t kN = 20;
constexpr double kTolerance = 1e-10;  // |r| relative to |b|

AccelerationSettings settings_of(AccelerationKind kind, double relaxation, int reuse_steps = 0) {
  AccelerationSettings s;
  s.kind = kind;
  s.relaxation = relaxation;
  s.reuse_steps = reuse_steps;
  return s;
}

struct Window {
  int evaluations = 0;    // of H, the converged one included
  int first_columns = 0;  // IQN-ILS: columns of the window's first next()
  bool converged = false;
  Vector z;  // the converged z_k (H(z_k) = z_k to the tolerance)
};

// One window as the coupler runs it (the loop of acceleration.hpp).
Window run_window(Accelerator& acc, const LinearMap& map, Vector z, int max_evaluations) {
  Window w;
  acc.begin_step();
  for (int k = 0; k < max_evaluations; ++k) {
    Vector h = map(z);
    ++w.evaluations;
    Vector z_next = acc.next(z, h);
    if (k == 0) w.first_columns = acc.columns();
    if (norm(difference(h, z)) <= kTolerance * norm(map.b())) {
      acc.end_step();
      w.converged = true;
      w.z = z;
      return w;
    }
    z = z_next;
  }
  w.z = z;
  return w;
}

double relative_error(const Vector& z, const Vector& exact) {
  return norm(difference(z, exact)) / norm(exact);
}

bool all_finite(const Vector& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

bool bit_identical(const Vector& a, const Vector& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST(CouplingAcceleration, PlainIterationDivergesSmallConstantRelaxationConverges) {
  LinearMap map(kN, -4.0, 0.5, 1);
  const Vector exact = map.fixed_point();
  const Vector z0(kN, 0.0);

  // omega = 1 is the plain iteration z = H(z): the error grows by |lambda_min| = 4 per step.
  Accelerator plain(settings_of(AccelerationKind::kConstant, 1.0), kN);
  Window w = run_window(plain, map, z0, 30);
  EXPECT_FALSE(w.converged);
  EXPECT_GT(relative_error(w.z, exact), 1e6);

  // Iteration matrix (1 - omega) I + omega A: converges for omega < 2 / (1 - lambda_min) = 0.4.
  Accelerator relaxed(settings_of(AccelerationKind::kConstant, 0.3), kN);
  w = run_window(relaxed, map, z0, 1000);
  ASSERT_TRUE(w.converged);
  EXPECT_LT(relative_error(w.z, exact), 1e-9);
  std::printf("constant omega = 0.3: %d evaluations\n", w.evaluations);
  // Its rate is 1 - 0.3 * 0.5 = 0.85: about ln(1e-10) / ln(0.85) = 142 iterations.
  EXPECT_GT(w.evaluations, 100);
}

TEST(CouplingAcceleration, AitkenConvergesFasterThanConstant) {
  LinearMap map(kN, -4.0, 0.5, 1);
  const Vector exact = map.fixed_point();
  const Vector z0(kN, 0.0);
  Accelerator constant(settings_of(AccelerationKind::kConstant, 0.3), kN);
  Accelerator aitken(settings_of(AccelerationKind::kAitken, 0.3), kN);
  Window c = run_window(constant, map, z0, 1000);
  Window a = run_window(aitken, map, z0, 1000);
  ASSERT_TRUE(c.converged);
  ASSERT_TRUE(a.converged);
  EXPECT_LT(relative_error(a.z, exact), 1e-9);
  std::printf("constant: %d, aitken: %d evaluations\n", c.evaluations, a.evaluations);
  EXPECT_LT(a.evaluations, c.evaluations);
}

TEST(CouplingAcceleration, AitkenStartsAWindowWithTheLastOmegaCappedByRelaxation) {
  LinearMap map(kN, -4.0, 0.5, 1);
  Accelerator aitken(settings_of(AccelerationKind::kAitken, 1.0), kN);
  // First window, first iteration: omega = relaxation = 1.
  const Vector z0(kN, 0.0);
  Vector h0 = map(z0);
  Vector z1 = aitken.next(z0, h0);
  EXPECT_DOUBLE_EQ(z1[3] - z0[3], 1.0 * (h0[3] - z0[3]));
  // Run the window to convergence from there; its last omega is below 1 (the problem needs
  // omega < 0.4), and the next window must start with it, not with relaxation = 1.
  aitken.begin_step();
  Window w = run_window(aitken, map, z0, 1000);
  ASSERT_TRUE(w.converged);
  Vector z = w.z;
  for (double& x : z) x += 0.01;
  aitken.begin_step();
  Vector h = map(z);
  Vector z_next = aitken.next(z, h);
  const double first_omega = (z_next[5] - z[5]) / (h[5] - z[5]);
  EXPECT_LT(std::fabs(first_omega), 0.99);
  EXPECT_GT(std::fabs(first_omega), 1e-8);
  for (std::size_t i = 0; i < kN; ++i)
    EXPECT_NEAR(z_next[i] - z[i], first_omega * (h[i] - z[i]), 1e-14) << i;
}

TEST(CouplingAcceleration, IqnIlsConvergesWithinNPlusTwoIterations) {
  LinearMap map(kN, -4.0, 0.5, 1);
  const Vector exact = map.fixed_point();
  // For an affine map, n + 1 evaluations give n secant columns, a full basis: z_{n+1} is exact
  // (in exact arithmetic) and the (n + 2)nd evaluation confirms it. That holds while no column
  // is filtered; a tight filter keeps them all.
  AccelerationSettings tight = settings_of(AccelerationKind::kIqnIls, 0.3);
  tight.filter = 1e-8;
  Accelerator iqn(tight, kN);
  Window w = run_window(iqn, map, Vector(kN, 0.0), 200);
  ASSERT_TRUE(w.converged);
  std::printf("iqn-ils, filter 1e-8: %d evaluations (n = %zu)\n", w.evaluations, kN);
  EXPECT_LE(w.evaluations, static_cast<int>(kN) + 2);
  EXPECT_LT(relative_error(w.z, exact), 1e-9);
  EXPECT_EQ(iqn.columns(), static_cast<int>(kN));

  // The default filter (1e-2) drops the oldest column of the last nearly complete basis here
  // and needs one evaluation more.
  Accelerator iqn_default(settings_of(AccelerationKind::kIqnIls, 0.3), kN);
  Window d = run_window(iqn_default, map, Vector(kN, 0.0), 200);
  ASSERT_TRUE(d.converged);
  std::printf("iqn-ils, filter 1e-2: %d evaluations\n", d.evaluations);
  EXPECT_LE(d.evaluations, static_cast<int>(kN) + 3);
  EXPECT_LT(relative_error(d.z, exact), 1e-9);
  EXPECT_LE(iqn_default.columns(), static_cast<int>(kN));

  Accelerator aitken(settings_of(AccelerationKind::kAitken, 0.3), kN);
  Window a = run_window(aitken, map, Vector(kN, 0.0), 1000);
  ASSERT_TRUE(a.converged);
  EXPECT_LT(d.evaluations, a.evaluations);
}

TEST(CouplingAcceleration, IqnIlsReuseOfPreviousWindowsHalvesTheIterations) {
  // Windows of a slowly changing load b (and a slowly stiffening map), each started from the
  // previous window's converged state, as a coupled run goes.
  struct Run {
    double mean_evaluations = 0;
    int windows_starting_with_columns = 0;
  };
  auto run = [](int reuse_steps) {
    Accelerator iqn(settings_of(AccelerationKind::kIqnIls, 0.3, reuse_steps), kN);
    const LinearMap base(kN, -4.0, 0.5, 1);
    const LinearMap drift(kN, -1.0, 1.0, 2);  // only its b is used
    Vector z(kN, 0.0);
    constexpr int kWindows = 30;
    Run result;
    for (int window = 0; window < kWindows; ++window) {
      LinearMap map(kN, -4.0 * (1 + 0.002 * window), 0.5, 1);
      Vector b = base.b();
      for (std::size_t i = 0; i < kN; ++i) b[i] += 0.02 * window * drift.b()[i];
      map.set_b(b);
      Window w = run_window(iqn, map, z, 200);
      EXPECT_TRUE(w.converged) << window;
      EXPECT_LT(relative_error(w.z, map.fixed_point()), 1e-9) << window;
      EXPECT_LE(iqn.columns(), static_cast<int>(kN));
      if (w.first_columns > 0) ++result.windows_starting_with_columns;
      result.mean_evaluations += static_cast<double>(w.evaluations) / kWindows;
      z = w.z;
    }
    return result;
  };
  const Run without = run(0);
  const Run with = run(8);
  std::printf("iqn-ils mean evaluations per window: reuse 0: %.2f, reuse 8: %.2f\n",
              without.mean_evaluations, with.mean_evaluations);
  EXPECT_LE(with.mean_evaluations, 0.5 * without.mean_evaluations);
  EXPECT_EQ(without.windows_starting_with_columns, 0);
  EXPECT_EQ(with.windows_starting_with_columns, 29);  // all but the first
}

TEST(CouplingAcceleration, IqnIlsFilterDropsDependentAndRepeatedColumns) {
  LinearMap map(kN, -4.0, 0.5, 1);
  const Vector exact = map.fixed_point();
  Accelerator iqn(settings_of(AccelerationKind::kIqnIls, 0.3), kN);
  const Vector z0(kN, 0.0);
  const Vector z1 = iqn.next(z0, map(z0));
  EXPECT_EQ(iqn.columns(), 0);  // relaxed
  iqn.next(z1, map(z1));
  EXPECT_EQ(iqn.columns(), 1);
  // z2 - z1 = 2 (z1 - z0): the new column r2 - r1 = 2 (r1 - r0) repeats the first one.
  Vector z2(kN);
  for (std::size_t i = 0; i < kN; ++i) z2[i] = z1[i] + 2.0 * (z1[i] - z0[i]);
  const Vector after_dependent = iqn.next(z2, map(z2));
  EXPECT_EQ(iqn.columns(), 1);  // the first column: the dependent one is dropped
  EXPECT_TRUE(all_finite(after_dependent));
  // The same pair again: a zero column, dropped too.
  const Vector after_repeat = iqn.next(z2, map(z2));
  EXPECT_EQ(iqn.columns(), 1);
  EXPECT_TRUE(all_finite(after_repeat));

  // From there the iteration still converges, within the linear bound counted from here.
  Vector z = after_repeat;
  int evaluations = 0;
  bool converged = false;
  while (!converged && evaluations < 100) {
    Vector h = map(z);
    ++evaluations;
    converged = norm(difference(h, z)) <= kTolerance * norm(map.b());
    Vector z_next = iqn.next(z, h);
    ASSERT_TRUE(all_finite(z_next)) << evaluations;
    if (!converged) z = z_next;
  }
  ASSERT_TRUE(converged);
  std::printf("iqn-ils after a dependent and a repeated column: %d more evaluations\n",
              evaluations);
  EXPECT_LE(evaluations, static_cast<int>(kN) + 2);
  EXPECT_LT(relative_error(z, exact), 1e-9);
}

TEST(CouplingAcceleration, RestoredStateGivesBitIdenticalResults) {
  for (AccelerationKind kind :
       {AccelerationKind::kConstant, AccelerationKind::kAitken, AccelerationKind::kIqnIls}) {
    SCOPED_TRACE(static_cast<int>(kind));
    AccelerationSettings s = settings_of(kind, 0.3, 3);
    LinearMap map(kN, -4.0, 0.5, 1);
    LinearMap drift(kN, -1.0, 1.0, 2);
    const Vector base_b = map.b();
    auto set_window = [&](int window) {
      Vector b = base_b;
      for (std::size_t i = 0; i < kN; ++i) b[i] += 0.05 * window * drift.b()[i];
      map.set_b(b);
    };
    Accelerator original(s, kN);
    Vector z(kN, 0.0);
    for (int window = 0; window < 4; ++window) {
      set_window(window);
      Window w = run_window(original, map, z, 1000);
      ASSERT_TRUE(w.converged);
      z = w.z;
    }
    // Mid-window: three iterations of window 4, then the checkpoint.
    set_window(4);
    original.begin_step();
    for (int k = 0; k < 3; ++k) z = original.next(z, map(z));
    Accelerator restored(s, kN);
    restored.restore(original.state());
    EXPECT_TRUE(bit_identical(restored.state(), original.state()));
    EXPECT_EQ(restored.columns(), original.columns());
    // Both continue: the rest of window 4, then two more windows.
    for (int window = 4; window < 7; ++window) {
      if (window > 4) {
        set_window(window);
        original.begin_step();
        restored.begin_step();
      }
      for (int k = 0; k < 1000; ++k) {
        Vector h = map(z);
        Vector a = original.next(z, h);
        Vector b = restored.next(z, h);
        ASSERT_TRUE(bit_identical(a, b)) << "window " << window << " iteration " << k;
        if (norm(difference(h, z)) <= kTolerance * norm(map.b())) break;
        z = a;
      }
      original.end_step();
      restored.end_step();
    }
    EXPECT_TRUE(bit_identical(restored.state(), original.state()));
  }
}

// A window given up (abandon_step: not converged, not committed) leaves the accelerator as it
// was after the last converged window: its state() is bit-identical to the one saved then, and
// the next windows give bit-identical results to an accelerator that never saw it (the state
// the coupler writes when a step does not converge is then that of the last committed step).
TEST(CouplingAcceleration, AbandonedWindowLeavesTheStateOfTheLastConvergedOne) {
  for (AccelerationKind kind :
       {AccelerationKind::kConstant, AccelerationKind::kAitken, AccelerationKind::kIqnIls}) {
    SCOPED_TRACE(static_cast<int>(kind));
    AccelerationSettings s = settings_of(kind, 0.3, 3);
    LinearMap map(kN, -4.0, 0.5, 1);
    Accelerator tried(s, kN), twin(s, kN);
    Vector z(kN, 0.0);
    for (int window = 0; window < 3; ++window) {
      Window w = run_window(tried, map, z, 1000);
      ASSERT_TRUE(w.converged);
      z = w.z;
    }
    twin.restore(tried.state());
    const Vector saved = tried.state();
    // Four iterations of a window on another map, then given up.
    LinearMap other(kN, -4.0, 0.5, 7);
    tried.begin_step();
    Vector y = z;
    for (int k = 0; k < 4; ++k) y = tried.next(y, other(y));
    if (kind != AccelerationKind::kConstant)  // (constant relaxation keeps no history)
      ASSERT_FALSE(bit_identical(tried.state(), saved));
    tried.abandon_step();
    EXPECT_TRUE(bit_identical(tried.state(), saved));
    EXPECT_EQ(tried.columns(), twin.columns());
    for (Accelerator* a : {&tried, &twin}) a->begin_step();
    for (int k = 0; k < 50; ++k) {
      const Vector h = map(z);
      const Vector a = tried.next(z, h), b = twin.next(z, h);
      ASSERT_TRUE(bit_identical(a, b)) << "iteration " << k;
      z = a;
    }
  }
}

TEST(CouplingAcceleration, RestoreRefusesAStateOfAnotherLayoutKindOrSize) {
  LinearMap map(kN, -4.0, 0.5, 1);
  Accelerator iqn(settings_of(AccelerationKind::kIqnIls, 0.3, 2), kN);
  Window w = run_window(iqn, map, Vector(kN, 0.0), 100);
  ASSERT_TRUE(w.converged);
  const Vector good = iqn.state();

  auto refusal = [](Accelerator& acc, const Vector& s) -> std::string {
    const Vector before = acc.state();
    try {
      acc.restore(s);
    } catch (const std::invalid_argument& e) {
      EXPECT_TRUE(bit_identical(acc.state(), before)) << "a refused restore changed the state";
      return e.what();
    }
    return "";
  };
  Accelerator other(settings_of(AccelerationKind::kIqnIls, 0.3, 2), kN);
  Vector truncated(good.begin(), good.end() - 1);
  EXPECT_NE(refusal(other, truncated).find("truncated"), std::string::npos);
  Vector longer = good;
  longer.push_back(0);
  EXPECT_NE(refusal(other, longer).find("trailing"), std::string::npos);
  Vector retagged = good;
  retagged[0] = 1;
  EXPECT_NE(refusal(other, retagged).find("tag"), std::string::npos);
  Vector poisoned = good;
  poisoned.back() = std::nan("");
  EXPECT_NE(refusal(other, poisoned).find("non-finite"), std::string::npos);
  Accelerator aitken(settings_of(AccelerationKind::kAitken, 0.3), kN);
  EXPECT_NE(refusal(aitken, good).find("of kind iqn-ils"), std::string::npos);
  Accelerator bigger(settings_of(AccelerationKind::kIqnIls, 0.3, 2), kN + 1);
  EXPECT_NE(refusal(bigger, good).find("n = 20"), std::string::npos);
  EXPECT_EQ(refusal(other, good), "");
}

TEST(CouplingAcceleration, BadSettingsAndVectorsAreRefusedByName) {
  auto refusal = [](AccelerationSettings s, std::size_t n = kN) -> std::string {
    try {
      Accelerator acc(s, n);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  auto with = [](auto change) {
    AccelerationSettings s;
    change(s);
    return s;
  };
  EXPECT_EQ(refusal(AccelerationSettings{}), "");
  EXPECT_NE(refusal(with([](auto& s) { s.reuse_steps = -1; })).find("reuse_steps"),
            std::string::npos);
  for (double f : {0.0, -1e-3, 1e-20, 1.0, std::nan("")})
    EXPECT_NE(refusal(with([f](auto& s) { s.filter = f; })).find("filter"), std::string::npos) << f;
  for (double omega : {0.0, -0.5, 1.5, std::nan("")})
    for (AccelerationKind kind :
         {AccelerationKind::kConstant, AccelerationKind::kAitken, AccelerationKind::kIqnIls})
      EXPECT_NE(refusal(with([=](auto& s) {
                  s.kind = kind;
                  s.relaxation = omega;
                })).find("relaxation"),
                std::string::npos)
          << omega;
  EXPECT_NE(refusal(with([](auto& s) { s.max_columns = -2; })).find("max_columns"),
            std::string::npos);
  EXPECT_NE(refusal(with([](auto& s) { s.kind = static_cast<AccelerationKind>(7); })).find("kind"),
            std::string::npos);
  EXPECT_NE(refusal(AccelerationSettings{}, 0).find("n "), std::string::npos);

  Accelerator acc(AccelerationSettings{}, kN);
  auto next_refusal = [&acc](const Vector& input, const Vector& output) -> std::string {
    try {
      acc.next(input, output);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(next_refusal(Vector(kN - 1), Vector(kN)).find("input"), std::string::npos);
  EXPECT_NE(next_refusal(Vector(kN), Vector(kN + 1)).find("output"), std::string::npos);
  Vector bad(kN, 0.0);
  bad[4] = std::nan("");
  EXPECT_NE(next_refusal(Vector(kN), bad).find("output: value 4 is not finite"), std::string::npos);
  // Nothing was recorded by the refused calls: the first accepted call still relaxes.
  EXPECT_EQ(next_refusal(Vector(kN, 0.0), Vector(kN, 1.0)), "");
  EXPECT_EQ(acc.columns(), 0);
}

// The stall check behind the coupler's accelerator restart: a cycle that has not halved the best
// earlier residual in four iterations is a stall, progress is not, and the check runs at 6, 10,
// 14 ... iterations only.
TEST(CouplingAcceleration, StallIsACycleThatDoesNotHalveTheBestEarlierResidual) {
  using ffsi::coupling::iterations_stalled;
  const std::vector<double> cycle = {0.5, 0.05, 0.03, 0.04, 0.03, 0.04};  // best 0.05 -> 0.03
  EXPECT_TRUE(iterations_stalled(cycle));
  EXPECT_FALSE(iterations_stalled({0.5, 0.05, 0.02, 0.04, 0.03, 0.04}));   // 0.02 halved 0.05
  EXPECT_FALSE(iterations_stalled({0.5, 0.25, 0.12, 0.06, 0.03, 0.015}));  // converging
  EXPECT_FALSE(iterations_stalled({0.5, 0.05, 0.03, 0.04, 0.03}));         // too early
  std::vector<double> seven = cycle;
  seven.push_back(0.03);
  EXPECT_FALSE(iterations_stalled(seven));  // between checks
  std::vector<double> ten = cycle;
  for (double r : {0.035, 0.04, 0.035, 0.04}) ten.push_back(r);  // best 0.03 -> 0.035
  EXPECT_TRUE(iterations_stalled(ten));
  ten.back() = 0.01;  // a restarted accelerator that got going
  EXPECT_FALSE(iterations_stalled(ten));
}
