// The ground-truth plant, Eq. (9): M q'' + C q' + B q' + F_c tanh(q'/v) + g = u + J_c^T F_c
// (pp_pin.dynamics), in joint coordinates.
#pragma once

#include <memory>

#include "contact.hpp"
#include "dynamics.hpp"

namespace pp {

class Plant {
 public:
  Plant(std::shared_ptr<Dynamics> dynamics, std::shared_ptr<const ContactModel> contact,
        const Vec& joint_damping, const Vec& joint_friction, double friction_velocity);
  // The same plant with its own Pinocchio data (its evaluations do not disturb this one's).
  std::unique_ptr<Plant> clone() const;
  int nv() const { return dynamics_->nv(); }
  bool has_contact() const { return contact_ != nullptr; }
  const ContactModel* contact() const { return contact_.get(); }
  Dynamics& dynamics() { return *dynamics_; }
  // The contact at (q, dq) (zero force without a contact model); the tip's placement of the
  // same state is kept in tip_position/tip_rotation, the joints' for `acceleration`.
  const ContactState& contact_state(CRef q, CRef dq);
  const Vec3& tip_position() const { return position_; }
  const Mat3& tip_rotation() const { return rotation_; }
  // q'' [rad/s^2] under motor torque u [N m], `state` from contact_state at (q, dq).
  const Vec& acceleration(CRef q, CRef dq, CRef u, const ContactState& state);
  // The torque u [N m] that produces ddq at (q, dq), with the contact at (q, dq).
  Vec inverse_dynamics(CRef q, CRef dq, CRef ddq);

 private:
  // B dq + F_c tanh(dq/v) of joint i [N m]: the torque its damping and friction take.
  double loss(long i, double dq) const {
    const double damping = damped_ ? damping_[i] * dq : 0.0;
    return rubbing_ ? damping + joint_friction(friction_[i], friction_velocity_, dq) : damping;
  }
  std::shared_ptr<Dynamics> dynamics_;
  std::shared_ptr<const ContactModel> contact_;
  Vec damping_, friction_;
  double friction_velocity_;
  bool damped_, rubbing_;
  ContactState state_;
  Vec3 position_, velocity_, angular_velocity_;
  Mat3 rotation_;
  Vec tau_;
};

}  // namespace pp
