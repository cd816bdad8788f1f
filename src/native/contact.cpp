#include "contact.hpp"

#include <cmath>

#include "dynamics.hpp"

namespace pp {

double PowerLaw::force(double chi, double) const {
  return chi > 0 ? k_ * std::pow(chi, n_) : 0.0;
}

double PowerLaw::stiffness(double chi, double) const {
  return chi > 0 ? k_ * n_ * std::pow(chi, n_ - 1) : 0.0;
}

double HuntCrossley::force(double chi, double chi_dot) const {
  if (!active(chi, chi_dot)) return 0.0;
  return PowerLaw::force(chi, 0.0) * (1.0 + d_ * chi_dot);
}

double HuntCrossley::stiffness(double chi, double chi_dot) const {
  if (!active(chi, chi_dot)) return 0.0;
  return PowerLaw::stiffness(chi, 0.0) * (1.0 + d_ * chi_dot);
}

double HuntCrossley::damping(double chi, double chi_dot) const {
  if (!active(chi, chi_dot)) return 0.0;
  return PowerLaw::force(chi, 0.0) * d_;
}

Vec3 CoulombFriction::force(double normal_force, const Vec3& slip) const {
  const double speed = std::sqrt(slip[0] * slip[0] + slip[1] * slip[1] + slip[2] * slip[2]);
  // tanh(s/vs)/s -> 1/vs as s -> 0: no division by zero at rest
  const double factor = speed > 1e-9 * vs_ ? std::tanh(speed / vs_) / speed : 1.0 / vs_;
  return (-mu_ * normal_force * factor) * slip;
}

Vec3 ViscousFriction::force(double, const Vec3& slip) const { return -b_ * slip; }

ContactModel::ContactModel(const Vec3& point, const Vec3& normal, double tip_radius,
                           std::shared_ptr<const NormalForceLaw> normal_law,
                           std::shared_ptr<const FrictionLaw> friction)
    : point_(point),
      normal_(normal),
      radius_(tip_radius),
      normal_law_(std::move(normal_law)),
      friction_(std::move(friction)) {}

double ContactModel::penetration(const Vec3& p) const {
  return normal_[0] * (p[0] - point_[0]) + normal_[1] * (p[1] - point_[1]) +
         normal_[2] * (p[2] - point_[2]) + radius_;
}

ContactState ContactModel::evaluate(const Vec3& p, const Vec3& v, const Vec3& w) const {
  check_plant_trap();
  const double nx = normal_[0], ny = normal_[1], nz = normal_[2];
  ContactState s;
  s.penetration = penetration(p);
  s.penetration_rate = nx * v[0] + ny * v[1] + nz * v[2];
  const double f = s.normal_force = normal_law_->force(s.penetration, s.penetration_rate);
  const double arm = radius_ - s.penetration;
  const double lx = arm * nx, ly = arm * ny, lz = arm * nz;  // contact point - tip origin
  double fx = -f * nx, fy = -f * ny, fz = -f * nz;
  if (f > 0 && friction_) {
    const double cx = v[0] + w[1] * lz - w[2] * ly, cy = v[1] + w[2] * lx - w[0] * lz,
                 cz = v[2] + w[0] * ly - w[1] * lx;
    const double normal_speed = nx * cx + ny * cy + nz * cz;
    const Vec3 slip(cx - normal_speed * nx, cy - normal_speed * ny, cz - normal_speed * nz);
    const Vec3 t = friction_->force(f, slip);
    fx += t[0];
    fy += t[1];
    fz += t[2];
  }
  s.force = Vec3(fx, fy, fz);
  s.point = Vec3(p[0] + lx, p[1] + ly, p[2] + lz);
  return s;
}

}  // namespace pp
