// A Pinocchio model as pp_pin's Python side describes it (pp_pin._compiled.describe), and the
// Eigen types every translation unit uses.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace pp {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Mat3x = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using CRef = Eigen::Ref<const Eigen::VectorXd>;

// One joint of a Pinocchio model, as pp_pin's Python side reads it from pin.Model.
struct JointDescription {
  std::string type;  // Pinocchio's shortname(): JointModelRZ, JointModelRevoluteUnaligned, ...
  std::string name;
  int parent = 0;
  Mat3 rotation = Mat3::Identity();  // placement in the parent joint's frame
  Vec3 translation = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();  // of an unaligned joint
  double mass = 0.0;          // the body inertia carried by the joint [kg]
  Vec3 lever = Vec3::Zero();  // its centre of mass in the joint frame [m]
  Mat3 rotational = Mat3::Zero();  // its rotational inertia about the centre of mass [kg m^2]
};

// A fixed-base Pinocchio model and the tip frame, rebuilt exactly in C++ (the same joint
// types, placements and inertias): pp_pin passes the Python-built model (locked joints,
// added tip frame, stripped or perturbed inertias) rather than parsing a URDF again.
struct ModelDescription {
  std::vector<JointDescription> joints;  // without the universe
  Vec armature;                          // [kg m^2], one per velocity coordinate
  Vec3 gravity = Vec3::Zero();           // linear gravity [m/s^2]
  int tip_parent = 0;
  Mat3 tip_rotation = Mat3::Identity();  // the tip frame in its parent joint's frame
  Vec3 tip_translation = Vec3::Zero();
};

// True when the description carries a mass, a rotational inertia, an armature or gravity.
bool has_dynamic_parameters(const ModelDescription& description);

// The Pinocchio joint types (shortnames) the compiled core builds: one coordinate theta each;
// the continuous ones store it as (cos theta, sin theta) in Pinocchio's q (model.cpp).
const std::vector<std::string>& joint_types();
const std::vector<std::string>& continuous_joint_types();

}  // namespace pp
