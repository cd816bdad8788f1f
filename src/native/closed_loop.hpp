// The continuous-time closed loop's right-hand side and its Jacobian (pp_pin.simulation.
// Simulator.rhs; Radau IIA integrates them in continuous_loop.cpp).
#pragma once

#include <optional>

#include "controller.hpp"
#include "loop.hpp"
#include "plant.hpp"

namespace pp {

// The closed-loop right-hand side [dq; q''] under the motor torque u + c(q, dq) (the
// controller's command and the drives' compensation, if any) and its Jacobian (scipy's
// num_jac, with the columns that leave the domain of T recomputed with the opposite
// perturbation).
class ClosedLoop {
 public:
  ClosedLoop(Plant& plant, Controller& controller, DriveCompensation* compensation, double atol);
  // NaN where the controller rejects the state (an inadmissible trial of the solver).
  void rhs(double t, const Vec& x, Vec& out);
  Mat jacobian(double t, const Vec& x);
  long n_rhs = 0, n_rejected = 0;

 private:
  Plant& plant_;
  Controller& controller_;
  DriveCompensation* compensation_;
  double atol_;
  Vec u_, factor_;
  std::optional<double> last_t_;
  Vec last_x_, last_f_;
  std::optional<Mat> last_jacobian_;
};

}  // namespace pp
