// A run's joint limits and their first crossings (pp_pin.simulation.verdict.JointLimits):
// positions and speeds at every accepted step or physics step, the motor torque after the
// start-up window.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <cmath>

#include "description.hpp"

namespace pp {

struct LimitCrossing {
  std::string kind;  // "position", "velocity" or "effort"
  double t;          // [s]
  int joint;         // its index in theta
  double value;      // position [rad or m], speed [rad/s or m/s] or torque [N m] then
  double limit;      // the lower or upper position limit; the speed or torque limit
};

// The status of a run that a crossing of this kind ends (pp_pin.simulation.verdict).
inline const char* status_of(const std::string& kind) {
  if (kind == "position") return "joint_limit_exceeded";
  if (kind == "velocity") return "velocity_limit_exceeded";
  return "effort_exceeded";
}

class JointLimits {
 public:
  // velocity: inf where there is none; effort: inf where there is none.
  JointLimits(const Vec& lower, const Vec& upper, const Vec& velocity, const Vec& effort,
              double startup_window);
  // Positions [rad] and speeds [rad/s]; a new first crossing (the position's if both), or
  // nullptr.
  const LimitCrossing* check_state(double t, CRef q, CRef dq);
  // A motor torque [N m] from the start-up window on; a new first crossing, or nullptr.
  const LimitCrossing* check_torque(double t, CRef u);
  // Per joint: whether |u| [N m] exceeded its effort limit at a time [s] from the start-up
  // window on (one row of `torque` per time, rows with a NaN skipped); none without a sample.
  std::optional<std::vector<bool>> over_effort(const Vec& times, const Mat& torque) const;
  void clear() { crossings.clear(); }
  const LimitCrossing* find(const std::string& kind) const;
  std::vector<LimitCrossing> crossings;  // the first of each kind, in the order found (<= 3)

 private:
  const LimitCrossing* cross(const char* kind, double t, int j, double value, double limit);
  // The effort test: the torque is checked from the start-up window on.
  bool torque_checked(double t) const { return t >= startup_window_; }
  bool above_effort(double u, int j) const { return std::abs(u) > effort_[j]; }
  Vec lower_, upper_, velocity_, effort_;
  double startup_window_;
  bool bounded_, fast_;
};

}  // namespace pp
