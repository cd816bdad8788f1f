// The ground truth: Pinocchio's ABA, RNEA and CRBA on the plant's full model.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <atomic>
#include <stdexcept>

#include "model.hpp"
#include "dynamics.hpp"

namespace pp {

namespace pin = pinocchio;

namespace {
std::atomic<bool> plant_trapped{false};
}  // namespace

void trap_plant(bool enabled) { plant_trapped = enabled; }

void check_plant_trap() {
  if (plant_trapped) throw std::logic_error("a plant entry point was called while trapped");
}

struct Dynamics::Impl {
  pin::FrameIndex frame = 0;  // set by build_model: declared (initialised) before the model
  pin::Model model;
  pin::Data data;
  Configuration configuration;
  pin::JointIndex parent = 0;
  std::vector<pin::Force> fext;  // std::allocator: Pinocchio's precompiled aba/rnea take it
  Mat mass;
  explicit Impl(const ModelDescription& description)
      : model(build_model(description, frame)), data(model), configuration(model) {
    parent = model.frames[frame].parentJoint;
    fext.assign(model.njoints, pin::Force::Zero());
    mass = Mat::Zero(model.nv, model.nv);
  }
  // The contact wrench on the parent joint, from the joint placements of the last
  // forwardKinematics (see Dynamics::aba).
  void load(bool loaded, const Vec3& force, const Vec3& point) {
    if (!loaded) {
      fext[parent].setZero();
      return;
    }
    const pin::Force world(force, point.cross(force));
    fext[parent] = data.oMi[parent].actInv(world);
  }
};

Dynamics::Dynamics(const ModelDescription& description)
    : impl_(std::make_unique<Impl>(description)) {}

Dynamics::Dynamics(const Dynamics& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}

Dynamics::~Dynamics() = default;

int Dynamics::nq() const { return impl_->model.nq; }
int Dynamics::nv() const { return impl_->model.nv; }

void Dynamics::tip_motion(CRef q, CRef dq, Vec3& position, Mat3& rotation, Vec3& velocity,
                          Vec3& angular_velocity) {
  check_plant_trap();
  Impl& d = *impl_;
  pin::forwardKinematics(d.model, d.data, d.configuration(d.model, q), dq);
  const pin::SE3& placement = pin::updateFramePlacement(d.model, d.data, d.frame);
  position = placement.translation();
  rotation = placement.rotation();
  const pin::Motion twist =
      pin::getFrameVelocity(d.model, d.data, d.frame, pin::LOCAL_WORLD_ALIGNED);
  velocity = twist.linear();
  angular_velocity = twist.angular();
}

const Vec& Dynamics::aba(CRef q, CRef dq, CRef tau, bool loaded, const Vec3& force,
                         const Vec3& point) {
  check_plant_trap();
  Impl& d = *impl_;
  d.load(loaded, force, point);
  return pin::aba(d.model, d.data, d.configuration(d.model, q), dq, tau, d.fext);
}

const Vec& Dynamics::rnea(CRef q, CRef dq, CRef ddq, bool loaded, const Vec3& force,
                          const Vec3& point) {
  check_plant_trap();
  Impl& d = *impl_;
  d.load(loaded, force, point);
  return pin::rnea(d.model, d.data, d.configuration(d.model, q), dq, ddq, d.fext);
}

const Mat& Dynamics::mass_matrix(CRef q) {
  check_plant_trap();
  Impl& d = *impl_;
  pin::crba(d.model, d.data, d.configuration(d.model, q));
  d.mass = d.data.M;
  d.mass.triangularView<Eigen::StrictlyLower>() =
      d.mass.transpose().triangularView<Eigen::StrictlyLower>();
  return d.mass;
}

struct DriveCompensation::Impl {
  pin::FrameIndex frame = 0;
  pin::Model model;
  pin::Data data;
  Configuration configuration;
  Vec coulomb, tau;
  bool gravity, friction;
  double velocity;
  Impl(const ModelDescription& description, const Vec& coulomb, bool gravity, bool friction,
       double velocity)
      : model(build_model(description, frame)),
        data(model),
        configuration(model),
        coulomb(coulomb),
        tau(Vec::Zero(model.nv)),
        gravity(gravity),
        friction(friction),
        velocity(velocity) {
    if (coulomb.size() != model.nv)
      throw std::invalid_argument("the drives' friction needs one entry per joint");
  }
};

DriveCompensation::DriveCompensation(const ModelDescription& description, const Vec& coulomb,
                                     bool gravity, bool friction, double friction_velocity)
    : impl_(std::make_unique<Impl>(description, coulomb, gravity, friction, friction_velocity)) {}

DriveCompensation::~DriveCompensation() = default;

const Vec& DriveCompensation::torque(CRef q, CRef dq) {
  check_plant_trap();
  Impl& d = *impl_;
  if (d.gravity) {
    d.tau = pin::computeGeneralizedGravity(d.model, d.data, d.configuration(d.model, q));
  } else {
    d.tau.setZero();
  }
  if (d.friction)
    for (long i = 0; i < d.tau.size(); ++i)
      d.tau[i] = d.tau[i] + joint_friction(d.coulomb[i], d.velocity, dq[i]);
  return d.tau;
}

}  // namespace pp
