#include "monitor.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "envelope.hpp"

namespace pp {

std::string format(const char* pattern, ...) {
  char buffer[512];
  va_list args;
  va_start(args, pattern);
  std::vsnprintf(buffer, sizeof buffer, pattern, args);
  va_end(args);
  return buffer;
}

EnvelopeMonitor::EnvelopeMonitor(std::shared_ptr<const Task> task, const Mat& parameters,
                                 std::vector<std::string> names)
    : task_(std::move(task)), parameters_(parameters), names_(std::move(names)) {
  const int m = size();
  if (parameters_.rows() != 6 || parameters_.cols() != m || task_->size() != m)
    throw std::invalid_argument("the monitor needs 6 envelope rows and a column per error");
  min_margin = Vec::Constant(m, INFINITY);
  max_xi = Vec::Constant(m, -INFINITY);
  min_xi = Vec::Constant(m, INFINITY);
}

void EnvelopeMonitor::normalized_errors(double t, const Vec3& p, double f, const Mat3& rotation,
                                        Vec& e, Vec& rho, Vec& xi) const {
  task_->errors(t, p, f, rotation, e);
  const int m = size();
  rho.resize(m);
  xi.resize(m);
  for (int i = 0; i < m; ++i) {
    double rate, acceleration;
    performance(t, parameters_(0, i), parameters_(1, i), parameters_(2, i), rho[i], rate,
                acceleration);
    xi[i] = e[i] / rho[i];
  }
}

std::optional<Violation> EnvelopeMonitor::violation(double t, const Vec& xi) const {
  for (int i = 0; i < size(); ++i) {
    if (!inside_domain(xi[i], lower(i), upper(i)) || !std::isfinite(xi[i]))
      return Violation{t, names_[i], xi[i], lower(i), upper(i), false};
  }
  return std::nullopt;
}

std::optional<Violation> EnvelopeMonitor::check(double t, const Vec& xi, bool interpolated) {
  for (int i = 0; i < size(); ++i) {
    const double margin = std::min(xi[i] - lower(i), upper(i) - xi[i]);
    min_margin[i] = std::fmin(min_margin[i], margin);  // fmin/fmax: NaN is reported by
    max_xi[i] = std::fmax(max_xi[i], xi[i]);           // violation(), not spread here
    min_xi[i] = std::fmin(min_xi[i], xi[i]);
  }
  std::optional<Violation> found = violation(t, xi);
  if (found) found->interpolated = interpolated;
  if (found && !first_violation) first_violation = found;
  return found;
}

std::string Violation::describe() const {
  const char* side = xi <= lower ? "lower" : "upper";
  const char* where = interpolated ? " (output sample between accepted steps)" : "";
  return format("xi_%s = %.6g crossed its %s bound (%g, %g) at t = %.6g s%s", signal.c_str(),
                xi, side, lower + 0.0, upper + 0.0, t, where);
}

}  // namespace pp
