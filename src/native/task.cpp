#include "task.hpp"

namespace pp {
namespace {

Mat3 skew(const Vec3& v) {
  Mat3 out;
  out << 0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0;
  return out;
}

}  // namespace

Mat3 jlog3_series(const Mat3& rotation, const Vec3& r) {
  const double theta_sq = r.dot(r);
  if (theta_sq >= kSmallAngle * kSmallAngle) return jlog3(rotation);
  const Mat3 R = skew(r);
  return Mat3::Identity() + 0.5 * R + (1.0 / 12.0 + theta_sq / 720.0) * (R * R);
}

Mat3 jlog3_derivative(const Mat3& rotation, const Vec3& v, const Vec3& r, const Mat3& jlog) {
  const double theta_sq = r.dot(r);
  if (theta_sq >= kSmallAngle * kSmallAngle) return hlog3(rotation, v);
  const Vec3 r_dot = jlog * v;
  const double beta = 1.0 / 12.0 + theta_sq / 720.0;
  const double beta_rate = 1.0 / 360.0 + theta_sq / 7560.0;
  const Mat3 R = skew(r), R_dot = skew(r_dot);
  return 0.5 * R_dot + beta_rate * r.dot(r_dot) * (R * R) + beta * (R_dot * R + R * R_dot);
}

void OrientationTarget::error(const Mat3& tip_rotation, double* out) const {
  const Vec3 r = log3(rotation.transpose() * tip_rotation);
  for (size_t i = 0; i < rows.size(); ++i) out[i] = r[rows[i]];
}

void OrientationTarget::jacobians(const Mat3& tip_rotation, const Mat3x& jacobian_omega,
                                  const Mat3x& jacobian_omega_dot, CRef dq, Vec& error, Mat& J,
                                  Mat& dJ) const {
  const Mat3 error_rotation = rotation.transpose() * tip_rotation;
  const Vec3 r = log3(error_rotation);
  const Mat3 jlog = jlog3_series(error_rotation, r);
  const Mat3x to_body = tip_rotation.transpose() * jacobian_omega;
  const Vec3 body_omega = to_body * dq;
  const Mat3 dlog = jlog3_derivative(error_rotation, body_omega, r, jlog);
  const Mat3 rate = dlog - jlog * skew(body_omega);
  const Mat3x body_dot = tip_rotation.transpose() * jacobian_omega_dot;
  const int k = static_cast<int>(rows.size());
  error.resize(k);
  J.resize(k, jacobian_omega.cols());
  dJ.resize(k, jacobian_omega.cols());
  for (int i = 0; i < k; ++i) {
    error[i] = r[rows[i]];
    J.row(i) = jlog.row(rows[i]) * to_body;
    dJ.row(i) = rate.row(rows[i]) * to_body + jlog.row(rows[i]) * body_dot;
  }
}

Task::Task(const Eigen::Matrix<double, 3, 2>& basis, const Vec3& normal, ReferencePtr position,
           ReferencePtr force, std::vector<OrientationTarget> orientation)
    : basis_(basis),
      normal_(normal),
      position_(std::move(position)),
      force_(std::move(force)),
      orientation_(std::move(orientation)) {}

void Task::references(double t, ReferenceRows& position, ReferenceRows& force) const {
  position_->evaluate(t, position);
  force_->evaluate(t, force);
}

void Task::errors(double t, const Vec3& p, double f, const Mat3& rotation, Vec& e) const {
  references(t, position_rows_, force_rows_);
  errors(position_rows_, force_rows_, p, f, rotation, e);
}

void Task::errors(const ReferenceRows& position, const ReferenceRows& force, const Vec3& p,
                  double f, const Mat3& rotation, Vec& e) const {
  const int m = size();
  e.resize(m);
  e.head<2>() = tangent(p - position.row(0).transpose());
  if (!orientation_.empty()) orientation_[0].error(rotation, e.data() + 2);
  e[m - 1] = f - force(0, 0);
}

}  // namespace pp
