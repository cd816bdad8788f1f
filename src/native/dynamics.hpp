// The ground truth's rigid-body dynamics, by Pinocchio (dynamics.cpp): plant side only.
#pragma once

#include <cmath>

#include "kinematics.hpp"

namespace pp {

// A joint's regularised Coulomb friction F_c tanh(dq/v) [N m] at speed dq (the plant's
// joint friction and the drives' model of it).
inline double joint_friction(double coulomb, double velocity, double dq) {
  return coulomb * std::tanh(dq / velocity);
}

// While set, every entry point of the plant (Dynamics and the contact model) throws: the
// runtime proof that the compiled controller calls none (tests/test_model_free.py).
void trap_plant(bool enabled);
void check_plant_trap();

// The ground truth: Pinocchio's ABA, RNEA and CRBA on the full model. Every method takes
// joint coordinates theta (see Configuration in model.hpp).
class Dynamics {
 public:
  explicit Dynamics(const ModelDescription& description);
  Dynamics(const Dynamics& other);  // the same model with its own data
  ~Dynamics();
  int nq() const;
  int nv() const;
  // forwardKinematics(q, dq), the tip placement and its world-aligned velocity; the joint
  // placements stay for the external force of the next aba/rnea call at the same state.
  void tip_motion(CRef q, CRef dq, Vec3& position, Mat3& rotation, Vec3& velocity,
                  Vec3& angular_velocity);
  // aba(q, dq, tau, fext) with the world force F acting at the world point c (when
  // `loaded`) on the tip frame's parent joint: the wrench (F, c x F) about the world origin,
  // expressed in the joint's frame of the last tip_motion call.
  const Vec& aba(CRef q, CRef dq, CRef tau, bool loaded, const Vec3& force, const Vec3& point);
  const Vec& rnea(CRef q, CRef dq, CRef ddq, bool loaded, const Vec3& force,
                  const Vec3& point);
  // crba(q), both triangles [kg m^2].
  const Mat& mass_matrix(CRef q);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What the drives add to the controller's command (pp_pin.actuators.Compensation): the
// generalised gravity g_d(theta) of their own model and, optionally, its joint friction.
class DriveCompensation {
 public:
  DriveCompensation(const ModelDescription& description, const Vec& coulomb, bool gravity,
                    bool friction, double friction_velocity);
  ~DriveCompensation();
  // c(theta, dtheta) [N m].
  const Vec& torque(CRef q, CRef dq);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pp
