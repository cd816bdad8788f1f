// The interface through which the loops call a controller: the compiled prescribed-
// performance controller or a Python one (pp_pin.control.Controller).
#pragma once

#include <string>
#include <vector>

#include "kinematics.hpp"

namespace pp {

// How an evaluation ended: `u` is valid only for kOk.
struct ControlVerdict {
  enum Kind { kOk, kOutsideDomain, kSingular, kInadmissible } kind = kOk;
  std::string signal;  // kOutsideDomain: the error's name
  double xi = 0.0;     // kOutsideDomain: its normalised error
  std::string message;
};

class Controller {
 public:
  virtual ~Controller() = default;
  // u [N m] at time t [s] from measured q [rad], dq [rad/s] and normal force f [N].
  virtual ControlVerdict torque(double t, CRef q, CRef dq, double f, Vec& u) = 0;
  // The gain K on dq of the last evaluation [N m s/rad]; false if the controller has none.
  virtual bool velocity_gain(Mat& K) = 0;
  // Names and values of the diagnostics of the last evaluation (the names are known after
  // the first `diagnostics` call).
  virtual const std::vector<std::string>& diagnostic_names() const = 0;
  virtual void diagnostics(std::vector<double>& values) = 0;
};

}  // namespace pp
