// The arm's model and its kinematics, by Pinocchio, behind an interface that includes no
// Pinocchio header: the heavy templates are compiled once, in model.cpp, kinematics.cpp and
// dynamics.cpp (which call Pinocchio's precompiled instantiations only), and every other
// translation unit sees plain Eigen types. The controller's sources include this header and
// no other of the arm (tests/test_model_free.py checks it); the plant's is dynamics.hpp.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "description.hpp"

namespace pp {

// The tip frame's kinematics at one (q, dq), world-aligned (Pinocchio's LOCAL_WORLD_ALIGNED).
struct TipKinematics {
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Mat6x jacobian;      // J = [J_v; J_w]
  Mat6x jacobian_dot;  // dJ/dt along dq
};

// Forward kinematics, Jacobian and its time variation of the tip frame, nothing else. It is
// built from a description without dynamic parameters (the constructor refuses any other):
// this is the controller's whole view of the arm.
class Kinematics {
 public:
  explicit Kinematics(const ModelDescription& description);
  ~Kinematics();
  int nq() const;
  int nv() const;
  // Every method takes joint coordinates theta (see Configuration in model.hpp).
  // Pinocchio's computeJointJacobiansTimeVariation, updateFramePlacement, getFrameJacobian
  // and getFrameJacobianTimeVariation (LOCAL_WORLD_ALIGNED).
  const TipKinematics& evaluate(CRef q, CRef dq);
  Vec3 tip_position(CRef q);
  // The classical tip acceleration at ddq = 0 [m/s^2, rad/s^2], world-aligned.
  Eigen::Matrix<double, 6, 1> bias_acceleration(CRef q, CRef dq);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Pinocchio's log3, Jlog3 and Hlog3 (SO(3) logarithm and its derivatives).
Vec3 log3(const Mat3& rotation);
Mat3 jlog3(const Mat3& rotation);
Mat3 hlog3(const Mat3& rotation, const Vec3& v);

}  // namespace pp
