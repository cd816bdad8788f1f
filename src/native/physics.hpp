// How a sampled run advances its plant: one physics step under a held motor torque. The loop
// (sampled_loop.cpp) owns everything else (sensors, drives, limits, the verdict); a Physics
// owns only the integration and, for an engine with a contact law of its own, the normal force.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "plant.hpp"

namespace pp {

class Physics {
 public:
  virtual ~Physics() = default;
  // Put the plant at x = [θ; θ̇] (t = 0), before the first held torque.
  virtual void reset(const Vec& x) = 0;
  // Advance x by one step of h [s] under the motor torque u [N m]; `at_x` is the contact of
  // pp_pin's law at x, as the recorder last measured it.
  virtual void step(Vec& x, const Vec& u, double h, const ContactState& at_x) = 0;
  // The contact of pp_pin's law at x (what `step` takes as `at_x`; none by default).
  virtual ContactState contact_at(const Vec&) { return ContactState(); }
  // The model evaluations made so far (a run's n_rhs).
  virtual long evaluations() const = 0;
  // The normal force [N] at the state of the last step or reset when the engine has its own
  // contact law; nullopt: pp_pin's law at that state is the force.
  virtual std::optional<double> normal_force() const { return std::nullopt; }
};

// Fixed-step RK4 of pp_pin's plant (Pinocchio's ABA and pp_pin's contact law).
class RungeKuttaPhysics : public Physics {
 public:
  explicit RungeKuttaPhysics(Plant& plant);
  void reset(const Vec&) override {}
  void step(Vec& x, const Vec& u, double h, const ContactState& at_x) override;
  ContactState contact_at(const Vec& x) override {
    return plant_.contact_state(x.head(nv_), x.tail(nv_));
  }
  long evaluations() const override { return evaluations_; }

 private:
  Plant& plant_;
  int nv_;
  long evaluations_ = 0;
  Vec q_, dq_, a1_, a2_, a3_, a4_, dq2_, dq3_, dq4_, qi_;
};

// MuJoCo's model and data, and the functions of the libmujoco that made them, as addresses
// handed over by MuJoCo's Python bindings (pp_pin.mujoco_plant). Nothing of MuJoCo's structs
// is read here: only the arrays below (views into mjData's buffer, fixed for its life) and
// the functions' C signatures, which MuJoCo keeps across its 3.x releases.
struct MujocoAddresses {
  std::uintptr_t model = 0, data = 0;
  std::uintptr_t forward = 0;       // mj_forward(const mjModel*, mjData*)
  std::uintptr_t forward_skip = 0;  // mj_forwardSkip(const mjModel*, mjData*, int, int)
  std::uintptr_t integrate = 0;     // mj_Euler or mj_implicit(const mjModel*, mjData*)
  std::uintptr_t runge_kutta = 0;   // or mj_RungeKutta(const mjModel*, mjData*, int N)
  std::uintptr_t qpos = 0, qvel = 0, qfrc_applied = 0, sensordata = 0;  // double arrays
  std::vector<int> qpos_index, dof_index;  // θ_i's entry in qpos, θ̇_i's in qvel
  int force_index = -1;  // the touch sensor's entry in sensordata (the normal force)
  // the torque [N m] applied at reset, before the loop's first held torque (pp_pin's joint
  // order): a constraint force depends on the forces applied, not on the state alone
  std::vector<double> hold;
  double timestep = 0;   // mjModel.opt.timestep [s]: the loop's physics step
};

// MuJoCo's integrator and contact: per step the torque goes to qfrc_applied, the integrator
// advances mjData from its last forward pass (redone, acceleration stage only, when the
// torque changed), and a forward pass at the new state gives the touch sensor's force.
class MujocoPhysics : public Physics {
 public:
  explicit MujocoPhysics(const MujocoAddresses& addresses);
  void reset(const Vec& x) override;
  void step(Vec& x, const Vec& u, double h, const ContactState& at_x) override;
  long evaluations() const override { return evaluations_; }
  std::optional<double> normal_force() const override;

 private:
  void read(Vec& x) const;
  using Pass = void (*)(const void*, void*);
  using SkipPass = void (*)(const void*, void*, int, int);
  using RungeKutta = void (*)(const void*, void*, int);
  MujocoAddresses a_;
  Pass forward_, integrate_;
  SkipPass forward_skip_;
  RungeKutta runge_kutta_;
  double *qpos_, *qvel_, *qfrc_, *sensordata_;
  Vec applied_;  // the torque of the last forward pass [N m]
  long evaluations_ = 0;
};

}  // namespace pp
