#include "step_torque.hpp"

namespace pp {

StepTorque::StepTorque(const Plant& plant, DriveCompensation* compensation, double spacing)
    : plant_(plant.clone()), compensation_(compensation), spacing_(spacing) {}

void StepTorque::append(double time, CRef position, CRef velocity) {
  t.push_back(time);
  q.emplace_back(position);
  dq.emplace_back(velocity);
  u.emplace_back();
  drive.emplace_back();
}

void StepTorque::push(double time, CRef position, CRef velocity, std::vector<long>& known) {
  known.clear();
  if (!t.empty() && time - t.back() < spacing_) {
    pending_ = true;
    pending_t_ = time;
    pending_q_ = position;
    pending_dq_ = velocity;
    return;
  }
  pending_ = false;
  append(time, position, velocity);
  const long n = static_cast<long>(t.size());
  if (n < 3) return;
  if (n == 3) {
    solve(0, 2, known);
  } else {
    solve(n - 2, n - 1, known);
  }
}

void StepTorque::finish(std::vector<long>& known) {
  known.clear();
  if (pending_) {
    if (t.size() >= 2) {
      t.pop_back();
      q.pop_back();
      dq.pop_back();
      u.pop_back();
      drive.pop_back();
    }
    append(pending_t_, pending_q_, pending_dq_);
    pending_ = false;
  }
  const long n = static_cast<long>(t.size());
  if (n >= 2) solve(n <= 3 ? 0 : n - 2, n, known);
}

void StepTorque::solve(long first, long end, std::vector<long>& known) {
  for (long i = first; i < end; ++i) {
    u[i] = plant_->inverse_dynamics(q[i], dq[i], acceleration(i));
    drive[i] = compensation_ ? compensation_->torque(q[i], dq[i]) : Vec(Vec::Zero(q[i].size()));
    known.push_back(i);
  }
}

Vec StepTorque::acceleration(long i) const {
  // numpy.gradient's formulas (edge_order 2; 1 for two points), term by term
  const long n = static_cast<long>(t.size());
  const std::vector<Vec>& v = dq;
  if (n == 2) return (v[1] - v[0]) / (t[1] - t[0]);
  if (i == 0) {
    const double dx1 = t[1] - t[0], dx2 = t[2] - t[1];
    const double a = -(2.0 * dx1 + dx2) / (dx1 * (dx1 + dx2));
    const double b = (dx1 + dx2) / (dx1 * dx2);
    const double c = -dx1 / (dx2 * (dx1 + dx2));
    return a * v[0] + b * v[1] + c * v[2];
  }
  if (i == n - 1) {
    const double dx1 = t[n - 2] - t[n - 3], dx2 = t[n - 1] - t[n - 2];
    const double a = dx2 / (dx1 * (dx1 + dx2));
    const double b = -(dx2 + dx1) / (dx1 * dx2);
    const double c = (2.0 * dx2 + dx1) / (dx2 * (dx1 + dx2));
    return a * v[n - 3] + b * v[n - 2] + c * v[n - 1];
  }
  const double dx1 = t[i] - t[i - 1], dx2 = t[i + 1] - t[i];
  const double a = -dx2 / (dx1 * (dx1 + dx2));
  const double b = (dx2 - dx1) / (dx1 * dx2);
  const double c = dx1 / (dx2 * (dx1 + dx2));
  return a * v[i - 1] + b * v[i] + c * v[i + 1];
}

}  // namespace pp
