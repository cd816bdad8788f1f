// The motor torque at the accepted steps of a continuous-time run: the inverse dynamics of
// the recorded motion (pp_pin.simulation.Simulator's consistent torque).
#pragma once

#include <memory>
#include <vector>

#include "plant.hpp"

namespace pp {

// q'' is the second-order difference quotient of q' over the steps at least `spacing` apart,
// the first and the last step kept (the numbers of numpy.gradient(dq, t, edge_order=2); a
// quotient over shorter steps would amplify the solver's tolerance). It is computed as the
// steps come in, so a step's torque is known once the next kept step is, and the verdict
// can stop a run there.
class StepTorque {
 public:
  // `compensation` (or nullptr): the drives' part of the motor torque, recorded with it.
  StepTorque(const Plant& plant, DriveCompensation* compensation, double spacing);
  // Add an accepted step; `known` receives the indices whose torque became known.
  void push(double t, CRef q, CRef dq, std::vector<long>& known);
  // The last step joins (replacing a kept one closer than the spacing); its indices.
  void finish(std::vector<long>& known);
  std::vector<double> t;
  std::vector<Vec> q, dq, u, drive;

 private:
  void append(double t, CRef q, CRef dq);
  void solve(long first, long end, std::vector<long>& known);
  Vec acceleration(long i) const;
  std::unique_ptr<Plant> plant_;  // a copy with its own data
  DriveCompensation* compensation_;
  double spacing_;
  bool pending_ = false;
  double pending_t_ = 0;
  Vec pending_q_, pending_dq_;
};

}  // namespace pp
