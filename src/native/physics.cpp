#include "physics.hpp"

#include <cmath>
#include <stdexcept>

namespace pp {

RungeKuttaPhysics::RungeKuttaPhysics(Plant& plant) : plant_(plant), nv_(plant.nv()) {
  for (Vec* v : {&q_, &dq_, &a1_, &a2_, &a3_, &a4_, &dq2_, &dq3_, &dq4_, &qi_})
    *v = Vec::Zero(nv_);
}

void RungeKuttaPhysics::step(Vec& x, const Vec& u, double h, const ContactState& at_x) {
  Plant& plant = plant_;
  q_ = x.head(nv_);
  dq_ = x.tail(nv_);
  a1_ = plant.acceleration(q_, dq_, u, at_x);
  dq2_ = dq_ + 0.5 * h * a1_;
  qi_ = q_ + 0.5 * h * dq_;
  a2_ = plant.acceleration(qi_, dq2_, u, plant.contact_state(qi_, dq2_));
  dq3_ = dq_ + 0.5 * h * a2_;
  qi_ = q_ + 0.5 * h * dq2_;
  a3_ = plant.acceleration(qi_, dq3_, u, plant.contact_state(qi_, dq3_));
  dq4_ = dq_ + h * a3_;
  qi_ = q_ + h * dq3_;
  a4_ = plant.acceleration(qi_, dq4_, u, plant.contact_state(qi_, dq4_));
  x.head(nv_) = q_ + (h / 6.0) * (dq_ + 2.0 * dq2_ + 2.0 * dq3_ + dq4_);
  x.tail(nv_) = dq_ + (h / 6.0) * (a1_ + 2.0 * a2_ + 2.0 * a3_ + a4_);
  evaluations_ += 4;
}

namespace {

template <typename T>
T address_of(std::uintptr_t address, const char* what) {
  if (address == 0) throw std::invalid_argument(std::string("MuJoCo's ") + what + " is missing");
  return reinterpret_cast<T>(address);
}

}  // namespace

MujocoPhysics::MujocoPhysics(const MujocoAddresses& a)
    : a_(a),
      forward_(address_of<Pass>(a.forward, "mj_forward")),
      integrate_(a.integrate ? reinterpret_cast<Pass>(a.integrate) : nullptr),
      forward_skip_(address_of<SkipPass>(a.forward_skip, "mj_forwardSkip")),
      runge_kutta_(a.runge_kutta ? reinterpret_cast<RungeKutta>(a.runge_kutta) : nullptr),
      qpos_(address_of<double*>(a.qpos, "qpos")),
      qvel_(address_of<double*>(a.qvel, "qvel")),
      qfrc_(address_of<double*>(a.qfrc_applied, "qfrc_applied")),
      sensordata_(address_of<double*>(a.sensordata, "sensordata")),
      applied_(Vec::Zero(static_cast<long>(a.dof_index.size()))) {
  address_of<void*>(a.model, "mjModel");
  address_of<void*>(a.data, "mjData");
  if (!integrate_ == !runge_kutta_)
    throw std::invalid_argument("give MuJoCo's integrator: mj_Euler/mj_implicit or mj_RungeKutta");
  if (a.qpos_index.size() != a.dof_index.size() || a.hold.size() != a.dof_index.size() ||
      a.force_index < 0 || !(a.timestep > 0))
    throw std::invalid_argument(
        "MuJoCo's joint map, torque at reset, touch sensor or timestep is missing");
}

void MujocoPhysics::read(Vec& x) const {
  const long nv = applied_.size();
  for (long i = 0; i < nv; ++i) {
    x[i] = qpos_[a_.qpos_index[i]];
    x[nv + i] = qvel_[a_.dof_index[i]];
  }
}

void MujocoPhysics::reset(const Vec& x) {
  const long nv = applied_.size();
  if (x.size() != 2 * nv) throw std::invalid_argument("the state needs 2 nv entries");
  for (long i = 0; i < nv; ++i) {
    qpos_[a_.qpos_index[i]] = x[i];
    qvel_[a_.dof_index[i]] = x[nv + i];
    qfrc_[a_.dof_index[i]] = a_.hold[i];
    applied_[i] = a_.hold[i];
  }
  forward_(reinterpret_cast<const void*>(a_.model), reinterpret_cast<void*>(a_.data));
  ++evaluations_;
}

void MujocoPhysics::step(Vec& x, const Vec& u, double h, const ContactState&) {
  if (std::abs(h - a_.timestep) > 1e-12 * a_.timestep)
    throw std::invalid_argument("the physics step differs from MuJoCo's timestep");
  const void* m = reinterpret_cast<const void*>(a_.model);
  void* d = reinterpret_cast<void*>(a_.data);
  if (u != applied_) {  // the acceleration stage again, at the same state (mjSTAGE_VEL = 2)
    for (long i = 0; i < u.size(); ++i) qfrc_[a_.dof_index[i]] = u[i];
    applied_ = u;
    forward_skip_(m, d, 2, 1);
    ++evaluations_;
  }
  if (runge_kutta_) {
    runge_kutta_(m, d, 4);
    evaluations_ += 3;
  } else {
    integrate_(m, d);
  }
  read(x);
  forward_(m, d);  // the state's contact force, and the next step's start
  ++evaluations_;
}

std::optional<double> MujocoPhysics::normal_force() const { return sensordata_[a_.force_index]; }

}  // namespace pp
