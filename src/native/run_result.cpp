#include "run_result.hpp"

#include <algorithm>
#include <stdexcept>

namespace pp {
namespace {

// Rows of a list of vectors of one width.
Mat stacked(const std::vector<Vec>& rows, long width) {
  Mat out(static_cast<long>(rows.size()), width);
  for (size_t i = 0; i < rows.size(); ++i) out.row(static_cast<long>(i)) = rows[i].transpose();
  return out;
}

}  // namespace

std::vector<std::string> RunResult::series_names() const {
  std::vector<std::string> names;
  for (const auto& [name, s] : rows) names.push_back(name);
  for (const auto& [name, s] : steps) names.push_back(name);
  return names;
}

Rows RunResult::series(const std::string& name) const {
  auto found = steps.find(name);
  if (found == steps.end()) found = rows.find(name);
  if (found == rows.end()) throw std::invalid_argument("no recorded series '" + name + "'");
  const Series& s = found->second;
  const long n = s.width ? static_cast<long>(s.data.size()) / s.width : 0;
  Rows out(n, s.width);
  if (n) std::copy(s.data.begin(), s.data.end(), out.data());
  return out;
}

RunResult collect(RunSummary summary, Recorder& recorder, const EnvelopeMonitor* monitor) {
  RunResult out;
  out.summary = std::move(summary);
  out.rows = std::move(recorder.rows);
  out.steps = std::move(recorder.steps);
  out.warnings = recorder.warnings;
  out.min_force = recorder.min_force;
  out.contact_lost_at = recorder.contact_lost_at;
  out.last_step_time = recorder.last_step_time;
  if (monitor) {
    out.first_violation = monitor->first_violation;
    out.min_margin = monitor->min_margin;
    out.max_xi = monitor->max_xi;
    out.min_xi = monitor->min_xi;
  }
  if (recorder.torque) {
    const StepTorque& torque = *recorder.torque;
    const long nv = static_cast<long>(out.rows.at("q").width);
    const bool known = torque.t.size() >= 2;
    out.torque_t = known ? Vec(Eigen::Map<const Vec>(torque.t.data(), torque.t.size())) : Vec(0);
    out.torque_u = known ? stacked(torque.u, nv) : Mat(0, nv);
    out.torque_drive = known ? stacked(torque.drive, nv) : Mat(0, nv);
  }
  return out;
}

}  // namespace pp
