#include "continuous_loop.hpp"

#include <cmath>

#include "radau.hpp"

namespace pp {
namespace {

// "1.5, 2.25": times [s] for a message.
std::string join(const std::vector<double>& times) {
  std::string text;
  for (const double t : times) text += (text.empty() ? "" : ", ") + format("%.6g", t);
  return text;
}

}  // namespace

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
  std::string& status = summary.status;
  std::string& message = summary.message;
  std::optional<Radau> started;
  try {  // the Jacobian at t = 0
    started.emplace([&](double t, const Vec& x, Vec& out) { loop.rhs(t, x, out); },
                    [&](double t, const Vec& x) { return loop.jacobian(t, x); }, 0.0, x0,
                    o.horizon, o.rtol, o.atol, o.max_step, o.max_retries);
  } catch (const FloatingPointError& exc) {  // the closed loop is not finite at t = 0
    status = "solver_failed";
    message = exc.what();
    recorder.finish_torque();
    summary.wall_time = now() - start;
    summary.n_rhs = loop.n_rhs;
    summary.n_rejected = loop.n_rejected;
    return summary;  // t_end = 0, the record of t = 0 kept
  }
  Radau& solver = *started;
  size_t next_grid = 1;
  int rollbacks = 0;
  long accepted = 0;
  while (solver.s.status == Radau::kRunning) {
    if (accepted == o.max_steps) {
      status = "solver_failed";
      message = format(
          "Radau took %ld steps by t = %.6g s, the most a run may take: the closed loop is too "
          "stiff or too fast for this horizon",
          accepted, solver.s.t);
      break;
    }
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
      const bool underflow = failure.find("step size") != std::string::npos;
      status = underflow ? "step_size_underflow" : "solver_failed";
      message = underflow && !solver.retries.empty()
                    ? format("step size underflow at t = %.6g s after %zu retries from t = %s "
                             "s: %s",
                             solver.s.t, solver.retries.size(),
                             join(solver.retries).c_str(), failure.c_str())
                    : format("Radau stopped at t = %.6g s: %s", solver.s.t, failure.c_str());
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
    ++accepted;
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
      message = violation->describe();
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
  summary.retries = solver.retries;
  return summary;
}

}  // namespace pp
