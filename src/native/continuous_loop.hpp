// The continuous-time run: the plant and the controller integrated together by Radau IIA
// (pp_pin.simulation.Simulator).
#pragma once

#include <cmath>

#include "closed_loop.hpp"
#include "monitor.hpp"
#include "recorder.hpp"

namespace pp {

struct ContinuousOptions {
  double horizon = 4, rtol = 1e-6, atol = 1e-9, output_dt = 1e-3, max_step = INFINITY;
  double max_speed = 1e3, condition_warning = 1e3;
  int max_rollbacks = 20;
  int max_retries = 3;  // restarts of Radau after a step-size underflow (Radau's max_retries)
  long max_steps = 10'000'000;  // accepted steps: a run that needs more ends as solver_failed
  bool stop_at_limits = true;
  double torque_spacing = 1e-5;  // [s] finest spacing of the steps of the motor torque
};

// The recorder's limits are checked at every accepted step, its StepTorque's motor torque
// as it becomes known.
RunSummary simulate_continuous(Plant& plant, Controller& controller,
                               DriveCompensation* compensation, EnvelopeMonitor* monitor,
                               const ContinuousOptions& options, const Vec& x0,
                               Recorder& recorder, const Progress& progress);

}  // namespace pp
