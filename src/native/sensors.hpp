// The sampled loop's measurement and actuation models (pp_pin.sensors, pp_pin.actuators):
// the arithmetic of one read or one command; the random draws are made by the caller, in
// the order of the sensor's random stream.
#pragma once

#include <cmath>
#include <utility>
#include <vector>

#include "kinematics.hpp"

namespace pp {

// The first-order low-pass's gain a = 1 - exp(-2 pi f_c T_s) at cut-off f_c [Hz] and period
// T_s [s] (1, no filter, at f_c = inf).
inline double low_pass_gain(double cutoff, double period) {
  return std::isinf(cutoff) ? 1.0 : -std::expm1(-2 * M_PI * cutoff * period);
}

// The standard deviation of white noise sigma after that low-pass of gain a, stationary:
// sigma sqrt(a / (2 - a)).
inline double filtered_noise_std(double sigma, double gain) {
  return sigma * std::sqrt(gain / (2.0 - gain));
}

// What a sampled loop does with a force sample that was dropped (pp_pin.sensors.ForceSensor).
enum class DropoutPolicy { kHold, kSkip, kStop };

struct ForceSensorSettings {
  double noise_std = 0, bias = 0, range = INFINITY;  // [N]
  double gain = 1;  // of the low-pass (low_pass_gain)
  int latency = 0;  // [samples]
  double dropout_probability = 0;
};

struct ForceReading {
  double value;  // what the controller receives [N]
  bool valid, saturated;
};

// Bias, noise, range, first-order low-pass, latency and dropouts of one run.
class ForceChannel {
 public:
  ForceChannel(const ForceSensorSettings& settings, double f0);
  // The sample of the true force f [N]; `normal` and `uniform` are this read's draws (used
  // only with noise, with dropouts).
  ForceReading read(double f, double normal, double uniform);

 private:
  ForceSensorSettings s_;
  std::vector<std::pair<double, bool>> delay_;  // (value, range clipped)
  size_t head_ = 0;
  double filtered_ = 0, held_ = 0;
  bool first_ = true;
};

struct EncoderSettings {
  double resolution = 0, noise_std = 0, velocity_noise_std = 0;
  bool difference = false;  // the velocity from the difference of quantised positions
  // The noise draws of one read: nq with position noise, then nv with noisy measured
  // velocities.
  long draws(long nq, long nv) const {
    return (noise_std != 0 ? nq : 0) + (!difference && velocity_noise_std != 0 ? nv : 0);
  }
};

// Quantised, noisy joint positions and velocities of one run.
class EncoderChannel {
 public:
  EncoderChannel(const EncoderSettings& settings, double period);
  // `noise`: this read's draws, the position noise (nq, with noise_std) then the velocity
  // noise (nv, with velocity_noise_std and measured velocities).
  void read(CRef q, CRef dq, CRef noise, Vec& q_m, Vec& dq_m);

 private:
  EncoderSettings s_;
  double period_;
  Vec previous_;
};

// The drives' limits on the controller's command c and their compensation g:
// |c_k - c_k-1| <= step on the command the interface delivers (as libfranka's limitRate
// on the torque without gravity; not at the first command), relative to the command
// delivered last, then |c + g| <= effort on the motor torque.
class Drive {
 public:
  Drive(const Vec& effort, const Vec& step) : effort_(effort), step_(step) {}
  // The motor torque [N m] for a command and the compensation [N m] held with it.
  const Vec& apply(CRef command, CRef compensation);
  bool effort_limited = false, rate_limited = false;

 private:
  Vec effort_, step_, previous_, u_;
};

}  // namespace pp
