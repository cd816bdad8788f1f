#include "references.hpp"

#include <algorithm>
#include <cmath>

namespace pp {

void minimum_jerk(double t, double start, double duration, double& s, double& ds,
                  double& dds) {
  const double tau = (t - start) / duration;
  if (tau <= 0.0) {
    s = ds = dds = 0.0;
    return;
  }
  if (tau >= 1.0) {
    s = 1.0;
    ds = dds = 0.0;
    return;
  }
  const double tau2 = tau * tau;
  s = tau2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
  ds = tau2 * (30.0 + tau * (-60.0 + 30.0 * tau)) / duration;
  dds = tau * (60.0 + tau * (-180.0 + 120.0 * tau)) / (duration * duration);
}

Constant::Constant(const Eigen::VectorXd& value)
    : Reference(static_cast<int>(value.size())), value_(value) {}

void Constant::evaluate(double, ReferenceRows& out) const {
  out.setZero(3, dim());
  out.row(0) = value_.transpose();
}

Sinusoid::Sinusoid(const Eigen::VectorXd& offset, const Eigen::VectorXd& amplitude,
                   double frequency, double phase)
    : Reference(static_cast<int>(offset.size())),
      offset_(offset),
      amplitude_(amplitude),
      frequency_(frequency),
      phase_(phase) {}

void Sinusoid::evaluate(double t, ReferenceRows& out) const {
  const double angle = frequency_ * t + phase_;
  const double c = std::cos(angle), s = std::sin(angle), w = frequency_;
  out.resize(3, dim());
  for (int j = 0; j < dim(); ++j) {
    out(0, j) = c * amplitude_[j] + offset_[j];
    out(1, j) = -w * s * amplitude_[j];
    out(2, j) = -w * w * c * amplitude_[j];
  }
}

Circle::Circle(const Eigen::Vector3d& centre, double radius, double frequency, double phase,
               const Eigen::Vector3d& u, const Eigen::Vector3d& v, double ramp_time)
    : Reference(3),
      centre_(centre),
      u_(u),
      v_(v),
      radius_(radius),
      frequency_(frequency),
      phase_(phase),
      ramp_(ramp_time) {}

void Circle::evaluate(double t, ReferenceRows& out) const {
  const double r = radius_, w = frequency_, ramp = ramp_;
  double angle, omega, alpha;
  if (ramp > 0 && t < ramp) {
    const double tau = std::max(t, 0.0) / ramp;
    double speed, rate, unused;
    minimum_jerk(t, 0.0, ramp, speed, rate, unused);
    const double travelled = ramp * std::pow(tau, 4) * (2.5 + tau * (-3.0 + tau));
    angle = phase_ + w * travelled;
    omega = w * speed;
    alpha = w * rate;
  } else {
    angle = phase_ + w * (t - 0.5 * ramp);
    omega = w;
    alpha = 0.0;
  }
  const double c = r * std::cos(angle), s = r * std::sin(angle);
  const double k[3][2] = {{c, s},
                          {-omega * s, omega * c},
                          {-alpha * s - omega * omega * c, alpha * c - omega * omega * s}};
  out.resize(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = k[i][0] * u_[j] + k[i][1] * v_[j];
  out.row(0) += centre_.transpose();
}

MinimumJerkRamp::MinimumJerkRamp(const Eigen::VectorXd& before, const Eigen::VectorXd& after,
                                 double start, double duration)
    : Reference(static_cast<int>(before.size())),
      before_(before),
      delta_(after - before),
      start_(start),
      duration_(duration) {}

void MinimumJerkRamp::evaluate(double t, ReferenceRows& out) const {
  double s, ds, dds;
  minimum_jerk(t, start_, duration_, s, ds, dds);
  out.resize(3, dim());
  for (int j = 0; j < dim(); ++j) {
    out(0, j) = s * delta_[j] + before_[j];
    out(1, j) = ds * delta_[j];
    out(2, j) = dds * delta_[j];
  }
}

Piecewise::Piecewise(const std::vector<double>& times, const Eigen::MatrixXd& values)
    : Reference(static_cast<int>(values.cols())), times_(times), values_(values) {}

void Piecewise::evaluate(double t, ReferenceRows& out) const {
  out.setZero(3, dim());
  const long n = static_cast<long>(times_.size());
  const long k = std::upper_bound(times_.begin(), times_.end(), t) - times_.begin() - 1;
  if (k < 0) {
    out.row(0) = values_.row(0);
  } else if (k >= n - 1) {
    out.row(0) = values_.row(n - 1);
  } else {
    double s, ds, dds;
    minimum_jerk(t, times_[k], times_[k + 1] - times_[k], s, ds, dds);
    for (int j = 0; j < dim(); ++j) {
      const double delta = values_(k + 1, j) - values_(k, j);
      out(0, j) = values_(k, j) + s * delta;
      out(1, j) = ds * delta;
      out(2, j) = dds * delta;
    }
  }
}

Shifted::Shifted(ReferencePtr base, const Eigen::VectorXd& offset)
    : Reference(base->dim()), base_(std::move(base)), offset_(offset) {}

void Shifted::evaluate(double t, ReferenceRows& out) const {
  base_->evaluate(t, out);
  out.row(0) += offset_.transpose();
}

}  // namespace pp
