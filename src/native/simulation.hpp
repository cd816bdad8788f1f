// The two closed loops: continuous time (the plant and the controller integrated together
// by Radau IIA, pp_pin.simulation.Simulator) and sampled data (the controller every T_s on
// sensor readings, a zero-order hold, actuator limits and an RK4 plant,
// pp_pin.simulation.SampledSimulator).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>

#include "controller.hpp"
#include "limits.hpp"
#include "monitor.hpp"
#include "plant.hpp"
#include "recorder.hpp"
#include "sensors.hpp"

namespace pp {

// An arithmetic failure that ends a run (Python's FloatingPointError).
struct FloatingPointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunSummary {
  std::string status = "finished", message;
  std::optional<std::string> stopped_at;  // the kind of the limit crossing that ended the run
  double t_end = 0, wall_time = 0;
  long n_rhs = 0, n_rejected = 0;
  // sampled loops: what ended the run, and the counts
  std::optional<std::string> event_kind, event_signal;
  double event_t = 0, event_xi = 0;
  Vec event_q;  // the measured q of a singular_jacobian event
  bool event_effort_limited = false, event_rate_limited = false;
  long dropouts = 0, skipped = 0, effort_limited = 0, rate_limited = 0, saturated = 0;
  double max_loop_gain = 0, max_loop_gain_t = 0;
};

using Progress = std::function<void(double)>;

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

struct ContinuousOptions {
  double horizon = 4, rtol = 1e-6, atol = 1e-9, output_dt = 1e-3, max_step = INFINITY;
  double max_speed = 1e3, condition_warning = 1e3;
  int max_rollbacks = 20;
  bool stop_at_limits = true;
};

// The recorder's limits are checked at every accepted step, its StepTorque's motor torque
// as it becomes known.
RunSummary simulate_continuous(Plant& plant, Controller& controller,
                               DriveCompensation* compensation, EnvelopeMonitor* monitor,
                               const ContinuousOptions& options, const Vec& x0,
                               Recorder& recorder, const Progress& progress);

// A sampled run's sensors with their random draws, one per read (n_samples + 1 reads).
struct ForceDraws {
  ForceSensorSettings settings;
  int dropout_policy = 0;  // 0 hold, 1 skip, 2 stop
  Vec normals, uniforms;
};

struct EncoderDraws {
  EncoderSettings settings;
  Mat normals;  // one row per read (see EncoderChannel::read)
};

struct SampledOptions {
  double horizon = 4, control_period = 1e-3, physics_dt = 1e-3, max_speed = 1e3;
  double condition_warning = 1e3;
  long n_samples = 0;
  int substeps = 1;
  bool stop_at_envelope = true, stop_at_limits = true;
  Vec effort, rate_step;  // the drives' torque limits [N m] and largest change per period
  double loop_gain_warning = 1.0, loop_gain_limit = 2.0;
  int loop_gain_every = 10;
};

using Reset = std::function<void(const Vec& q, const Vec& dq, double f)>;

// The drives add `compensation` (or nothing) at the encoders' reading; the requested torque
// (command + compensation) is checked against the recorder's limits at every sample, the
// state at every physics step.
RunSummary simulate_sampled(Plant& plant, Controller& controller,
                            DriveCompensation* compensation, EnvelopeMonitor* monitor,
                            const SampledOptions& options, const ForceDraws& force,
                            const EncoderDraws& encoders, const Vec& x0, Recorder& recorder,
                            const Reset& reset, const Progress& progress);

}  // namespace pp
