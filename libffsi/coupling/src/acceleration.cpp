#include "ffsi/coupling/acceleration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ffsi::coupling {

namespace {

// Aitken's |omega| bounds (why: acceleration.hpp).
constexpr double kAitkenMinOmega = 1e-8;
constexpr double kAitkenMaxOmega = 10.0;

// Below this, the filter would keep columns whose new part is round-off, and their huge
// coefficients would amplify it.
constexpr double kMinFilter = 1e-14;

// state(): a tag and a layout version first, so that a checkpoint of something else, or of an
// older layout, is refused instead of misread.
constexpr double kStateTag = 0x46465341;  // "FFSA"
constexpr double kStateVersion = 1;

// Plain sequential loops: the summation order is fixed, so results are bit-reproducible.
double dot(const double* a, const double* b, std::size_t n) {
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

void add_scaled(double* y, double a, const double* x, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) y[i] += a * x[i];
}

std::string kind_name(AccelerationKind k) {
  switch (k) {
    case AccelerationKind::kConstant:
      return "constant";
    case AccelerationKind::kAitken:
      return "aitken";
    case AccelerationKind::kIqnIls:
      return "iqn-ils";
  }
  return "unknown";
}

void check_vector(const std::vector<double>& v, std::size_t n, const char* name) {
  if (v.size() != n)
    throw std::invalid_argument(std::string("accelerator ") + name + ": " +
                                std::to_string(v.size()) + " values, expected " +
                                std::to_string(n));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      throw std::invalid_argument(std::string("accelerator ") + name + ": value " +
                                  std::to_string(i) + " is not finite (" + std::to_string(v[i]) +
                                  ")");
}

// Reads state() back, refusing anything that does not fit exactly.
class StateReader {
 public:
  explicit StateReader(const std::vector<double>& s) : s_(s) {}
  double value(const char* what) {
    if (at_ >= s_.size())
      throw std::invalid_argument(std::string("accelerator state: truncated at ") + what);
    return s_[at_++];
  }
  std::size_t count(const char* what, std::size_t limit) {
    double v = value(what);
    if (!(v >= 0 && v <= static_cast<double>(limit) && v == std::floor(v)))
      throw std::invalid_argument(std::string("accelerator state: bad ") + what + " (" +
                                  std::to_string(v) + ")");
    return static_cast<std::size_t>(v);
  }
  std::vector<double> vector(std::size_t n, const char* what) {
    if (s_.size() - at_ < n)
      throw std::invalid_argument(std::string("accelerator state: truncated in ") + what);
    std::vector<double> v(s_.begin() + at_, s_.begin() + at_ + n);
    at_ += n;
    return v;
  }
  bool at_end() const { return at_ == s_.size(); }

 private:
  const std::vector<double>& s_;
  std::size_t at_ = 0;
};

// V = Q R for columns added newest first, each dropped when its part orthogonal to the kept
// ones before it is below filter * its own norm (preCICE's QR2 filter). Q is n x m column-major,
// R upper triangular, row-major with a fixed stride.
class FilteredQr {
 public:
  FilteredQr(std::size_t n, std::size_t capacity, double filter)
      : n_(n), capacity_(capacity), filter_(filter), q_(n * capacity), r_(capacity * capacity) {}

  std::size_t size() const { return m_; }
  bool full() const { return m_ == capacity_; }

  // Returns false (and leaves the factorisation as it was) when the column is filtered out.
  bool add(const std::vector<double>& column) {
    if (full()) return false;
    std::vector<double> v = column;
    const double norm0 = std::sqrt(dot(v.data(), v.data(), n_));
    if (!(norm0 > 0 && std::isfinite(norm0))) return false;
    // Modified Gram-Schmidt; a second pass when the first cancelled more than 1 - 1/sqrt(2)
    // of the norm (Kahan's criterion): Q then stays orthogonal to round-off ("twice is
    // enough"), whatever the condition of V.
    std::vector<double> coefficient(m_, 0.0);
    double norm = norm0;
    for (int pass = 0; pass < 2; ++pass) {
      const double norm_before = norm;
      for (std::size_t i = 0; i < m_; ++i) {
        const double* qi = &q_[i * n_];
        const double h = dot(qi, v.data(), n_);
        coefficient[i] += h;
        add_scaled(v.data(), -h, qi, n_);
      }
      norm = std::sqrt(dot(v.data(), v.data(), n_));
      if (norm > kReorthogonalisation * norm_before) break;
    }
    if (norm < filter_ * norm0) return false;
    double* qm = &q_[m_ * n_];
    for (std::size_t i = 0; i < n_; ++i) qm[i] = v[i] / norm;
    for (std::size_t i = 0; i < m_; ++i) r_[i * capacity_ + m_] = coefficient[i];
    r_[m_ * capacity_ + m_] = norm;
    ++m_;
    return true;
  }

