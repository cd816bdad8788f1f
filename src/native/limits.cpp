#include "limits.hpp"

#include <cmath>

namespace pp {

JointLimits::JointLimits(const Vec& lower, const Vec& upper, const Vec& velocity,
                         const Vec& effort, double startup_window)
    : lower_(lower),
      upper_(upper),
      velocity_(velocity),
      effort_(effort),
      startup_window_(startup_window),
      bounded_(lower.array().isFinite().any() || upper.array().isFinite().any()),
      fast_(velocity.array().isFinite().any()) {
  crossings.reserve(3);  // one per kind: the pointers handed out stay valid
}

const LimitCrossing* JointLimits::find(const std::string& kind) const {
  for (const LimitCrossing& c : crossings)
    if (c.kind == kind) return &c;
  return nullptr;
}

const LimitCrossing* JointLimits::cross(const char* kind, double t, int j, double value,
                                        double limit) {
  crossings.push_back({kind, t, j, value, limit});
  return &crossings.back();
}

const LimitCrossing* JointLimits::check_state(double t, CRef q, CRef dq) {
  const LimitCrossing* found = nullptr;
  if (bounded_ && !find("position")) {
    for (int j = 0; j < q.size(); ++j) {
      if (q[j] < lower_[j] || q[j] > upper_[j]) {
        found = cross("position", t, j, q[j], q[j] < lower_[j] ? lower_[j] : upper_[j]);
        break;
      }
    }
  }
  if (fast_ && !find("velocity")) {
    for (int j = 0; j < dq.size(); ++j) {
      if (std::abs(dq[j]) > velocity_[j]) {
        const LimitCrossing* speed = cross("velocity", t, j, dq[j], velocity_[j]);
        found = found ? found : speed;
        break;
      }
    }
  }
  return found;
}

const LimitCrossing* JointLimits::check_torque(double t, CRef u) {
  if (find("effort") || !torque_checked(t)) return nullptr;
  for (int j = 0; j < u.size(); ++j)
    if (above_effort(u[j], j)) return cross("effort", t, j, u[j], effort_[j]);
  return nullptr;
}

std::optional<std::vector<bool>> JointLimits::over_effort(const Vec& times,
                                                          const Mat& torque) const {
  std::vector<bool> over(torque.cols(), false);
  bool sampled = false;
  for (long i = 0; i < times.size(); ++i) {
    if (!torque_checked(times[i]) || !torque.row(i).allFinite()) continue;
    sampled = true;
    for (int j = 0; j < torque.cols(); ++j) over[j] = over[j] || above_effort(torque(i, j), j);
  }
  if (!sampled) return std::nullopt;
  return over;
}

}  // namespace pp
