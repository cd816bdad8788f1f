// The closed loops: their options, what a run hands back, the continuous loop's right-hand
// side on its own, and the two runs.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/map.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "../continuous_loop.hpp"
#include "../physics.hpp"
#include "../run_result.hpp"
#include "../sampled_loop.hpp"
#include "callbacks.hpp"
#include "expose.hpp"

namespace pp::bindings {

using namespace nb::literals;

namespace {

// The closed loop's right-hand side on its own (pp_pin.simulation.Simulator.rhs).
struct BoundLoop {
  ControllerHandle handle;
  ClosedLoop loop;
  BoundLoop(Plant& plant, nb::handle controller, DriveCompensation* compensation, double atol)
      : handle(controller), loop(plant, *handle.controller, compensation, atol) {}
};

void expose_options(nb::module_& m) {
  nb::class_<ContinuousOptions>(m, "ContinuousOptions")
      .def(nb::init<>())
      .def_rw("horizon", &ContinuousOptions::horizon)
      .def_rw("rtol", &ContinuousOptions::rtol)
      .def_rw("atol", &ContinuousOptions::atol)
      .def_rw("output_dt", &ContinuousOptions::output_dt)
      .def_rw("max_step", &ContinuousOptions::max_step)
      .def_rw("max_speed", &ContinuousOptions::max_speed)
      .def_rw("condition_warning", &ContinuousOptions::condition_warning)
      .def_rw("max_rollbacks", &ContinuousOptions::max_rollbacks)
      .def_rw("max_retries", &ContinuousOptions::max_retries)
      .def_rw("max_steps", &ContinuousOptions::max_steps)
      .def_rw("stop_at_limits", &ContinuousOptions::stop_at_limits)
      .def_rw("torque_spacing", &ContinuousOptions::torque_spacing);
  nb::class_<SampledOptions>(m, "SampledOptions")
      .def(nb::init<>())
      .def_rw("horizon", &SampledOptions::horizon)
      .def_rw("control_period", &SampledOptions::control_period)
      .def_rw("max_physics_dt", &SampledOptions::max_physics_dt)
      .def_rw("max_speed", &SampledOptions::max_speed)
      .def_rw("condition_warning", &SampledOptions::condition_warning)
      .def_rw("stop_at_envelope", &SampledOptions::stop_at_envelope)
      .def_rw("stop_at_limits", &SampledOptions::stop_at_limits)
      .def_rw("effort", &SampledOptions::effort)
      .def_rw("rate_step", &SampledOptions::rate_step)
      .def_rw("loop_gain_warning", &SampledOptions::loop_gain_warning)
      .def_rw("loop_gain_limit", &SampledOptions::loop_gain_limit)
      .def_rw("loop_gain_every", &SampledOptions::loop_gain_every)
      .def_prop_ro("n_samples", &SampledOptions::n_samples)
      .def_prop_ro("substeps", &SampledOptions::substeps)
      .def_prop_ro("physics_dt", &SampledOptions::physics_dt);
}

void expose_result(nb::module_& m) {
  nb::class_<LoopEvent>(m, "LoopEvent")
      .def_ro("kind", &LoopEvent::kind)
      .def_ro("t", &LoopEvent::t)
      .def_ro("signal", &LoopEvent::signal)
      .def_ro("xi", &LoopEvent::xi)
      .def_ro("effort_limited", &LoopEvent::effort_limited)
      .def_ro("rate_limited", &LoopEvent::rate_limited)
      .def_ro("q", &LoopEvent::q);
  nb::class_<SampleCounts>(m, "SampleCounts")
      .def_ro("dropouts", &SampleCounts::dropouts)
      .def_ro("skipped", &SampleCounts::skipped)
      .def_ro("effort_limited", &SampleCounts::effort_limited)
      .def_ro("rate_limited", &SampleCounts::rate_limited)
      .def_ro("saturated", &SampleCounts::saturated);
  nb::class_<RunSummary>(m, "RunSummary")
      .def_ro("status", &RunSummary::status)
      .def_ro("message", &RunSummary::message)
      .def_ro("stopped_at", &RunSummary::stopped_at)
      .def_ro("t_end", &RunSummary::t_end)
      .def_ro("wall_time", &RunSummary::wall_time)
      .def_ro("n_rhs", &RunSummary::n_rhs)
      .def_ro("n_rejected", &RunSummary::n_rejected)
      .def_ro("retries", &RunSummary::retries)
      .def_ro("event", &RunSummary::event)
      .def_ro("counts", &RunSummary::counts)
      .def_ro("max_loop_gain_ratio", &RunSummary::max_loop_gain)
      .def_ro("max_loop_gain_ratio_t", &RunSummary::max_loop_gain_t);
  nb::class_<Warning>(m, "Warning")
      .def_ro("t", &Warning::t)
      .def_ro("kind", &Warning::kind)
      .def_ro("field", &Warning::field)
      .def_ro("value", &Warning::value)
      .def_ro("limit", &Warning::limit);
  nb::class_<RunResult>(m, "RunResult")
      .def_ro("summary", &RunResult::summary)
      .def_prop_ro("series_names", &RunResult::series_names)
      .def("series", &RunResult::series, "name"_a)
      .def_ro("warnings", &RunResult::warnings)
      .def_ro("min_force", &RunResult::min_force)
      .def_ro("contact_lost_at", &RunResult::contact_lost_at)
      .def_ro("last_step_time", &RunResult::last_step_time)
      .def_ro("first_violation", &RunResult::first_violation)
      .def_ro("min_margin", &RunResult::min_margin)
      .def_ro("max_xi", &RunResult::max_xi)
      .def_ro("min_xi", &RunResult::min_xi)
      .def_ro("torque_t", &RunResult::torque_t)
      .def_ro("torque_u", &RunResult::torque_u)
      .def_ro("torque_drive", &RunResult::torque_drive);
}

// A run's result; a Python controller's inadmissible-state error that ended it is raised.
RunResult finish(const RunSummary& summary, Recorder& recorder, const EnvelopeMonitor* monitor,
                 const ControllerHandle& handle) {
  if (summary.status == "controller_raised") handle.raise_pending();
  return collect(summary, recorder, monitor);
}

// MuJoCo's physics with the Python objects whose memory its addresses point into.
struct OwnedMujocoPhysics : MujocoPhysics {
  nb::object owner;  // kept alive as long as the addresses are used
  OwnedMujocoPhysics(const MujocoAddresses& addresses, nb::object owner)
      : MujocoPhysics(addresses), owner(std::move(owner)) {}
};

void expose_physics(nb::module_& m) {
  nb::class_<Physics>(m, "Physics")
      .def("reset", &Physics::reset, "x"_a)
      .def(
          "step",
          [](Physics& physics, Vec x, const Vec& u, double h) {
            physics.step(x, u, h, physics.contact_at(x));
            return x;
          },
          "x"_a, "u"_a, "h"_a)
      .def_prop_ro("evaluations", &Physics::evaluations)
      .def_prop_ro("normal_force", &Physics::normal_force);
  nb::class_<RungeKuttaPhysics, Physics>(m, "RungeKuttaPhysics")
      .def(nb::init<Plant&>(), "plant"_a, nb::keep_alive<1, 2>());
  nb::class_<MujocoAddresses>(m, "MujocoAddresses")
      .def(nb::init<>())
      .def_rw("model", &MujocoAddresses::model)
      .def_rw("data", &MujocoAddresses::data)
      .def_rw("forward", &MujocoAddresses::forward)
      .def_rw("forward_skip", &MujocoAddresses::forward_skip)
      .def_rw("integrate", &MujocoAddresses::integrate)
      .def_rw("runge_kutta", &MujocoAddresses::runge_kutta)
      .def_rw("qpos", &MujocoAddresses::qpos)
      .def_rw("qvel", &MujocoAddresses::qvel)
      .def_rw("qfrc_applied", &MujocoAddresses::qfrc_applied)
      .def_rw("sensordata", &MujocoAddresses::sensordata)
      .def_rw("qpos_index", &MujocoAddresses::qpos_index)
      .def_rw("dof_index", &MujocoAddresses::dof_index)
      .def_rw("force_index", &MujocoAddresses::force_index)
      .def_rw("hold", &MujocoAddresses::hold)
      .def_rw("timestep", &MujocoAddresses::timestep);
  nb::class_<OwnedMujocoPhysics, Physics>(m, "MujocoPhysics")
      .def(nb::init<const MujocoAddresses&, nb::object>(), "addresses"_a, "owner"_a);
}

}  // namespace

void expose_loops(nb::module_& m) {
  expose_options(m);
  expose_physics(m);
  expose_result(m);
  nb::class_<BoundLoop>(m, "ClosedLoop")
      .def(nb::init<Plant&, nb::handle, DriveCompensation*, double>(), "plant"_a,
           "controller"_a, "compensation"_a.none(), "atol"_a, nb::keep_alive<1, 2>(),
           nb::keep_alive<1, 3>(), nb::keep_alive<1, 4>())
      .def("rhs",
           [](BoundLoop& b, double t, const Vec& x) {
             Vec out;
             b.loop.rhs(t, x, out);
             return out;
           })
      .def("jacobian", [](BoundLoop& b, double t, const Vec& x) { return b.loop.jacobian(t, x); });

  m.def(
      "simulate_continuous",
      [](Plant& plant, nb::handle controller, EnvelopeMonitor* monitor,
         const ContinuousOptions& options, const Vec& x0, nb::object progress,
         DriveCompensation* compensation, JointLimits& limits) {
        ControllerHandle handle(controller);
        limits.clear();
        Recorder recorder(plant, *handle.controller, monitor, options.condition_warning,
                          "u_raw", limits);
        recorder.torque =
            std::make_unique<StepTorque>(plant, compensation, options.torque_spacing);
        recorder.compensation = compensation;
        const RunSummary summary = reraise_stop([&] {
          return simulate_continuous(plant, *handle.controller, compensation, monitor, options,
                                     x0, recorder, progress_callback(progress));
        });
        return finish(summary, recorder, monitor, handle);
      },
      "plant"_a, "controller"_a, "monitor"_a.none(), "options"_a, "x0"_a, "progress"_a.none(),
      "compensation"_a.none(), "limits"_a);

  m.def(
      "simulate_sampled",
      [](Plant& plant, nb::handle controller, EnvelopeMonitor* monitor,
         const SampledOptions& options, const ForceDraws& force, const EncoderDraws& encoders,
         const Vec& x0, nb::object reset, nb::object progress, DriveCompensation* compensation,
         JointLimits& limits, Physics* physics) {
        ControllerHandle handle(controller);
        RungeKuttaPhysics rk4(plant);  // the default: RK4 of `plant`
        limits.clear();
        Recorder recorder(plant, *handle.controller, monitor, options.condition_warning,
                          "u_command", limits);
        const Reset reset_callback = [reset](const Vec& q, const Vec& dq, double f0) {
          reset(q, dq, f0);
        };
        const RunSummary summary = reraise_stop([&] {
          return simulate_sampled(plant, physics ? *physics : rk4, *handle.controller,
                                  compensation, monitor, options,
                                  force, encoders, x0, recorder, reset_callback,
                                  progress_callback(progress));
        });
        return finish(summary, recorder, monitor, handle);
      },
      "plant"_a, "controller"_a, "monitor"_a.none(), "options"_a, "force"_a, "encoders"_a,
      "x0"_a, "reset"_a, "progress"_a.none(), "compensation"_a.none(), "limits"_a,
      "physics"_a.none() = nb::none());
}

}  // namespace pp::bindings