  // c = argmin |V c + residual| = -R^{-1} Q^T residual. Q^T residual is projected one column at
  // a time (the modified Gram-Schmidt order, more accurate than independent dot products).
  std::vector<double> least_squares(std::vector<double> residual) const {
    std::vector<double> rhs(m_), c(m_);
    for (std::size_t i = 0; i < m_; ++i) {
      const double* qi = &q_[i * n_];
      rhs[i] = -dot(qi, residual.data(), n_);
      add_scaled(residual.data(), rhs[i], qi, n_);
    }
    for (std::size_t i = m_; i-- > 0;) {
      double s = rhs[i];
      for (std::size_t j = i + 1; j < m_; ++j) s -= r_[i * capacity_ + j] * c[j];
      c[i] = s / r_[i * capacity_ + i];
    }
    return c;
  }

 private:
  static constexpr double kReorthogonalisation = 0.70710678118654752;  // 1/sqrt(2)
  std::size_t n_, capacity_;
  double filter_;
  std::vector<double> q_, r_;
  std::size_t m_ = 0;
};

}  // namespace

Accelerator::Accelerator(AccelerationSettings settings, std::size_t n)
    : settings_(settings), n_(n) {
  const auto& s = settings_;
  if (s.kind != AccelerationKind::kConstant && s.kind != AccelerationKind::kAitken &&
      s.kind != AccelerationKind::kIqnIls)
    throw std::invalid_argument("acceleration kind: unknown value " +
                                std::to_string(static_cast<int>(s.kind)));
  if (!(s.relaxation > 0 && s.relaxation <= 1))
    throw std::invalid_argument("acceleration relaxation = " + std::to_string(s.relaxation) +
                                ": must be in (0, 1]");
  if (s.reuse_steps < 0)
    throw std::invalid_argument("acceleration reuse_steps = " + std::to_string(s.reuse_steps) +
                                ": must be >= 0");
  if (!(s.filter >= kMinFilter && s.filter < 1))
    throw std::invalid_argument("acceleration filter = " + std::to_string(s.filter) +
                                ": must be in [1e-14, 1)");
  if (s.max_columns < 0)
    throw std::invalid_argument("acceleration max_columns = " + std::to_string(s.max_columns) +
                                ": must be >= 0");
  if (n_ == 0) throw std::invalid_argument("accelerator n (interface size) must be > 0");
  omega_of_last_window_ = s.relaxation;
  begin_step();
}

void Accelerator::clear_step_history() {
  has_previous_ = false;
  previous_residual_.clear();
  previous_output_.clear();
  step_columns_.clear();
  // The first omega of the next window (Aitken; the others ignore it).
  omega_ = std::copysign(std::min(settings_.relaxation, std::fabs(omega_of_last_window_)),
                         omega_of_last_window_);
}

void Accelerator::begin_step() {
  clear_step_history();
  columns_at_begin_ = columns_in_use_;
}

void Accelerator::abandon_step() {
  clear_step_history();
  columns_in_use_ = columns_at_begin_;
}

void Accelerator::end_step() {
  if (settings_.kind == AccelerationKind::kAitken && has_previous_) omega_of_last_window_ = omega_;
  // A window that added no column is not counted: it brings no information, and counting it
  // would empty the reuse memory exactly when reuse works best (windows of one or two
  // iterations).
  if (settings_.kind == AccelerationKind::kIqnIls && settings_.reuse_steps > 0 &&
      !step_columns_.empty()) {
    reused_.push_front(std::move(step_columns_));
    while (reused_.size() > static_cast<std::size_t>(settings_.reuse_steps)) reused_.pop_back();
    // Columns beyond the cap would never be used again: drop them, oldest first.
    if (settings_.max_columns > 0) {
      std::size_t kept = 0;
      for (auto& window : reused_) {
        std::size_t room = static_cast<std::size_t>(settings_.max_columns) - kept;
        if (window.size() > room) window.resize(room);
        kept += window.size();
      }
      while (!reused_.empty() && reused_.back().empty()) reused_.pop_back();
    }
  }
  clear_step_history();
}

