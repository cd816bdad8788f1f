// The force/position task: the plane's directions, the references, an optional constant
// orientation target, and the errors [e_p; e_o; e_f] (pp_pin.task, pp_pin.orientation).
#pragma once

#include <vector>

#include "references.hpp"
#include "kinematics.hpp"

namespace pp {

// Below this rotation error [rad] Jlog3 and its derivative come from their series (see
// pp_pin.orientation.SMALL_ANGLE).
constexpr double kSmallAngle = 1e-2;

// Jlog3(R), from Pinocchio or, below kSmallAngle, I + [r]/2 + (1/12 + theta^2/720) [r]^2.
Mat3 jlog3_series(const Mat3& rotation, const Vec3& r);
// d/de Jlog3(R Exp(e v)) at e = 0: Pinocchio's Hlog3 or its small-angle limit; `jlog` is
// Jlog3(R).
Mat3 jlog3_derivative(const Mat3& rotation, const Vec3& v, const Vec3& r, const Mat3& jlog);

// The controlled rows of the orientation error e_o = log3(R_d^T R) and of its Jacobian.
struct OrientationTarget {
  Mat3 rotation = Mat3::Identity();  // R_d (world)
  std::vector<int> rows;             // controlled components of log3
  // e_o, J_o and dJ_o at tip orientation R, angular Jacobian J_w and its derivative dJ_w.
  void jacobians(const Mat3& tip_rotation, const Mat3x& jacobian_omega,
                 const Mat3x& jacobian_omega_dot, CRef dq, Vec& error, Mat& J, Mat& dJ) const;
  void error(const Mat3& tip_rotation, double* out) const;
};

class Task {
 public:
  Task(const Eigen::Matrix<double, 3, 2>& basis, const Vec3& normal, ReferencePtr position,
       ReferencePtr force, std::vector<OrientationTarget> orientation);
  int size() const { return 3 + turns(); }
  int turns() const {
    return orientation_.empty() ? 0 : static_cast<int>(orientation_[0].rows.size());
  }
  const Eigen::Matrix<double, 3, 2, Eigen::DontAlign>& basis() const { return basis_; }
  const Vec3& normal() const { return normal_; }
  // E^T v: a vector's components along the plane's tangent axes (the rows of e_p, Eq. (14)).
  template <typename V>
  Eigen::Vector2d tangent(const Eigen::MatrixBase<V>& v) const {
    return {basis_(0, 0) * v[0] + basis_(1, 0) * v[1] + basis_(2, 0) * v[2],
            basis_(0, 1) * v[0] + basis_(1, 1) * v[1] + basis_(2, 1) * v[2]};
  }
  // n^T v: its component along the plane's normal, into the surface (the force row).
  template <typename V>
  double along_normal(const Eigen::MatrixBase<V>& v) const {
    return normal_[0] * v[0] + normal_[1] * v[1] + normal_[2] * v[2];
  }
  const OrientationTarget* orientation() const {
    return orientation_.empty() ? nullptr : &orientation_[0];
  }
  // p_d rows (3 x 3) and f_d rows (3 x 1) at t.
  void references(double t, ReferenceRows& position, ReferenceRows& force) const;
  // [E^T (p - p_d); e_o; f - f_d] at t [m, rad, N].
  void errors(double t, const Vec3& p, double f, const Mat3& rotation, Vec& e) const;
  // The same from evaluated references.
  void errors(const ReferenceRows& position, const ReferenceRows& force, const Vec3& p, double f,
              const Mat3& rotation, Vec& e) const;

 private:
  // not aligned: a Task lives inside a Python object, which does not align it to 16 bytes
  Eigen::Matrix<double, 3, 2, Eigen::DontAlign> basis_;
  Vec3 normal_;
  ReferencePtr position_, force_;
  std::vector<OrientationTarget> orientation_;  // none or one
  mutable ReferenceRows position_rows_, force_rows_;
};

}  // namespace pp
