#include "closed_loop.hpp"

#include <cmath>
#include <limits>

#include "monitor.hpp"

namespace pp {
namespace {

const double EPS = std::numeric_limits<double>::epsilon();
const double SQRT_EPS = std::sqrt(EPS);
const double NUM_JAC_DIFF_REJECT = std::pow(EPS, 0.875);
const double NUM_JAC_DIFF_SMALL = std::pow(EPS, 0.75);
const double NUM_JAC_DIFF_BIG = std::pow(EPS, 0.25);
const double NUM_JAC_MIN_FACTOR = 1e3 * EPS;

// numpy's argmax of |column|: the first NaN, else the first largest.
int argmax_abs(const Eigen::Ref<const Vec>& column) {
  int best = 0;
  for (int i = 0; i < column.size(); ++i) {
    if (std::isnan(column[i])) return i;
    if (std::abs(column[i]) > std::abs(column[best])) best = i;
  }
  return best;
}

// numpy's maximum: NaN propagates.
double nan_max(double a, double b) { return std::isnan(a) || std::isnan(b) ? NAN : std::max(a, b); }

}  // namespace

ClosedLoop::ClosedLoop(Plant& plant, Controller& controller, DriveCompensation* compensation,
                       double atol)
    : plant_(plant),
      controller_(controller),
      compensation_(compensation),
      atol_(atol),
      u_(Vec::Zero(plant.nv())) {}

void ClosedLoop::rhs(double t, const Vec& x, Vec& out) {
  ++n_rhs;
  const int nv = plant_.nv();
  const auto q = x.head(nv), dq = x.tail(nv);
  const ContactState& state = plant_.contact_state(q, dq);
  const double f = plant_.has_contact() ? state.normal_force : 0.0;
  out.resize(2 * nv);
  if (controller_.torque(t, q, dq, f, u_).kind != ControlVerdict::kOk) {
    ++n_rejected;
    out.setConstant(NAN);
    return;
  }
  if (compensation_) u_ += compensation_->torque(q, dq);
  out.head(nv) = dq;
  out.tail(nv) = plant_.acceleration(q, dq, u_, state);
  last_t_ = t;  // the Jacobian at an accepted step reuses it
  last_x_ = x;
  last_f_ = out;
}

Mat ClosedLoop::jacobian(double t, const Vec& x) {
  const long n = x.size();
  Vec f0;
  if (last_t_ && *last_t_ == t && last_x_ == x) {
    f0 = last_f_;
  } else {
    rhs(t, x, f0);
  }
  if (!f0.allFinite()) {
    // the solver accepted an inadmissible state: the loop undoes that step, so any
    // Jacobian serves until then
    if (!last_jacobian_)
      throw FloatingPointError(format("closed loop undefined at its start, t = %.6g s", t));
    return *last_jacobian_;
  }
  // scipy.integrate._ivp.common.num_jac, dense
  Vec factor = factor_.size() == n ? factor_ : Vec::Constant(n, std::sqrt(EPS));
  Vec y_scale(n), h(n);
  for (long i = 0; i < n; ++i) {
    const double sign = f0[i] >= 0 ? 1.0 : -1.0;
    y_scale[i] = sign * std::max(atol_, std::abs(x[i]));
    h[i] = (x[i] + factor[i] * y_scale[i]) - x[i];
    while (h[i] == 0) {
      factor[i] *= 10;
      h[i] = (x[i] + factor[i] * y_scale[i]) - x[i];
    }
  }
  Mat f_new(n, n), diff(n, n);
  Vec shifted = x, column(n);
  for (long i = 0; i < n; ++i) {
    shifted[i] = x[i] + h[i];
    rhs(t, shifted, column);
    shifted[i] = x[i];
    f_new.col(i) = column;
    diff.col(i) = column - f0;
  }
  Vec max_diff(n), scale(n);
  for (long i = 0; i < n; ++i) {
    const int k = argmax_abs(diff.col(i));
    max_diff[i] = std::abs(diff(k, i));
    scale[i] = nan_max(std::abs(f0[k]), std::abs(f_new(k, i)));
  }
  for (long i = 0; i < n; ++i) {
    if (!(max_diff[i] < NUM_JAC_DIFF_REJECT * scale[i])) continue;
    const double new_factor = 10 * factor[i];
    const double h_new = (x[i] + new_factor * y_scale[i]) - x[i];
    shifted[i] = x[i] + h_new;
    rhs(t, shifted, column);
    shifted[i] = x[i];
    const Vec diff_new = column - f0;
    const int k = argmax_abs(diff_new);
    const double max_diff_new = std::abs(diff_new[k]);
    const double scale_new = nan_max(std::abs(f0[k]), std::abs(column[k]));
    if (max_diff[i] * scale_new < max_diff_new * scale[i]) {
      factor[i] = new_factor;
      h[i] = h_new;
      diff.col(i) = diff_new;
      scale[i] = scale_new;
      max_diff[i] = max_diff_new;
    }
  }
  for (long i = 0; i < n; ++i) {
    diff.col(i) /= h[i];
    if (max_diff[i] < NUM_JAC_DIFF_SMALL * scale[i]) factor[i] *= 10;
    if (max_diff[i] > NUM_JAC_DIFF_BIG * scale[i]) factor[i] *= 0.1;
    factor[i] = std::max(factor[i], NUM_JAC_MIN_FACTOR);
  }
  factor_ = factor;
  // a column whose perturbation left the domain of T, again in the opposite direction
  for (long j = 0; j < n; ++j) {
    if (diff.col(j).allFinite()) continue;
    const double sign = f0[j] > 0 ? 1.0 : (f0[j] < 0 ? -1.0 : 1.0);
    const double step = -SQRT_EPS * std::max(atol_, std::abs(x[j])) * sign;
    shifted[j] = x[j] + step;
    rhs(t, shifted, column);
    shifted[j] = x[j];
    diff.col(j) = (column - f0) / step;
  }
  if (!diff.allFinite())
    throw FloatingPointError(format("closed-loop Jacobian is not finite at t = %.6g s", t));
  last_jacobian_ = diff;
  return diff;
}

}  // namespace pp
