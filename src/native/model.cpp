#include "model.hpp"

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <stdexcept>

namespace pp {
namespace {

namespace pin = pinocchio;

pin::JointModel joint_model(const JointDescription& joint) {
  const std::string& type = joint.type;
  if (type == "JointModelRX") return pin::JointModelRX();
  if (type == "JointModelRY") return pin::JointModelRY();
  if (type == "JointModelRZ") return pin::JointModelRZ();
  if (type == "JointModelPX") return pin::JointModelPX();
  if (type == "JointModelPY") return pin::JointModelPY();
  if (type == "JointModelPZ") return pin::JointModelPZ();
  if (type == "JointModelRUBX") return pin::JointModelRUBX();
  if (type == "JointModelRUBY") return pin::JointModelRUBY();
  if (type == "JointModelRUBZ") return pin::JointModelRUBZ();
  if (type == "JointModelRevoluteUnaligned") return pin::JointModelRevoluteUnaligned(joint.axis);
  if (type == "JointModelPrismaticUnaligned")
    return pin::JointModelPrismaticUnaligned(joint.axis);
  if (type == "JointModelRevoluteUnboundedUnaligned")
    return pin::JointModelRevoluteUnboundedUnaligned(joint.axis);
  throw std::invalid_argument("joint '" + joint.name + "' has type " + type +
                              ": pp_pin's compiled core takes revolute, continuous and "
                              "prismatic joints only");
}

}  // namespace

bool has_dynamic_parameters(const ModelDescription& description) {
  for (const JointDescription& joint : description.joints) {
    if (joint.mass != 0.0 || !joint.rotational.isZero(0.0)) return true;
  }
  return !description.armature.isZero(0.0) || !description.gravity.isZero(0.0);
}

pin::Model build_model(const ModelDescription& description, pin::FrameIndex& tip_frame) {
  pin::Model model;
  for (const JointDescription& joint : description.joints) {
    if (joint.parent < 0 || joint.parent >= model.njoints)
      throw std::invalid_argument("joint '" + joint.name + "' has no parent joint");
    const pin::SE3 placement(joint.rotation, joint.translation);
    const pin::JointIndex id = model.addJoint(static_cast<pin::JointIndex>(joint.parent),
                                              joint_model(joint), placement, joint.name);
    model.inertias[id] = pin::Inertia(joint.mass, joint.lever, joint.rotational);
  }
  if (description.armature.size() != model.nv)
    throw std::invalid_argument("the armature needs one entry per velocity coordinate");
  model.armature = description.armature;
  model.gravity = pin::Motion(description.gravity, Vec3::Zero());
  if (description.tip_parent < 0 || description.tip_parent >= model.njoints)
    throw std::invalid_argument("the tip frame has no parent joint");
  const auto parent = static_cast<pin::JointIndex>(description.tip_parent);
  pin::Frame tip("pp_pin_native_tip", parent, pin::SE3(description.tip_rotation,
                 description.tip_translation), pin::OP_FRAME);
  tip_frame = model.addFrame(tip, false);
  return model;
}

Configuration::Configuration(const pin::Model& model) : identity_(model.nq == model.nv) {
  if (identity_) return;
  neutral_ = Vec::Zero(model.nq);
  pin::neutral(model, neutral_);
  theta_ = Vec::Zero(model.nv);
  q_ = Vec::Zero(model.nq);
}

CRef Configuration::operator()(const pin::Model& model, CRef theta) {
  if (identity_) return theta;
  theta_ = theta;
  pin::integrate(model, neutral_, theta_, q_);
  return q_;
}

}  // namespace pp