std::vector<double> Accelerator::next(const std::vector<double>& input,
                                      const std::vector<double>& output) {
  check_vector(input, n_, "input");
  check_vector(output, n_, "output");
  std::vector<double> residual(n_);
  for (std::size_t i = 0; i < n_; ++i) residual[i] = output[i] - input[i];
  switch (settings_.kind) {
    case AccelerationKind::kConstant:
      return next_constant(input, residual);
    case AccelerationKind::kAitken:
      return next_aitken(input, residual);
    case AccelerationKind::kIqnIls:
      return next_iqn(input, output, residual);
  }
  throw std::logic_error("accelerator: unknown kind");
}

std::vector<double> Accelerator::next_constant(const std::vector<double>& input,
                                               const std::vector<double>& residual) const {
  std::vector<double> z = input;
  add_scaled(z.data(), settings_.relaxation, residual.data(), n_);
  return z;
}

std::vector<double> Accelerator::next_aitken(const std::vector<double>& input,
                                             const std::vector<double>& residual) {
  if (has_previous_) {
    std::vector<double> delta(n_);
    for (std::size_t i = 0; i < n_; ++i) delta[i] = residual[i] - previous_residual_[i];
    double denominator = dot(delta.data(), delta.data(), n_);
    double omega = -omega_ * dot(previous_residual_.data(), delta.data(), n_) / denominator;
    // r_k = r_{k-1} (no secant information) or an overflow: keep the last omega.
    if (denominator > 0 && std::isfinite(omega))
      omega_ = std::copysign(std::clamp(std::fabs(omega), kAitkenMinOmega, kAitkenMaxOmega), omega);
  }
  previous_residual_ = residual;
  has_previous_ = true;
  std::vector<double> z = input;
  add_scaled(z.data(), omega_, residual.data(), n_);
  return z;
}

std::vector<double> Accelerator::next_iqn(const std::vector<double>& input,
                                          const std::vector<double>& output,
                                          const std::vector<double>& residual) {
  if (has_previous_) {
    Column c{std::vector<double>(n_), std::vector<double>(n_)};
    for (std::size_t i = 0; i < n_; ++i) {
      c.delta_residual[i] = residual[i] - previous_residual_[i];
      c.delta_output[i] = output[i] - previous_output_[i];
    }
    step_columns_.insert(step_columns_.begin(), std::move(c));
  }
  previous_residual_ = residual;
  previous_output_ = output;
  has_previous_ = true;

  // The candidate columns, newest first: this window's, then the reused windows' in order.
  struct Ref {
    Columns* owner;
    std::size_t index;
  };
  std::vector<Ref> candidates;
  candidates.reserve(step_columns_.size());
  for (std::size_t j = 0; j < step_columns_.size(); ++j) candidates.push_back({&step_columns_, j});
  for (auto& window : reused_)
    for (std::size_t j = 0; j < window.size(); ++j) candidates.push_back({&window, j});
  if (settings_.max_columns > 0 &&
      candidates.size() > static_cast<std::size_t>(settings_.max_columns))
    candidates.resize(static_cast<std::size_t>(settings_.max_columns));

  FilteredQr qr(n_, std::min(candidates.size(), n_), settings_.filter);
  std::vector<const Column*> kept;
  std::vector<Ref> dropped;
  for (const Ref& ref : candidates) {
    if (qr.full()) break;  // a full basis of R^n: older columns add nothing
    const Column& column = (*ref.owner)[ref.index];
    if (qr.add(column.delta_residual))
      kept.push_back(&column);
    else
      dropped.push_back(ref);
  }

  columns_in_use_ = static_cast<int>(kept.size());
  std::vector<double> z;
  if (kept.empty()) {
    z = next_constant(input, residual);
  } else {
    const std::vector<double> c = qr.least_squares(residual);
    z = output;
    for (std::size_t j = 0; j < kept.size(); ++j)
      add_scaled(z.data(), c[j], kept[j]->delta_output.data(), n_);
  }

  // Filtered columns leave V and W for good (as in preCICE): they stay dependent on the newer
  // ones, and keeping them would only cost the orthogonalisation again. Erased last to first,
  // so the indices of the same owner stay valid.
  for (auto it = dropped.rbegin(); it != dropped.rend(); ++it)
    it->owner->erase(it->owner->begin() + static_cast<std::ptrdiff_t>(it->index));
  return z;
}

