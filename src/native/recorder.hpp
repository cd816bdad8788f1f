// What a run records: output samples and accepted steps, the contact watch and the warnings
// (the arrays of pp_pin.simulation.SimulationResult; the metrics are computed from them).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controller.hpp"
#include "limits.hpp"
#include "monitor.hpp"
#include "physics.hpp"
#include "plant.hpp"
#include "step_torque.hpp"

namespace pp {

// A growing array of rows of `width` numbers.
struct Series {
  int width = 1;
  std::vector<double> data;
  void append(const double* values) { data.insert(data.end(), values, values + width); }
  void append(double value) { data.push_back(value); }
  void append(const Vec& values) { append(values.data()); }
};

struct Warning {
  double t;
  std::string kind;   // "ill_conditioned" or "loop_gain"
  std::string field;  // "condition_number" or "ratio"
  double value, limit;
};

// The true state measured by the plant at one instant.
struct Measurement {
  double force = 0;  // normal force [N]
  Vec3 position = Vec3::Zero();
  double penetration = NAN;  // [m], NaN without a contact model
  Mat3 rotation = Mat3::Identity();
};

class Recorder {
 public:
  // `command`: the name of the controller's output row ("u_raw" in continuous time, where
  // `u` is the motor torque of the recorded motion; "u_command" in a sampled loop);
  // `limits`: the joint limits checked at every accepted step.
  Recorder(Plant& plant, Controller& controller, EnvelopeMonitor* monitor,
           double condition_warning, const std::string& command, JointLimits& limits);
  // The measurement at x; its errors when `check` made it.
  const Measurement& measure(const Vec& x);
  // xi at an accepted step; the violation if it is outside (not yet recorded).
  std::optional<Violation> check(double t, const Vec& x);
  // Record an accepted step (checked first unless `check` was called at t): its position
  // and velocity limits, and the motor torque of the steps that this step makes known (with
  // `torque`); a limit crossed for the first time, or nullptr.
  const LimitCrossing* step(double t, const Vec& x);
  // The motor torque of the last steps (`StepTorque::finish`), checked; a new crossing.
  const LimitCrossing* finish_torque();
  // An output sample between steps: the controller at the true state (NaN if inadmissible)
  // and the drives' compensation there (`u_drive`).
  void sample(double t, const Vec& x);
  // Record one output sample with the controller output u [N m] given; `interpolated`: the
  // state is not an accepted step, so the monitor and the contact watch see it here.
  void record(double t, const Vec& x, const Vec& u, const std::vector<double>& diagnostics,
              bool interpolated, bool use_errors);
  Series& extra(const std::string& name, int width);
  JointLimits& limits() { return limits_; }

  std::map<std::string, Series> rows, steps;
  std::vector<std::string> diagnostic_names;
  double min_force = INFINITY;
  std::optional<double> contact_lost_at;
  double last_step_time = 0;
  std::vector<Warning> warnings;
  Measurement measurement;  // of the last `measure`
  ContactState state;       // its contact
  Vec e, rho, xi;           // its errors, if `check` made it
  std::unique_ptr<StepTorque> torque;       // continuous time: the motor torque at the steps
  DriveCompensation* compensation = nullptr;  // continuous time: `u_drive` of `sample`
  // a sampled run: its physics, whose normal force (if it has one) `measure` takes at the
  // physics' current state (the state the loop measures)
  const Physics* physics = nullptr;

 private:
  const LimitCrossing* check_torques();
  void contact(double t, double f);
  void watch_condition(double t, double condition);
  Plant& plant_;
  Controller& controller_;
  EnvelopeMonitor* monitor_;
  JointLimits& limits_;
  double condition_warning_;
  bool ill_conditioned_ = false, named_ = false;
  std::optional<double> last_check_t_;
  double last_check_f_ = 0;
  Vec last_check_xi_, u_, sample_e_, sample_rho_, sample_xi_;
  std::vector<double> diagnostics_;
  std::vector<long> known_;
  ReferenceRows position_ref_, force_ref_;
  int nv_;
  struct {
    Series *t, *q, *dq, *u, *p, *f, *penetration, *p_d, *f_d, *e, *rho, *xi, *lower, *upper;
    Series* drive;  // of `sample`
  } row_;
  struct {
    Series *t, *q, *dq, *f, *xi;
  } step_;
};

}  // namespace pp
