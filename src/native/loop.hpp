// What the closed loops share: how a run ends (RunSummary, and for a sampled run its event
// and counts), the progress callback, the arithmetic failure that ends a run.
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "description.hpp"

namespace pp {

// An arithmetic failure that ends a run (Python's FloatingPointError).
struct FloatingPointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What ended a sampled run before its horizon (its metrics' "event").
struct LoopEvent {
  std::string kind;  // measured_envelope, envelope, singular_jacobian, sensor_dropout, diverged
  double t = 0;      // [s]
  std::optional<std::string> signal;  // envelope events: the error's name
  double xi = 0;                      // and its normalised error
  bool effort_limited = false, rate_limited = false;  // the drives' limits then
  Vec q;  // singular_jacobian: the measured q [rad]
};

// The samples of a sampled run on which something happened.
struct SampleCounts {
  long dropouts = 0, skipped = 0, effort_limited = 0, rate_limited = 0, saturated = 0;
};

struct RunSummary {
  std::string status = "finished", message;
  std::optional<std::string> stopped_at;  // the kind of the limit crossing that ended the run
  double t_end = 0, wall_time = 0;        // [s]
  long n_rhs = 0, n_rejected = 0;
  std::vector<double> retries;  // [s] continuous time: the restarts after an underflow
  // sampled loops: what ended the run, the counts and the largest T_s lambda_max(M^-1 K)
  std::optional<LoopEvent> event;
  SampleCounts counts;
  double max_loop_gain = 0, max_loop_gain_t = 0;
};

using Progress = std::function<void(double)>;

// Wall-clock seconds (a run's wall_time).
inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The largest joint speed of a state x = [q; dq] [rad/s].
inline double max_speed(const Vec& x, int nv) { return x.tail(nv).cwiseAbs().maxCoeff(); }

}  // namespace pp
