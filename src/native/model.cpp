#include "model.hpp"

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <stdexcept>

namespace pp {
namespace {

namespace pin = pinocchio;

// The joint types the core builds (the one list: pp_pin.joint_coordinates reads it).
struct JointKind {
  const char* type;
  bool continuous;  // q = (cos theta, sin theta)
  pin::JointModel (*make)(const Vec3& axis);
};

const JointKind kJointKinds[] = {
    {"JointModelRX", false, [](const Vec3&) -> pin::JointModel { return pin::JointModelRX(); }},
    {"JointModelRY", false, [](const Vec3&) -> pin::JointModel { return pin::JointModelRY(); }},
    {"JointModelRZ", false, [](const Vec3&) -> pin::JointModel { return pin::JointModelRZ(); }},
    {"JointModelPX", false, [](const Vec3&) -> pin::JointModel { return pin::JointModelPX(); }},
    {"JointModelPY", false, [](const Vec3&) -> pin::JointModel { return pin::JointModelPY(); }},
    {"JointModelPZ", false, [](const Vec3&) -> pin::JointModel { return pin::JointModelPZ(); }},
    {"JointModelRUBX", true, [](const Vec3&) -> pin::JointModel { return pin::JointModelRUBX(); }},
    {"JointModelRUBY", true, [](const Vec3&) -> pin::JointModel { return pin::JointModelRUBY(); }},
    {"JointModelRUBZ", true, [](const Vec3&) -> pin::JointModel { return pin::JointModelRUBZ(); }},
    {"JointModelRevoluteUnaligned", false,
     [](const Vec3& axis) -> pin::JointModel { return pin::JointModelRevoluteUnaligned(axis); }},
    {"JointModelPrismaticUnaligned", false,
     [](const Vec3& axis) -> pin::JointModel { return pin::JointModelPrismaticUnaligned(axis); }},
    {"JointModelRevoluteUnboundedUnaligned", true,
     [](const Vec3& axis) -> pin::JointModel {
       return pin::JointModelRevoluteUnboundedUnaligned(axis);
     }},
};

pin::JointModel joint_model(const JointDescription& joint) {
  for (const JointKind& kind : kJointKinds)
    if (joint.type == kind.type) return kind.make(joint.axis);
  throw std::invalid_argument("joint '" + joint.name + "' has type " + joint.type +
                              ": pp_pin's compiled core takes revolute, continuous and "
                              "prismatic joints only");
}

std::vector<std::string> kinds(bool continuous_only) {
  std::vector<std::string> types;
  for (const JointKind& kind : kJointKinds)
    if (kind.continuous || !continuous_only) types.push_back(kind.type);
  return types;
}

}  // namespace

const std::vector<std::string>& joint_types() {
  static const std::vector<std::string> types = kinds(false);
  return types;
}

const std::vector<std::string>& continuous_joint_types() {
  static const std::vector<std::string> types = kinds(true);
  return types;
}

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
