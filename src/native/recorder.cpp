#include "recorder.hpp"

#include <cmath>
#include <limits>

namespace pp {

Recorder::Recorder(Plant& plant, Controller& controller, EnvelopeMonitor* monitor,
                   double condition_warning, const std::string& command, JointLimits& limits)
    : plant_(plant),
      controller_(controller),
      monitor_(monitor),
      limits_(limits),
      condition_warning_(condition_warning),
      nv_(plant.nv()) {
  const int m = monitor ? monitor->size() : 0;
  for (auto [name, width] : std::vector<std::pair<std::string, int>>{
           {"t", 1}, {"q", nv_}, {"dq", nv_}, {command, nv_}, {"p", 3}, {"f", 1}})
    rows[name].width = width;
  if (plant.has_contact()) rows["penetration"].width = 1;
  if (monitor) {
    rows["p_d"].width = 3;
    rows["f_d"].width = 1;
    for (const char* name : {"e", "rho", "xi", "lower", "upper"}) rows[name].width = m;
  }
  for (auto [name, width] : std::vector<std::pair<std::string, int>>{
           {"step_t", 1}, {"step_q", nv_}, {"step_dq", nv_}, {"step_f", 1}, {"step_xi", m}})
    steps[name].width = width;
  // the series every sample appends to (std::map keeps its elements in place)
  auto row = [this](const char* name) { return rows.count(name) ? &rows[name] : nullptr; };
  row_ = {row("t"), row("q"),   row("dq"),  row(command.c_str()), row("p"),
          row("f"), row("penetration"), row("p_d"), row("f_d"), row("e"),
          row("rho"), row("xi"),  row("lower"), row("upper"), nullptr};
  step_ = {&steps["step_t"], &steps["step_q"], &steps["step_dq"], &steps["step_f"],
           &steps["step_xi"]};
}

Series& Recorder::extra(const std::string& name, int width) {
  Series& series = rows[name];
  series.width = width;
  return series;
}

const Measurement& Recorder::measure(const Vec& x) {
  const auto q = x.head(nv_), dq = x.tail(nv_);
  state = plant_.contact_state(q, dq);
  measurement.force = plant_.has_contact() ? state.normal_force : 0.0;
  if (physics && plant_.has_contact()) {
    if (const std::optional<double> force = physics->normal_force()) measurement.force = *force;
  }
  measurement.penetration = plant_.has_contact() ? state.penetration : NAN;
  measurement.position = plant_.tip_position();
  measurement.rotation = plant_.tip_rotation();
  return measurement;
}

std::optional<Violation> Recorder::check(double t, const Vec& x) {
  measure(x);
  last_check_t_ = t;
  last_check_f_ = measurement.force;
  e.resize(0);
  if (!monitor_) return std::nullopt;
  monitor_->normalized_errors(t, measurement.position, measurement.force, measurement.rotation,
                              e, rho, xi);
  last_check_xi_ = xi;
  return monitor_->violation(t, xi);
}

const LimitCrossing* Recorder::step(double t, const Vec& x) {
  if (!last_check_t_ || *last_check_t_ != t) check(t, x);
  step_.t->append(t);
  step_.q->append(x.data());
  step_.dq->append(x.data() + nv_);
  step_.f->append(last_check_f_);
  if (monitor_) {
    step_.xi->append(last_check_xi_);
    monitor_->check(t, last_check_xi_, false);
  }
  contact(t, last_check_f_);
  last_step_time = t;
  const LimitCrossing* crossing = limits_.check_state(t, x.head(nv_), x.tail(nv_));
  if (torque) {
    torque->push(t, x.head(nv_), x.tail(nv_), known_);
    const LimitCrossing* effort = check_torques();
    crossing = effort ? effort : crossing;
  }
  return crossing;
}

const LimitCrossing* Recorder::finish_torque() {
  if (!torque) return nullptr;
  torque->finish(known_);
  return check_torques();
}

const LimitCrossing* Recorder::check_torques() {
  const LimitCrossing* found = nullptr;
  for (long i : known_) {
    const LimitCrossing* crossing = limits_.check_torque(torque->t[i], torque->u[i]);
    found = crossing ? crossing : found;
  }
  return found;
}

void Recorder::contact(double t, double f) {
  if (!plant_.has_contact()) return;
  min_force = std::min(min_force, f);
  if (f <= 0 && !contact_lost_at) contact_lost_at = t;
}

void Recorder::sample(double t, const Vec& x) {
  measure(x);
  u_.resize(nv_);
  const ControlVerdict verdict =
      controller_.torque(t, x.head(nv_), x.tail(nv_), measurement.force, u_);
  if (verdict.kind != ControlVerdict::kOk) {
    u_.setConstant(NAN);  // reported: metrics["n_samples_outside_domain"]
  }
  controller_.diagnostics(diagnostics_);
  if (!row_.drive) row_.drive = &extra("u_drive", nv_);
  if (compensation) {
    row_.drive->append(compensation->torque(x.head(nv_), x.tail(nv_)));
  } else {
    row_.drive->append(Vec(Vec::Zero(nv_)));
  }
  record(t, x, u_, diagnostics_, true, false);
}

void Recorder::record(double t, const Vec& x, const Vec& u,
                      const std::vector<double>& diagnostics, bool interpolated,
                      bool use_errors) {
  const Measurement& m = measurement;
  if (!named_) {  // the controller has been evaluated: its diagnostics are known
    diagnostic_names = controller_.diagnostic_names();
    for (const std::string& name : diagnostic_names) rows[name].width = 1;
    named_ = true;
  }
  row_.t->append(t);
  row_.q->append(x.data());
  row_.dq->append(x.data() + nv_);
  row_.u->append(u);
  row_.p->append(m.position);
  row_.f->append(m.force);
  const bool finite = u.allFinite();
  for (size_t i = 0; i < diagnostic_names.size(); ++i) {
    const double value = finite && i < diagnostics.size() ? diagnostics[i] : NAN;
    if (finite && diagnostic_names[i] == "condition_number") watch_condition(t, value);
    rows[diagnostic_names[i]].append(value);
  }
  if (plant_.has_contact()) row_.penetration->append(m.penetration);
  if (monitor_) {
    monitor_->task().references(t, position_ref_, force_ref_);
    row_.p_d->append(position_ref_.row(0).transpose().eval());
    row_.f_d->append(force_ref_(0, 0));
    if (use_errors) {
      sample_e_ = e;
      sample_rho_ = rho;
      sample_xi_ = xi;
    } else {
      monitor_->normalized_errors(t, m.position, m.force, m.rotation, sample_e_, sample_rho_,
                                  sample_xi_);
    }
    row_.e->append(sample_e_);
    row_.rho->append(sample_rho_);
    row_.xi->append(sample_xi_);
    Series& lower = *row_.lower;
    Series& upper = *row_.upper;
    for (int i = 0; i < monitor_->size(); ++i) {
      lower.append(monitor_->lower(i) * sample_rho_[i]);
      upper.append(monitor_->upper(i) * sample_rho_[i]);
    }
    if (interpolated) monitor_->check(t, sample_xi_, true);
  }
  if (interpolated) contact(t, m.force);
}

void Recorder::watch_condition(double t, double condition) {
  const bool ill = !(condition < condition_warning_);
  if (ill && !ill_conditioned_)
    warnings.push_back({t, "ill_conditioned", "condition_number", condition, condition_warning_});
  ill_conditioned_ = ill;
}

}  // namespace pp
