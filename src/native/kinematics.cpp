// The controller's view of the arm: forward kinematics, the tip Jacobian and its time
// variation, from a model without dynamic parameters. Only kinematics headers: no
// dynamics algorithm is reachable from here (tests/test_model_free.py checks it).
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>
#include <stdexcept>

#include "model.hpp"
#include "kinematics.hpp"

namespace pp {

namespace pin = pinocchio;

struct Kinematics::Impl {
  pin::FrameIndex frame = 0;  // set by build_model: declared (initialised) before the model
  pin::Model model;
  pin::Data data;
  Configuration configuration;
  TipKinematics tip;
  explicit Impl(const ModelDescription& description)
      : model(build_model(description, frame)), data(model), configuration(model) {
    tip.jacobian = Mat6x::Zero(6, model.nv);
    tip.jacobian_dot = Mat6x::Zero(6, model.nv);
  }
};

Kinematics::Kinematics(const ModelDescription& description) {
  if (has_dynamic_parameters(description))
    throw std::invalid_argument(
        "a Kinematics is built from a model without dynamic parameters (KinematicModel's "
        "stripped copy)");
  impl_ = std::make_unique<Impl>(description);
}

Kinematics::~Kinematics() = default;

int Kinematics::nq() const { return impl_->model.nq; }
int Kinematics::nv() const { return impl_->model.nv; }

const TipKinematics& Kinematics::evaluate(CRef q, CRef dq) {
  Impl& k = *impl_;
  pin::computeJointJacobiansTimeVariation(k.model, k.data, k.configuration(k.model, q), dq);
  const pin::SE3& placement = pin::updateFramePlacement(k.model, k.data, k.frame);
  k.tip.position = placement.translation();
  k.tip.rotation = placement.rotation();
  k.tip.jacobian.setZero();
  k.tip.jacobian_dot.setZero();
  pin::getFrameJacobian(k.model, k.data, k.frame, pin::LOCAL_WORLD_ALIGNED, k.tip.jacobian);
  pin::getFrameJacobianTimeVariation(k.model, k.data, k.frame, pin::LOCAL_WORLD_ALIGNED,
                                     k.tip.jacobian_dot);
  return k.tip;
}

Vec3 Kinematics::tip_position(CRef q) {
  Impl& k = *impl_;
  pin::forwardKinematics(k.model, k.data, k.configuration(k.model, q));
  return pin::updateFramePlacement(k.model, k.data, k.frame).translation();
}

Eigen::Matrix<double, 6, 1> Kinematics::bias_acceleration(CRef q, CRef dq) {
  Impl& k = *impl_;
  const Vec zero = Vec::Zero(k.model.nv);
  pin::forwardKinematics(k.model, k.data, k.configuration(k.model, q), dq, CRef(zero));
  return pin::getFrameClassicalAcceleration(k.model, k.data, k.frame, pin::LOCAL_WORLD_ALIGNED)
      .toVector();
}

Vec3 log3(const Mat3& rotation) { return pin::log3(rotation); }

Mat3 jlog3(const Mat3& rotation) {
  Mat3 out;
  pin::Jlog3(rotation, out);
  return out;
}

Mat3 hlog3(const Mat3& rotation, const Vec3& v) {
  Mat3 out;
  pin::Hlog3(rotation, v, out);
  return out;
}

}  // namespace pp
