#include "plant.hpp"

#include <stdexcept>

namespace pp {

Plant::Plant(std::shared_ptr<Dynamics> dynamics, std::shared_ptr<const ContactModel> contact,
             const Vec& joint_damping, const Vec& joint_friction, double friction_velocity)
    : dynamics_(std::move(dynamics)),
      contact_(std::move(contact)),
      damping_(joint_damping),
      friction_(joint_friction),
      friction_velocity_(friction_velocity),
      damped_(!joint_damping.isZero(0.0)),
      rubbing_(!joint_friction.isZero(0.0)),
      tau_(Vec::Zero(joint_damping.size())) {
  if (damping_.size() != dynamics_->nv() || friction_.size() != dynamics_->nv())
    throw std::invalid_argument("joint damping and friction need one entry per joint");
}

std::unique_ptr<Plant> Plant::clone() const {
  return std::make_unique<Plant>(std::make_shared<Dynamics>(*dynamics_), contact_, damping_,
                                 friction_, friction_velocity_);
}

const ContactState& Plant::contact_state(CRef q, CRef dq) {
  dynamics_->tip_motion(q, dq, position_, rotation_, velocity_, angular_velocity_);
  if (contact_) {
    state_ = contact_->evaluate(position_, velocity_, angular_velocity_);
  } else {
    state_ = ContactState();
  }
  return state_;
}

const Vec& Plant::acceleration(CRef q, CRef dq, CRef u, const ContactState& state) {
  const bool loaded = state.normal_force > 0;  // zero without a contact model
  if (damped_ || rubbing_) {
    for (long i = 0; i < tau_.size(); ++i) tau_[i] = u[i] - loss(i, dq[i]);
    return dynamics_->aba(q, dq, tau_, loaded, state.force, state.point);
  }
  return dynamics_->aba(q, dq, u, loaded, state.force, state.point);
}

Vec Plant::inverse_dynamics(CRef q, CRef dq, CRef ddq) {
  const ContactState& state = contact_state(q, dq);
  const bool loaded = state.normal_force > 0;
  Vec u = dynamics_->rnea(q, dq, ddq, loaded, state.force, state.point);
  for (long i = 0; i < u.size(); ++i) u[i] = u[i] + loss(i, dq[i]);
  return u;
}

}  // namespace pp
