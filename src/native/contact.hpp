// The contact of the spherical fingertip with the plane (pp_pin.contact): the normal force
// laws, the friction laws and the contact wrench. Plant side only.
#pragma once

#include <memory>

#include "kinematics.hpp"

namespace pp {

// f(chi, chi_dot) [N] >= 0, 0 without contact, and its partial derivatives.
class NormalForceLaw {
 public:
  virtual ~NormalForceLaw() = default;
  virtual double force(double chi, double chi_dot) const = 0;
  virtual double stiffness(double chi, double chi_dot) const = 0;  // df/dchi [N/m]
  virtual double damping(double chi, double chi_dot) const = 0;    // df/dchi_dot [N s/m]
};

// f = k chi^n for chi > 0.
class PowerLaw : public NormalForceLaw {
 public:
  PowerLaw(double stiffness, double exponent) : k_(stiffness), n_(exponent) {}
  double force(double chi, double chi_dot) const override;
  double stiffness(double chi, double chi_dot) const override;
  double damping(double, double) const override { return 0.0; }

 protected:
  double k_, n_;
};

// f = k chi^n (1 + d chi_dot) while chi > 0 and 1 + d chi_dot > 0 (`active`), else 0.
class HuntCrossley : public PowerLaw {
 public:
  HuntCrossley(double stiffness, double exponent, double damping)
      : PowerLaw(stiffness, exponent), d_(damping) {}
  bool active(double chi, double chi_dot) const { return chi > 0 && 1.0 + d_ * chi_dot > 0; }
  double force(double chi, double chi_dot) const override;
  double stiffness(double chi, double chi_dot) const override;
  double damping(double chi, double chi_dot) const override;

 private:
  double d_;
};

// The tangential force [N] on the robot from the normal force and the slip velocity.
class FrictionLaw {
 public:
  virtual ~FrictionLaw() = default;
  virtual Vec3 force(double normal_force, const Vec3& slip) const = 0;
};

class CoulombFriction : public FrictionLaw {
 public:
  CoulombFriction(double mu, double slip_velocity) : mu_(mu), vs_(slip_velocity) {}
  Vec3 force(double normal_force, const Vec3& slip) const override;

 private:
  double mu_, vs_;
};

class ViscousFriction : public FrictionLaw {
 public:
  explicit ViscousFriction(double coefficient) : b_(coefficient) {}
  Vec3 force(double normal_force, const Vec3& slip) const override;

 private:
  double b_;
};

struct ContactState {
  double penetration = 0;       // chi [m]
  double penetration_rate = 0;  // dchi/dt [m/s]
  double normal_force = 0;      // f [N]
  Vec3 force = Vec3::Zero();    // -n f + F_t on the robot [N] (world)
  Vec3 point = Vec3::Zero();    // the contact point [m]
};

class ContactModel {
 public:
  ContactModel(const Vec3& point, const Vec3& normal, double tip_radius,
               std::shared_ptr<const NormalForceLaw> normal_law,
               std::shared_ptr<const FrictionLaw> friction);
  double tip_radius() const { return radius_; }
  // The penetration chi = n^T (p - p_s) + r [m] of the tip at p [m]; contact iff chi > 0.
  double penetration(const Vec3& p) const;
  // The contact at tip position [m], velocity [m/s] and angular velocity [rad/s].
  ContactState evaluate(const Vec3& p, const Vec3& v, const Vec3& w) const;

 private:
  Vec3 point_, normal_;
  double radius_;
  std::shared_ptr<const NormalForceLaw> normal_law_;
  std::shared_ptr<const FrictionLaw> friction_;  // may be null
};

}  // namespace pp
