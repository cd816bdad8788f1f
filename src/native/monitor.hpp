// The envelope monitor: xi of every error at every accepted step and output sample,
// independently of the controller (pp_pin.simulation.monitor).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "task.hpp"

namespace pp {

// A sample outside the envelope (pp_pin.simulation.Violation).
struct Violation {
  double t = 0;        // [s]
  std::string signal;  // the error's name
  double xi = 0, lower = 0, upper = 0;
  bool interpolated = false;  // an output sample between accepted steps
  // "xi_x = ... crossed its upper bound (-0, 1) at t = ... s".
  std::string describe() const;
};

class EnvelopeMonitor {
 public:
  // `parameters`: rows rho0, rho_inf, l, lower and upper limit of xi, scale (EnvelopeSet).
  EnvelopeMonitor(std::shared_ptr<const Task> task, const Mat& parameters,
                  std::vector<std::string> names);
  int size() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }
  const Task& task() const { return *task_; }
  double lower(int i) const { return parameters_(3, i); }
  double upper(int i) const { return parameters_(4, i); }
  // e, rho and xi = e/rho at one sample (tip position p [m], force f [N], orientation).
  void normalized_errors(double t, const Vec3& p, double f, const Mat3& rotation, Vec& e,
                         Vec& rho, Vec& xi) const;
  // The violation at one sample, if xi is outside (nothing is recorded).
  std::optional<Violation> violation(double t, const Vec& xi) const;
  // Record xi at a recorded sample; the violation if it is outside.
  std::optional<Violation> check(double t, const Vec& xi, bool interpolated);

  Vec min_margin, max_xi, min_xi;
  std::optional<Violation> first_violation;

 private:
  std::shared_ptr<const Task> task_;
  Mat parameters_;
  std::vector<std::string> names_;
};

// printf-style formatting for the loops' messages.
std::string format(const char* pattern, ...);

}  // namespace pp
