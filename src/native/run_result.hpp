// What a run hands back (pp_pin.simulation's RunRecord turns it into a SimulationResult): how
// it ended, what it recorded, its warnings, and the monitor's and the motor torque's summary.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "loop.hpp"
#include "monitor.hpp"
#include "recorder.hpp"

namespace pp {

// Rows of numbers, one per sample (row-major: numpy's order).
using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct RunResult {
  RunSummary summary;
  std::map<std::string, Series> rows, steps;  // per output sample; per accepted step
  std::vector<Warning> warnings;
  double min_force = INFINITY;  // [N]
  std::optional<double> contact_lost_at;
  double last_step_time = 0;
  // with a monitor: the first violation, the smallest margin and the range of each xi
  std::optional<Violation> first_violation;
  Vec min_margin, max_xi, min_xi;
  // continuous time: the motor torque and the drives' part at the steps (none before 2)
  Vec torque_t;
  Mat torque_u, torque_drive;
  // The recorded series' names (output samples first, then accepted steps).
  std::vector<std::string> series_names() const;
  // One series as rows (one per sample); invalid_argument for an unknown name.
  Rows series(const std::string& name) const;
};

// The result of a run that ended with `summary`, from what its recorder and monitor hold.
RunResult collect(RunSummary summary, Recorder& recorder, const EnvelopeMonitor* monitor);

}  // namespace pp