std::vector<double> Accelerator::state() const {
  std::vector<double> s = {kStateTag,
                           kStateVersion,
                           static_cast<double>(static_cast<int>(settings_.kind)),
                           static_cast<double>(n_),
                           has_previous_ ? 1.0 : 0.0,
                           omega_,
                           omega_of_last_window_,
                           static_cast<double>(columns_in_use_)};
  auto append = [&s](const std::vector<double>& v) { s.insert(s.end(), v.begin(), v.end()); };
  auto append_columns = [&](const Columns& columns) {
    s.push_back(static_cast<double>(columns.size()));
    for (const auto& c : columns) {
      append(c.delta_residual);
      append(c.delta_output);
    }
  };
  if (has_previous_) {
    append(previous_residual_);
    // Only IQN-ILS keeps the previous output.
    if (settings_.kind == AccelerationKind::kIqnIls) append(previous_output_);
  }
  append_columns(step_columns_);
  s.push_back(static_cast<double>(reused_.size()));
  for (const auto& window : reused_) append_columns(window);
  return s;
}

void Accelerator::restore(const std::vector<double>& s) {
  StateReader in(s);
  if (in.value("tag") != kStateTag)
    throw std::invalid_argument("accelerator state: not an accelerator state (tag)");
  if (double version = in.value("version"); version != kStateVersion)
    throw std::invalid_argument("accelerator state: layout version " + std::to_string(version) +
                                ", expected " + std::to_string(kStateVersion));
  if (double kind = in.value("kind"); kind != static_cast<int>(settings_.kind))
    throw std::invalid_argument(
        "accelerator state: of kind " +
        (kind == std::floor(kind) && kind >= 0 && kind <= 2
             ? kind_name(static_cast<AccelerationKind>(static_cast<int>(kind)))
             : std::to_string(kind)) +
        ", this accelerator is " + kind_name(settings_.kind));
  if (double n = in.value("n"); n != static_cast<double>(n_))
    throw std::invalid_argument("accelerator state: n = " + std::to_string(n) + ", expected " +
                                std::to_string(n_));
  for (double v : s)
    if (!std::isfinite(v)) throw std::invalid_argument("accelerator state: a non-finite value");
  const bool has_previous = in.count("has_previous", 1) == 1;
  const double omega = in.value("omega");
  const double omega_of_last_window = in.value("omega_of_last_window");
  for (double w : {omega, omega_of_last_window})
    if (!(std::fabs(w) >= kAitkenMinOmega && std::fabs(w) <= kAitkenMaxOmega))
      throw std::invalid_argument("accelerator state: omega " + std::to_string(w) +
                                  " out of range");
  const int columns_in_use = static_cast<int>(in.count("columns_in_use", n_));
  std::vector<double> previous_residual, previous_output;
  if (has_previous) {
    previous_residual = in.vector(n_, "previous residual");
    if (settings_.kind == AccelerationKind::kIqnIls)
      previous_output = in.vector(n_, "previous output");
  }
  auto read_columns = [&](const char* what) {
    Columns columns(in.count(what, s.size() / (2 * n_)));
    for (auto& c : columns) {
      c.delta_residual = in.vector(n_, what);
      c.delta_output = in.vector(n_, what);
    }
    return columns;
  };
  Columns step_columns = read_columns("in-step columns");
  std::deque<Columns> reused(in.count("reused windows", s.size()));
  for (auto& window : reused) window = read_columns("reused columns");
  if (!in.at_end()) throw std::invalid_argument("accelerator state: trailing values");

  // Everything read: only now replace the current state (a refused state changes nothing).
  has_previous_ = has_previous;
  omega_ = omega;
  omega_of_last_window_ = omega_of_last_window;
  columns_in_use_ = columns_at_begin_ = columns_in_use;
  previous_residual_ = std::move(previous_residual);
  previous_output_ = std::move(previous_output);
  step_columns_ = std::move(step_columns);
  reused_ = std::move(reused);
  // A restart with a smaller reuse_steps follows its own settings.
  while (reused_.size() > static_cast<std::size_t>(settings_.reuse_steps)) reused_.pop_back();
}

bool iterations_stalled(const std::vector<double>& residuals) {
  const std::size_t n = residuals.size();
  if (n < 6 || n % 4 != 2) return false;
  const double before = *std::min_element(residuals.begin(), residuals.end() - 4);
  const double recent = *std::min_element(residuals.end() - 4, residuals.end());
  return recent > 0.5 * before;
}

}  // namespace ffsi::coupling
