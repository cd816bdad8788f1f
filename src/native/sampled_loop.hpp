// The sampled-data run: the controller every T_s on sensor readings, a zero-order hold,
// the drives' limits and a plant advanced by a Physics (pp_pin.simulation.SampledSimulator).
#pragma once

#include <functional>

#include "controller.hpp"
#include "loop.hpp"
#include "monitor.hpp"
#include "physics.hpp"
#include "plant.hpp"
#include "recorder.hpp"
#include "sensors.hpp"

namespace pp {

// A sampled run's settings; the sample count and the physics step follow from the period.
struct SampledOptions {
  double horizon = 4;            // [s], a whole number of control periods
  double control_period = 1e-3;  // T_s [s]
  double max_physics_dt = 1e-3;  // the longest physics step allowed [s] (rounded down to T_s / n)
  double max_speed = 1e3, condition_warning = 1e3;
  bool stop_at_envelope = true, stop_at_limits = true;
  Vec effort, rate_step;  // the drives' torque limits [N m] and largest change per period
  double loop_gain_warning = 1.0, loop_gain_limit = 2.0;
  int loop_gain_every = 10;
  // The control samples after t = 0: horizon / T_s.
  long n_samples() const { return std::lround(horizon / control_period); }
  // The physics steps per period: the fewest whose step is at most max_physics_dt.
  int substeps() const {
    return static_cast<int>(std::ceil(control_period / max_physics_dt - 1e-9));
  }
  // The physics step [s]: T_s / substeps.
  double physics_dt() const { return control_period / substeps(); }
};

// A sampled run's sensors with their random draws, one per read (n_samples + 1 reads).
struct ForceDraws {
  ForceSensorSettings settings;
  DropoutPolicy dropout_policy = DropoutPolicy::kHold;
  Vec normals, uniforms;
};

struct EncoderDraws {
  EncoderSettings settings;
  Mat normals;  // one row per read (see EncoderChannel::read)
};

using Reset = std::function<void(const Vec& q, const Vec& dq, double f)>;

// The drives add `compensation` (or nothing) at the encoders' reading; the requested torque
// (command + compensation) is checked against the recorder's limits at every sample, the
// state at every physics step. `physics` advances the state (`plant` is its Pinocchio model:
// the tip's kinematics, the penetration, M for the loop gain), and gives the measured force
// when its engine has a contact law of its own.
RunSummary simulate_sampled(Plant& plant, Physics& physics, Controller& controller,
                            DriveCompensation* compensation, EnvelopeMonitor* monitor,
                            const SampledOptions& options, const ForceDraws& force,
                            const EncoderDraws& encoders, const Vec& x0, Recorder& recorder,
                            const Reset& reset, const Progress& progress);

}  // namespace pp
