#include "sensors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pp {

ForceChannel::ForceChannel(const ForceSensorSettings& settings, double f0)
    : s_(settings), delay_(settings.latency + 1) {
  const double start = std::min(std::max(f0 + s_.bias, -s_.range), s_.range);
  filtered_ = held_ = start;
  for (auto& entry : delay_) entry = {start, false};
}

ForceReading ForceChannel::read(double f, double normal, double uniform) {
  double raw = f + s_.bias + (s_.noise_std != 0 ? s_.noise_std * normal : 0.0);
  const bool saturated = std::abs(raw) > s_.range;
  if (saturated) raw = std::copysign(s_.range, raw);
  filtered_ += s_.gain * (raw - filtered_);
  delay_[head_] = {filtered_, saturated};
  head_ = (head_ + 1) % delay_.size();
  const auto [delivered, delivered_saturated] = delay_[head_];  // `latency` samples ago
  const bool dropped = s_.dropout_probability > 0 && uniform < s_.dropout_probability;
  if (dropped && !first_) return {held_, false, delivered_saturated};
  first_ = false;
  held_ = delivered;
  return {delivered, true, delivered_saturated};
}

EncoderChannel::EncoderChannel(const EncoderSettings& settings, double period)
    : s_(settings), period_(period) {}

void EncoderChannel::read(CRef q, CRef dq, CRef noise, Vec& q_m, Vec& dq_m) {
  const long nq = q.size();
  const long needed = s_.draws(nq, dq.size());
  if (noise.size() < needed)
    throw std::invalid_argument("the encoders' read needs " + std::to_string(needed) +
                                " noise draws, got " + std::to_string(noise.size()));
  q_m = q;
  if (s_.noise_std != 0)
    for (long i = 0; i < nq; ++i) q_m[i] = q[i] + s_.noise_std * noise[i];
  if (s_.resolution != 0)  // round half to even, as numpy
    for (long i = 0; i < nq; ++i) q_m[i] = s_.resolution * std::nearbyint(q_m[i] / s_.resolution);
  if (s_.difference) {
    dq_m = previous_.size() ? Vec((q_m - previous_) / period_) : Vec(dq);
  } else if (s_.velocity_noise_std != 0) {
    const long offset = s_.noise_std != 0 ? nq : 0;
    dq_m.resize(dq.size());
    for (long i = 0; i < dq.size(); ++i)
      dq_m[i] = dq[i] + s_.velocity_noise_std * noise[offset + i];
  } else {
    dq_m = dq;
  }
  previous_ = q_m;
}

const Vec& Drive::apply(CRef command, CRef compensation) {
  u_ = command;
  rate_limited = false;
  if (previous_.size() && step_.array().isFinite().any()) {
    for (long i = 0; i < u_.size(); ++i) {
      const double change = command[i] - previous_[i];
      const double clipped = std::min(std::max(change, -step_[i]), step_[i]);
      rate_limited = rate_limited || clipped != change;
      u_[i] = previous_[i] + clipped;
    }
  }
  u_ += compensation;
  effort_limited = (u_.array().abs() > effort_.array()).any();
  if (effort_limited)
    for (long i = 0; i < u_.size(); ++i) u_[i] = std::min(std::max(u_[i], -effort_[i]), effort_[i]);
  previous_ = u_ - compensation;  // the command as delivered
  return u_;
}

}  // namespace pp
