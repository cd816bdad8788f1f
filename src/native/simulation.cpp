#include "simulation.hpp"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <limits>

#include "radau.hpp"

namespace pp {
namespace {

const double EPS = std::numeric_limits<double>::epsilon();
const double SQRT_EPS = std::sqrt(EPS);
const double NUM_JAC_DIFF_REJECT = std::pow(EPS, 0.875);
const double NUM_JAC_DIFF_SMALL = std::pow(EPS, 0.75);
const double NUM_JAC_DIFF_BIG = std::pow(EPS, 0.25);
const double NUM_JAC_MIN_FACTOR = 1e3 * EPS;

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// numpy's argmax of |column|: the first NaN, else the first largest.
int argmax_abs(const Eigen::Ref<const Vec>& column) {
  int best = 0;
  for (int i = 0; i < column.size(); ++i) {
    if (std::isnan(column[i])) return i;
    if (std::abs(column[i]) > std::abs(column[best])) best = i;
  }
  return best;
}

// numpy's maximum: NaN propagates.
double nan_max(double a, double b) { return std::isnan(a) || std::isnan(b) ? NAN : std::max(a, b); }

double max_speed(const Vec& x, int nv) { return x.tail(nv).cwiseAbs().maxCoeff(); }

}  // namespace

ClosedLoop::ClosedLoop(Plant& plant, Controller& controller, DriveCompensation* compensation,
                       double atol)
    : plant_(plant),
      controller_(controller),
      compensation_(compensation),
      atol_(atol),
      u_(Vec::Zero(plant.nv())) {}

void ClosedLoop::rhs(double t, const Vec& x, Vec& out) {
  ++n_rhs;
  const int nv = plant_.nv();
  const auto q = x.head(nv), dq = x.tail(nv);
  const ContactState& state = plant_.contact_state(q, dq);
  const double f = plant_.has_contact() ? state.normal_force : 0.0;
  out.resize(2 * nv);
  if (controller_.torque(t, q, dq, f, u_).kind != ControlVerdict::kOk) {
    ++n_rejected;
    out.setConstant(NAN);
    return;
  }
  if (compensation_) u_ += compensation_->torque(q, dq);
  out.head(nv) = dq;
  out.tail(nv) = plant_.acceleration(q, dq, u_, state);
  last_t_ = t;  // the Jacobian at an accepted step reuses it
  last_x_ = x;
  last_f_ = out;
}

Mat ClosedLoop::jacobian(double t, const Vec& x) {
  const long n = x.size();
  Vec f0;
  if (last_t_ && *last_t_ == t && last_x_ == x) {
    f0 = last_f_;
  } else {
    rhs(t, x, f0);
  }
  if (!f0.allFinite()) {
    // the solver accepted an inadmissible state: the loop undoes that step, so any
    // Jacobian serves until then
    if (!last_jacobian_)
      throw FloatingPointError(format("closed loop undefined at its start, t = %.6g s", t));
    return *last_jacobian_;
  }
  // scipy.integrate._ivp.common.num_jac, dense
  Vec factor = factor_.size() == n ? factor_ : Vec::Constant(n, std::sqrt(EPS));
  Vec y_scale(n), h(n);
  for (long i = 0; i < n; ++i) {
    const double sign = f0[i] >= 0 ? 1.0 : -1.0;
    y_scale[i] = sign * std::max(atol_, std::abs(x[i]));
    h[i] = (x[i] + factor[i] * y_scale[i]) - x[i];
    while (h[i] == 0) {
      factor[i] *= 10;
      h[i] = (x[i] + factor[i] * y_scale[i]) - x[i];
    }
  }
  Mat f_new(n, n), diff(n, n);
  Vec shifted = x, column(n);
  for (long i = 0; i < n; ++i) {
    shifted[i] = x[i] + h[i];
    rhs(t, shifted, column);
    shifted[i] = x[i];
    f_new.col(i) = column;
    diff.col(i) = column - f0;
  }
  Vec max_diff(n), scale(n);
  for (long i = 0; i < n; ++i) {
    const int k = argmax_abs(diff.col(i));
    max_diff[i] = std::abs(diff(k, i));
    scale[i] = nan_max(std::abs(f0[k]), std::abs(f_new(k, i)));
  }
  for (long i = 0; i < n; ++i) {
    if (!(max_diff[i] < NUM_JAC_DIFF_REJECT * scale[i])) continue;
    const double new_factor = 10 * factor[i];
    const double h_new = (x[i] + new_factor * y_scale[i]) - x[i];
    shifted[i] = x[i] + h_new;
    rhs(t, shifted, column);
    shifted[i] = x[i];
    const Vec diff_new = column - f0;
    const int k = argmax_abs(diff_new);
    const double max_diff_new = std::abs(diff_new[k]);
    const double scale_new = nan_max(std::abs(f0[k]), std::abs(column[k]));
    if (max_diff[i] * scale_new < max_diff_new * scale[i]) {
      factor[i] = new_factor;
      h[i] = h_new;
      diff.col(i) = diff_new;
      scale[i] = scale_new;
      max_diff[i] = max_diff_new;
    }
  }
  for (long i = 0; i < n; ++i) {
    diff.col(i) /= h[i];
    if (max_diff[i] < NUM_JAC_DIFF_SMALL * scale[i]) factor[i] *= 10;
    if (max_diff[i] > NUM_JAC_DIFF_BIG * scale[i]) factor[i] *= 0.1;
    factor[i] = std::max(factor[i], NUM_JAC_MIN_FACTOR);
  }
  factor_ = factor;
  // a column whose perturbation left the domain of T, again in the opposite direction
  for (long j = 0; j < n; ++j) {
    if (diff.col(j).allFinite()) continue;
    const double sign = f0[j] > 0 ? 1.0 : (f0[j] < 0 ? -1.0 : 1.0);
    const double step = -SQRT_EPS * std::max(atol_, std::abs(x[j])) * sign;
    shifted[j] = x[j] + step;
    rhs(t, shifted, column);
    shifted[j] = x[j];
    diff.col(j) = (column - f0) / step;
  }
  if (!diff.allFinite())
    throw FloatingPointError(format("closed-loop Jacobian is not finite at t = %.6g s", t));
  last_jacobian_ = diff;
  return diff;
}

RunSummary simulate_continuous(Plant& plant, Controller& controller,
                               DriveCompensation* compensation, EnvelopeMonitor* monitor,
                               const ContinuousOptions& o, const Vec& x0, Recorder& recorder,
                               const Progress& progress) {
  const int nv = plant.nv();
  ClosedLoop loop(plant, controller, compensation, o.atol);
  RunSummary summary;
  const double start = now();
  std::vector<double> grid;
  const long points = static_cast<long>(o.horizon / o.output_dt + 1e-9) + 1;
  for (long i = 0; i < points; ++i) grid.push_back(o.output_dt * static_cast<double>(i));
  if (grid.back() < o.horizon * (1 - 1e-12)) grid.push_back(o.horizon);
  recorder.sample(0.0, x0);
  recorder.step(0.0, x0);
  Radau solver([&](double t, const Vec& x, Vec& out) { loop.rhs(t, x, out); },
               [&](double t, const Vec& x) { return loop.jacobian(t, x); }, 0.0, x0, o.horizon,
               o.rtol, o.atol, o.max_step);
  size_t next_grid = 1;
  int rollbacks = 0;
  std::string& status = summary.status;
  std::string& message = summary.message;
  while (solver.s.status == Radau::kRunning) {
    const Radau::State saved = solver.s;
    std::string failure;
    try {
      failure = solver.step();
    } catch (const FloatingPointError& exc) {
      status = "solver_failed";
      message = format("FloatingPointError at t = %.6g s: %s", solver.s.t, exc.what());
      break;
    } catch (const std::exception& exc) {  // end the run with a status, keep what it computed
      status = "solver_failed";
      message = format("error at t = %.6g s: %s", solver.s.t, exc.what());
      break;
    }
    if (solver.s.status == Radau::kFailed) {
      status = failure.find("step size") != std::string::npos ? "step_size_underflow"
                                                              : "solver_failed";
      message = format("Radau stopped at t = %.6g s: %s", solver.s.t, failure.c_str());
      break;
    }
    const double t = solver.s.t;
    const Vec x = solver.s.y;
    if (!x.allFinite() || max_speed(x, nv) > o.max_speed) {
      status = "diverged";
      message = format("state diverged at t = %.6g s (max joint speed %.3g rad/s)", t,
                       max_speed(x, nv));
      break;
    }
    const std::optional<Violation> violation = recorder.check(t, x);
    // Radau can accept a step whose end state the controller rejects (NaN there) or whose
    // error estimate is NaN: undo such a step too
    const bool inadmissible = !solver.s.f.allFinite() || !std::isfinite(*solver.s.error_norm_old);
    if ((violation || inadmissible) && rollbacks < o.max_rollbacks) {
      solver.s = saved;
      solver.s.h_abs = (t - saved.t) / 4;
      solver.forget_factorisations();  // they belong to the old step
      ++rollbacks;
      continue;
    }
    rollbacks = 0;
    if (inadmissible && !violation) {
      status = "solver_failed";
      message = format("no admissible step from t = %.6g s", saved.t);
      break;
    }
    const LimitCrossing* crossing = recorder.step(t, x);
    while (next_grid < grid.size() && grid[next_grid] <= t) {
      recorder.sample(grid[next_grid], solver.dense(grid[next_grid]));
      ++next_grid;
    }
    if (violation) {
      status = "envelope_violated";
      message = monitor->describe(*violation);
      break;
    }
    if (crossing && o.stop_at_limits) {
      status = status_of(crossing->kind);
      summary.stopped_at = crossing->kind;
      break;
    }
    if (progress) progress(t);
  }
  recorder.finish_torque();
  summary.wall_time = now() - start;
  summary.t_end = status != "diverged" ? solver.s.t : recorder.last_step_time;
  summary.n_rhs = loop.n_rhs;
  summary.n_rejected = loop.n_rejected;
  return summary;
}

namespace {

std::string saturation_note(bool applied, const Drive& drive) {
  if (!applied || !(drive.effort_limited || drive.rate_limited))
    return " (no actuator limit active)";
  if (drive.effort_limited && drive.rate_limited)
    return " (actuator torque and rate limit active)";
  return drive.effort_limited ? " (actuator torque limit active)"
                              : " (actuator rate limit active)";
}

// RK4 of the plant under a held torque, with its stages kept between steps (no allocation).
class RungeKutta4 {
 public:
  explicit RungeKutta4(int nv) : nv_(nv) {
    for (Vec* v : {&q_, &dq_, &a1_, &a2_, &a3_, &a4_, &dq2_, &dq3_, &dq4_, &qi_})
      *v = Vec::Zero(nv);
  }
  // One step of x under torque u; `state` is the contact at x, whose kinematics the plant
  // still holds.
  void step(Plant& plant, Vec& x, const Vec& u, double h, const ContactState& state) {
    q_ = x.head(nv_);
    dq_ = x.tail(nv_);
    a1_ = plant.acceleration(q_, dq_, u, state);
    dq2_ = dq_ + 0.5 * h * a1_;
    qi_ = q_ + 0.5 * h * dq_;
    a2_ = plant.acceleration(qi_, dq2_, u, plant.contact_state(qi_, dq2_));
    dq3_ = dq_ + 0.5 * h * a2_;
    qi_ = q_ + 0.5 * h * dq2_;
    a3_ = plant.acceleration(qi_, dq3_, u, plant.contact_state(qi_, dq3_));
    dq4_ = dq_ + h * a3_;
    qi_ = q_ + h * dq3_;
    a4_ = plant.acceleration(qi_, dq4_, u, plant.contact_state(qi_, dq4_));
    x.head(nv_) = q_ + (h / 6.0) * (dq_ + 2.0 * dq2_ + 2.0 * dq3_ + dq4_);
    x.tail(nv_) = dq_ + (h / 6.0) * (a1_ + 2.0 * a2_ + 2.0 * a3_ + a4_);
  }

