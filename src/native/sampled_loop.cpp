#include "sampled_loop.hpp"

#include <cmath>

#include "loop_gain.hpp"

namespace pp {

namespace {

std::string saturation_note(bool applied, const Drive& drive) {
  if (!applied || !(drive.effort_limited || drive.rate_limited))
    return " (no actuator limit active)";
  if (drive.effort_limited && drive.rate_limited)
    return " (actuator torque and rate limit active)";
  return drive.effort_limited ? " (actuator torque limit active)"
                              : " (actuator rate limit active)";
}

}  // namespace

RunSummary simulate_sampled(Plant& plant, Physics& physics, Controller& controller,
                            DriveCompensation* compensation, EnvelopeMonitor* monitor,
                            const SampledOptions& o, const ForceDraws& force,
                            const EncoderDraws& encoders, const Vec& x0, Recorder& recorder,
                            const Reset& reset, const Progress& progress) {
  JointLimits& limits = recorder.limits();
  const int nv = plant.nv();
  const double ts = o.control_period, h = o.physics_dt();
  const long n_samples = o.n_samples();
  const int substeps = o.substeps();
  if (force.normals.size() <= n_samples || force.uniforms.size() <= n_samples ||
      encoders.normals.rows() <= n_samples)
    throw std::invalid_argument("the sensors need a draw for each of the n_samples + 1 reads");
  RunSummary summary;
  std::string& status = summary.status;
  std::string& message = summary.message;
  Vec x = x0;
  const long evaluated = physics.evaluations();  // before this run
  physics.reset(x);
  recorder.physics = &physics;
  recorder.step(0.0, x);
  ForceChannel force_channel(force.settings, recorder.measurement.force);
  EncoderChannel encoder_channel(encoders.settings, ts);
  Drive drive(o.effort, o.rate_step);
  Series& motor = recorder.extra("u", nv);
  Series& u_drive = recorder.extra("u_drive", nv);
  Series& f_measured = recorder.extra("f_measured", 1);
  Series& q_measured = recorder.extra("q_measured", nv);
  Series& dq_measured = recorder.extra("dq_measured", nv);
  Series& force_valid = recorder.extra("force_valid", 1);
  Series& force_saturated = recorder.extra("force_saturated", 1);
  Series& effort_limited = recorder.extra("effort_limited", 1);
  Series& rate_limited = recorder.extra("rate_limited", 1);
  Vec q(nv), dq(nv), q_m(nv), dq_m(nv), command(nv), applied(nv), requested(nv);
  const Vec no_drive = Vec::Zero(nv);
  Mat gain;
  std::vector<double> diagnostics;
  int saturated_index = -1;  // of the "saturated" diagnostic, once the names are known
  bool applied_once = false, loop_gain_warned = false;
  double start = NAN;
  SampleCounts& counts = summary.counts;
  auto event = [&](const char* kind, double t) -> LoopEvent& {
    summary.event = LoopEvent{kind, t};
    return *summary.event;
  };
  auto crossed = [&](const LimitCrossing& crossing) {  // the event is the crossing's
    status = status_of(crossing.kind);
    summary.stopped_at = crossing.kind;
  };
  // the row of a control sample at the state x: the command, the motor torque after the
  // drives and their compensation, what the sensors delivered, which drive limits acted
  auto record = [&](double t, const Vec& u_command, const Vec& u_motor, const Vec& u_compensation,
                    const ForceReading& reading, bool effort, bool rate) {
    motor.append(u_motor);
    u_drive.append(u_compensation);
    f_measured.append(reading.value);
    q_measured.append(q_m);
    dq_measured.append(dq_m);
    force_valid.append(reading.valid ? 1.0 : 0.0);
    force_saturated.append(reading.saturated ? 1.0 : 0.0);
    effort_limited.append(effort ? 1.0 : 0.0);
    rate_limited.append(rate ? 1.0 : 0.0);
    recorder.record(t, x, u_command, diagnostics, false, true);
  };
  ForceReading first{};  // the reading at t = 0
  for (long k = 0; k <= n_samples; ++k) {
    const double t = static_cast<double>(k) * ts;
    // x was measured by the check of the last physics step (or by step() at t = 0)
    q = x.head(nv);
    dq = x.tail(nv);
    const ForceReading reading =
        force_channel.read(recorder.measurement.force, force.normals[k], force.uniforms[k]);
    encoder_channel.read(q, dq, encoders.normals.row(k).transpose(), q_m, dq_m);
    if (k == 0) {
      first = reading;
      reset(q_m, dq_m, reading.value);
      start = now();
    }
    bool skip = false;
    if (!reading.valid) {
      ++counts.dropouts;
      if (force.dropout_policy == DropoutPolicy::kStop) {
        status = "sensor_dropout";
        event("sensor_dropout", t);
        message = format("force sample missing at t = %.6g s (dropout_policy = stop)", t);
        break;
      }
      skip = force.dropout_policy == DropoutPolicy::kSkip;  // never at k = 0: it is delivered
    }
    if (skip) {
      ++counts.skipped;
    } else {
      const ControlVerdict verdict = controller.torque(t, q_m, dq_m, reading.value, command);
      if (verdict.kind == ControlVerdict::kOutsideDomain) {
        status = "envelope_violated";
        LoopEvent& measured = event("measured_envelope", t);
        measured.signal = verdict.signal;
        measured.xi = verdict.xi;
        measured.effort_limited = applied_once && drive.effort_limited;
        measured.rate_limited = applied_once && drive.rate_limited;
        message = format("measured xi_%s = %.6g left the domain of T at t = %.6g s%s",
                         verdict.signal.c_str(), verdict.xi, t,
                         saturation_note(applied_once, drive).c_str());
        break;
      }
      if (verdict.kind == ControlVerdict::kSingular) {
        status = "singular_jacobian";
        event("singular_jacobian", t).q = q_m;
        message = verdict.message;
        break;
      }
      if (verdict.kind != ControlVerdict::kOk) {
        status = "controller_raised";  // another inadmissible state: the caller re-raises it
        break;
      }
    }
    if (!command.allFinite()) {
      status = "diverged";
      message = format("the controller returned a non-finite torque at t = %.6g s", t);
      event("diverged", t);
      break;
    }
    controller.diagnostics(diagnostics);
    if (k == 0) {
      const auto& names = controller.diagnostic_names();
      for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == "saturated") saturated_index = static_cast<int>(i);
    }
    // the drives: their compensation at the encoders' reading, held with the command
    const Vec& compensated = compensation ? compensation->torque(q_m, dq_m) : no_drive;
    requested = command + compensated;
    applied = drive.apply(command, compensated);
    applied_once = true;
    const LimitCrossing* crossing = limits.check_torque(t, requested);
    counts.effort_limited += drive.effort_limited;
    counts.rate_limited += drive.rate_limited;
    counts.saturated += !skip && saturated_index >= 0 && diagnostics[saturated_index] > 0;
    if (k % o.loop_gain_every == 0 && controller.velocity_gain(gain) && gain.allFinite()) {
      // for the controller's velocity gain K, with the plant's M
      const double ratio = loop_gain_ratio(ts, gain, plant.dynamics().mass_matrix(q));
      if (ratio > summary.max_loop_gain) {
        summary.max_loop_gain = ratio;
        summary.max_loop_gain_t = t;
      }
      if (ratio > o.loop_gain_warning && !loop_gain_warned) {
        loop_gain_warned = true;
        recorder.warnings.push_back({t, "loop_gain", "ratio", ratio, o.loop_gain_limit});
      }
    }
    record(t, command, applied, compensated, reading, drive.effort_limited, drive.rate_limited);
    if (crossing && o.stop_at_limits) {
      crossed(*crossing);
      break;
    }
    if (k == n_samples) break;
    for (int j = 1; j <= substeps; ++j) {
      physics.step(x, applied, h, recorder.state);
      const double t_j = t + j * h;
      if (!x.allFinite() || max_speed(x, nv) > o.max_speed) {
        status = "diverged";
        message = format("state diverged at t = %.6g s (max joint speed %.3g rad/s)%s", t_j,
                         max_speed(x, nv), saturation_note(true, drive).c_str());
        event("diverged", t_j);
        break;
      }
      const std::optional<Violation> violation = recorder.check(t_j, x);
      const LimitCrossing* state_crossing = recorder.step(t_j, x);
      const double chi = recorder.measurement.penetration;
      const ContactModel* contact = plant.contact();
      if (contact && chi > contact->tip_radius() && contact->tip_radius() > 0) {
        status = "diverged";
        message = format(
            "the tip went through the surface at t = %.6g s (penetration %.4g m > tip radius "
            "%g m)%s",
            t_j, chi, contact->tip_radius(), saturation_note(true, drive).c_str());
        event("diverged", t_j);
        break;
      }
      if (violation && o.stop_at_envelope) {
        status = "envelope_violated";
        LoopEvent& envelope = event("envelope", t_j);
        envelope.signal = violation->signal;
        envelope.xi = violation->xi;
        envelope.effort_limited = drive.effort_limited;
        envelope.rate_limited = drive.rate_limited;
        message = violation->describe() + saturation_note(true, drive);
        break;
      }
      if (state_crossing && o.stop_at_limits) {
        crossed(*state_crossing);
        break;
      }
    }
    if (status != "finished") break;
    if (progress) progress(t + ts);
  }
  if (recorder.rows["t"].data.empty() && status != "controller_raised") {
    // stopped at t = 0 before its first sample: record it, the command undefined
    const Vec undefined = Vec::Constant(nv, NAN);
    record(0.0, undefined, undefined, undefined, first, false, false);
  }
  summary.n_rhs = physics.evaluations() - evaluated;
  summary.wall_time = now() - start;
  summary.t_end = recorder.last_step_time;
  return summary;
}

}  // namespace pp