 private:
  int nv_;
  Vec q_, dq_, a1_, a2_, a3_, a4_, dq2_, dq3_, dq4_, qi_;
};

}  // namespace

RunSummary simulate_sampled(Plant& plant, Controller& controller,
                            DriveCompensation* compensation, EnvelopeMonitor* monitor,
                            const SampledOptions& o, const ForceDraws& force,
                            const EncoderDraws& encoders, const Vec& x0, Recorder& recorder,
                            const Reset& reset, const Progress& progress) {
  JointLimits& limits = recorder.limits();
  const int nv = plant.nv();
  const double ts = o.control_period, h = o.physics_dt;
  RunSummary summary;
  std::string& status = summary.status;
  std::string& message = summary.message;
  Vec x = x0;
  recorder.step(0.0, x);
  ForceChannel force_channel(force.settings, recorder.measurement.force);
  EncoderChannel encoder_channel(encoders.settings, ts);
  Drive drive(o.effort, o.rate_step);
  RungeKutta4 rk4(nv);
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
  auto event = [&](const char* kind, double t) {
    summary.event_kind = kind;
    summary.event_t = t;
  };
  auto crossed = [&](const LimitCrossing& crossing) {  // the event is the crossing's
    status = status_of(crossing.kind);
    summary.stopped_at = crossing.kind;
  };
  for (long k = 0; k <= o.n_samples; ++k) {
    const double t = static_cast<double>(k) * ts;
    // x was measured by the check of the last physics step (or by step() at t = 0)
    q = x.head(nv);
    dq = x.tail(nv);
    const ForceReading reading =
        force_channel.read(recorder.measurement.force, force.normals[k], force.uniforms[k]);
    encoder_channel.read(q, dq, encoders.normals.row(k).transpose(), q_m, dq_m);
    if (k == 0) {
      reset(q_m, dq_m, reading.value);
      start = now();
    }
    bool skip = false;
    if (!reading.valid) {
      ++summary.dropouts;
      if (force.dropout_policy == 2) {
        status = "sensor_dropout";
        event("sensor_dropout", t);
        message = format("force sample missing at t = %.6g s (dropout_policy = stop)", t);
        break;
      }
      skip = force.dropout_policy == 1;  // never at k = 0: it is delivered
    }
    if (skip) {
      ++summary.skipped;
    } else {
      const ControlVerdict verdict = controller.torque(t, q_m, dq_m, reading.value, command);
      if (verdict.kind == ControlVerdict::kOutsideDomain) {
        status = "envelope_violated";
        event("measured_envelope", t);
        summary.event_signal = verdict.signal;
        summary.event_xi = verdict.xi;
        summary.event_effort_limited = applied_once && drive.effort_limited;
        summary.event_rate_limited = applied_once && drive.rate_limited;
        message = format("measured xi_%s = %.6g left the domain of T at t = %.6g s%s",
                         verdict.signal.c_str(), verdict.xi, t,
                         saturation_note(applied_once, drive).c_str());
        break;
      }
      if (verdict.kind == ControlVerdict::kSingular) {
        status = "singular_jacobian";
        event("singular_jacobian", t);
        summary.event_q = q_m;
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
    applied = drive.apply(requested);
    applied_once = true;
    const LimitCrossing* crossing = limits.check_torque(t, requested);
    summary.effort_limited += drive.effort_limited;
    summary.rate_limited += drive.rate_limited;
    summary.saturated += !skip && saturated_index >= 0 && diagnostics[saturated_index] > 0;
    if (k % o.loop_gain_every == 0 && controller.velocity_gain(gain) && gain.allFinite()) {
      // T_s lambda_max(M^-1 K) for the controller's velocity gain K (plant side)
      const Mat& mass = plant.dynamics().mass_matrix(q);
      const double top = Eigen::GeneralizedSelfAdjointEigenSolver<Mat>(
                             gain, mass, Eigen::EigenvaluesOnly)
                             .eigenvalues()
                             .maxCoeff();
      const double ratio = ts * top;
      if (ratio > summary.max_loop_gain) {
        summary.max_loop_gain = ratio;
        summary.max_loop_gain_t = t;
      }
      if (ratio > o.loop_gain_warning && !loop_gain_warned) {
        loop_gain_warned = true;
        recorder.warnings.push_back({t, "loop_gain", "ratio", ratio, o.loop_gain_limit});
      }
    }
    motor.append(applied);
    u_drive.append(compensated);
    f_measured.append(reading.value);
    q_measured.append(q_m);
    dq_measured.append(dq_m);
    force_valid.append(reading.valid ? 1.0 : 0.0);
    force_saturated.append(reading.saturated ? 1.0 : 0.0);
    effort_limited.append(drive.effort_limited ? 1.0 : 0.0);
    rate_limited.append(drive.rate_limited ? 1.0 : 0.0);
    recorder.record(t, x, command, diagnostics, false, true);
    if (crossing && o.stop_at_limits) {
      crossed(*crossing);
      break;
    }
    if (k == o.n_samples) break;
    for (int j = 1; j <= o.substeps; ++j) {
      rk4.step(plant, x, applied, h, recorder.state);
      summary.n_rhs += 4;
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
        event("envelope", t_j);
        summary.event_signal = monitor->names()[violation->index];
        summary.event_xi = violation->xi;
        summary.event_effort_limited = drive.effort_limited;
        summary.event_rate_limited = drive.rate_limited;
        message = monitor->describe(*violation) + saturation_note(true, drive);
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
  summary.wall_time = now() - start;
  summary.t_end = recorder.last_step_time;
  return summary;
}

}  // namespace pp
