// Python bindings of pp_pin's compiled core (pp_pin._native).
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include "contact.hpp"
#include "envelope.hpp"
#include "limits.hpp"
#include "monitor.hpp"
#include "plant.hpp"
#include "prescribed_performance.hpp"
#include "radau.hpp"
#include "recorder.hpp"
#include "sensors.hpp"
#include "references.hpp"
#include "dynamics.hpp"
#include "simulation.hpp"
#include "step_torque.hpp"
#include "task.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace pp;

namespace {

using Ref = Eigen::Ref<const Eigen::VectorXd>;
using MatRef = Eigen::Ref<const Eigen::MatrixXd>;

// A pp_pin.control.Controller written in Python, called from the compiled loops.
class PythonController : public Controller {
 public:
  PythonController(nb::object controller, nb::object errors)
      : controller_(std::move(controller)),
        outside_(errors.attr("OutsideDomainError")),
        singular_(errors.attr("SingularJacobianError")),
        inadmissible_(errors.attr("InadmissibleStateError")) {}
  ControlVerdict torque(double t, CRef q, CRef dq, double f, Vec& u) override {
    ControlVerdict verdict;
    try {
      u = nb::cast<Vec>(controller_.attr("torque")(t, Vec(q), Vec(dq), f));
    } catch (nb::python_error& error) {
      if (error.matches(outside_)) {
        verdict.kind = ControlVerdict::kOutsideDomain;
        verdict.signal = nb::cast<std::string>(error.value().attr("signal"));
        verdict.xi = nb::cast<double>(error.value().attr("xi"));
      } else if (error.matches(singular_)) {
        verdict.kind = ControlVerdict::kSingular;
      } else if (error.matches(inadmissible_)) {
        verdict.kind = ControlVerdict::kInadmissible;
      } else {
        throw;
      }
      verdict.message = nb::cast<std::string>(nb::str(error.value()));
      pending = nb::borrow(error.value());
    }
    return verdict;
  }
  bool velocity_gain(Mat& K) override {
    nb::object gain = controller_.attr("velocity_gain")();
    if (gain.is_none()) return false;
    K = nb::cast<Mat>(gain);
    return true;
  }
  const std::vector<std::string>& diagnostic_names() const override { return names_; }
  // the names are those of the first call (a controller's diagnostics are known once it ran)
  void diagnostics(std::vector<double>& values) override {
    nb::dict diagnostics = nb::cast<nb::dict>(controller_.attr("diagnostics")());
    if (!named_) {
      for (auto item : diagnostics) names_.push_back(nb::cast<std::string>(item.first));
      named_ = true;
    }
    values.clear();
    for (const std::string& name : names_)
      values.push_back(diagnostics.contains(name.c_str())
                           ? nb::cast<double>(diagnostics[name.c_str()])
                           : NAN);
  }
  nb::object pending = nb::none();  // the last inadmissible-state exception

 private:
  nb::object controller_, outside_, singular_, inadmissible_;
  std::vector<std::string> names_;
  bool named_ = false;
};

// The compiled controller, or a Python one behind an adapter.
struct ControllerHandle {
  Controller* controller = nullptr;
  std::unique_ptr<PythonController> adapter;
  ControllerHandle(nb::handle object, nb::handle errors) {
    PrescribedPerformance* native = nullptr;
    if (nb::try_cast<PrescribedPerformance*>(object, native) && native) {
      controller = native;
    } else {
      adapter = std::make_unique<PythonController>(nb::borrow(object), nb::borrow(errors));
      controller = adapter.get();
    }
  }
  nb::object pending() const { return adapter ? adapter->pending : nb::none(); }
};

// The closed loop's right-hand side on its own (pp_pin.simulation.Simulator.rhs).
struct BoundLoop {
  ControllerHandle handle;
  ClosedLoop loop;
  BoundLoop(Plant& plant, nb::handle controller, nb::handle errors,
            DriveCompensation* compensation, double atol)
      : handle(controller, errors), loop(plant, *handle.controller, compensation, atol) {}
};

nb::dict series_dict(const std::map<std::string, Series>& series) {
  nb::dict out;
  for (const auto& [name, s] : series) {
    const long rows = s.width ? static_cast<long>(s.data.size()) / s.width : 0;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> array(rows, s.width);
    if (rows) std::copy(s.data.begin(), s.data.end(), array.data());
    out[name.c_str()] = nb::cast(std::move(array));
  }
  return out;
}

nb::object violation_dict(const std::optional<Violation>& v, const EnvelopeMonitor& monitor) {
  if (!v) return nb::none();
  nb::dict out;
  out["t"] = v->t;
  out["signal"] = monitor.names()[v->index];
  out["xi"] = v->xi;
  out["lower"] = v->lower;
  out["upper"] = v->upper;
  out["interpolated"] = v->interpolated;
  return out;
}

// (kind, t, joint index, value, limit), or None
nb::object crossing_tuple(const LimitCrossing* c) {
  if (!c) return nb::none();
  return nb::make_tuple(c->kind, c->t, c->joint, c->value, c->limit);
}

// Rows of a list of vectors of one width.
Mat stacked(const std::vector<Vec>& rows, long width) {
  Mat out(static_cast<long>(rows.size()), width);
  for (size_t i = 0; i < rows.size(); ++i) out.row(static_cast<long>(i)) = rows[i].transpose();
  return out;
}

nb::dict run_output(const RunSummary& summary, const Recorder& recorder,
                    const EnvelopeMonitor* monitor, const ControllerHandle& handle) {
  nb::dict out;
  out["stopped_at"] = summary.stopped_at ? nb::cast(*summary.stopped_at) : nb::none();
  if (recorder.torque) {  // continuous time: the motor torque at the steps (none before 2)
    const StepTorque& torque = *recorder.torque;
    const bool known = torque.t.size() >= 2;
    const long nv = static_cast<long>(recorder.rows.at("q").width);
    out["consistent_t"] = known ? Vec(Eigen::Map<const Vec>(torque.t.data(), torque.t.size()))
                                : Vec(0);
    out["consistent_u"] = known ? stacked(torque.u, nv) : Mat(0, nv);
    out["consistent_drive"] = known ? stacked(torque.drive, nv) : Mat(0, nv);
  }
  out["status"] = summary.status;
  out["message"] = summary.message;
  out["t_end"] = summary.t_end;
  out["wall_time"] = summary.wall_time;
  out["n_rhs"] = summary.n_rhs;
  out["n_rejected"] = summary.n_rejected;
  out["rows"] = series_dict(recorder.rows);
  out["steps"] = series_dict(recorder.steps);
  out["min_force"] = recorder.min_force;
  out["contact_lost_at"] = recorder.contact_lost_at ? nb::cast(*recorder.contact_lost_at)
                                                    : nb::none();
  out["last_step_time"] = recorder.last_step_time;
  nb::list warnings;
  for (const Warning& w : recorder.warnings) {
    nb::dict entry;
    entry["t"] = w.t;
    entry["kind"] = w.kind;
    entry[w.field.c_str()] = w.value;
    entry["limit"] = w.limit;
    warnings.append(entry);
  }
  out["warnings"] = warnings;
  if (monitor) {
    out["first_violation"] = violation_dict(monitor->first_violation, *monitor);
    out["min_margin"] = monitor->min_margin;
    out["max_xi"] = monitor->max_xi;
    out["min_xi"] = monitor->min_xi;
  }
  if (summary.event_kind) {
    nb::dict event;
    event["kind"] = *summary.event_kind;
    event["t"] = summary.event_t;
    if (summary.event_signal) {
      event["signal"] = *summary.event_signal;
      event["xi"] = summary.event_xi;
      event["effort_limited"] = summary.event_effort_limited;
      event["rate_limited"] = summary.event_rate_limited;
    }
    if (summary.event_q.size()) event["q"] = summary.event_q;
    out["event"] = event;
  } else {
    out["event"] = nb::none();
  }
  nb::dict counts;
  counts["dropouts"] = summary.dropouts;
  counts["skipped"] = summary.skipped;
  counts["effort_limited"] = summary.effort_limited;
  counts["rate_limited"] = summary.rate_limited;
  counts["saturated"] = summary.saturated;
  out["counts"] = counts;
  out["max_loop_gain_ratio"] = summary.max_loop_gain;
  out["max_loop_gain_ratio_t"] = summary.max_loop_gain_t;
  out["pending"] = handle.pending();
  return out;
}

ForceSensorSettings force_settings(nb::dict d) {
  ForceSensorSettings s;
  s.noise_std = nb::cast<double>(d["noise_std"]);
  s.bias = nb::cast<double>(d["bias"]);
  s.range = nb::cast<double>(d["range"]);
  s.gain = nb::cast<double>(d["gain"]);
  s.latency = nb::cast<int>(d["latency"]);
  s.dropout_probability = nb::cast<double>(d["dropout_probability"]);
  return s;
}

EncoderSettings encoder_settings(nb::dict d) {
  EncoderSettings s;
  s.resolution = nb::cast<double>(d["resolution"]);
  s.noise_std = nb::cast<double>(d["noise_std"]);
  s.velocity_noise_std = nb::cast<double>(d["velocity_noise_std"]);
  s.difference = nb::cast<bool>(d["difference"]);
  return s;
}

Progress progress_callback(nb::object progress) {
  if (progress.is_none()) return {};
  return [progress](double t) { progress(t); };
}

}  // namespace

NB_MODULE(_native, m) {
  m.doc() = "pp_pin's compiled core: Pinocchio's C++ for the arm, the controller and the loops";
  m.attr("pinocchio_version") = PP_PIN_PINOCCHIO_VERSION;  // the libpinocchio it was built on
  nb::exception<FloatingPointError>(m, "NativeFloatingPointError", PyExc_FloatingPointError);

  nb::class_<JointDescription>(m, "JointDescription")
      .def(nb::init<>())
      .def_rw("type", &JointDescription::type)
      .def_rw("name", &JointDescription::name)
      .def_rw("parent", &JointDescription::parent)
      .def_rw("rotation", &JointDescription::rotation)
      .def_rw("translation", &JointDescription::translation)
      .def_rw("axis", &JointDescription::axis)
      .def_rw("mass", &JointDescription::mass)
      .def_rw("lever", &JointDescription::lever)
      .def_rw("rotational", &JointDescription::rotational);
  nb::class_<ModelDescription>(m, "ModelDescription")
      .def(nb::init<>())
      .def_rw("joints", &ModelDescription::joints)
      .def_rw("armature", &ModelDescription::armature)
      .def_rw("gravity", &ModelDescription::gravity)
      .def_rw("tip_parent", &ModelDescription::tip_parent)
      .def_rw("tip_rotation", &ModelDescription::tip_rotation)
      .def_rw("tip_translation", &ModelDescription::tip_translation)
      .def("has_dynamic_parameters",
           [](const ModelDescription& d) { return has_dynamic_parameters(d); });

  nb::class_<Kinematics>(m, "Kinematics")
      .def(nb::init<const ModelDescription&>())
      .def_prop_ro("nq", &Kinematics::nq)
      .def_prop_ro("nv", &Kinematics::nv)
      .def("evaluate",
           [](Kinematics& k, Ref q, Ref dq) {
             const TipKinematics& tip = k.evaluate(q, dq);
             return nb::make_tuple(Vec3(tip.position), Mat3(tip.rotation), Mat(tip.jacobian),
                                   Mat(tip.jacobian_dot));
           })
      .def("tip_position", [](Kinematics& k, Ref q) { return k.tip_position(q); })
      .def("bias_acceleration",
           [](Kinematics& k, Ref q, Ref dq) { return Vec(k.bias_acceleration(q, dq)); });
  m.def("trap_plant", &trap_plant, "While enabled, every compiled plant entry point raises.");
  nb::class_<Dynamics>(m, "Dynamics")
      .def(nb::init<const ModelDescription&>())
      .def_prop_ro("nv", &Dynamics::nv);
  nb::class_<DriveCompensation>(m, "Compensation")
      .def(nb::init<const ModelDescription&, const Vec&, bool, bool, double>(), "model"_a,
           "coulomb"_a, "gravity"_a, "friction"_a, "friction_velocity"_a)
      .def("torque", [](DriveCompensation& c, Ref q, Ref dq) { return Vec(c.torque(q, dq)); });
  nb::class_<JointLimits>(m, "JointLimits")
      .def(nb::init<const Vec&, const Vec&, const Vec&, const Vec&, double>(), "lower"_a,
           "upper"_a, "velocity"_a, "effort"_a, "startup_window"_a)
      .def("check_state",
           [](JointLimits& l, double t, Ref q, Ref dq) {
             return crossing_tuple(l.check_state(t, q, dq));
           })
      .def("check_torque",
           [](JointLimits& l, double t, Ref u) { return crossing_tuple(l.check_torque(t, u)); })
      .def("clear", &JointLimits::clear)
      .def_prop_ro("crossings", [](const JointLimits& l) {
        nb::list out;
        for (const LimitCrossing& c : l.crossings) out.append(crossing_tuple(&c));
        return out;
      });

  m.def("log3", &log3);
  m.def("jlog3", [](const Mat3& R, const Vec3& r) { return jlog3_series(R, r); });
  m.def("jlog3_derivative", [](const Mat3& R, const Vec3& v, const Vec3& r, const Mat3& jlog) {
    return jlog3_derivative(R, v, r, jlog);
  });

  // rho(t) for times t (n) and envelopes (k): three (n, k) arrays
  m.def("performance", [](Ref t, Ref rho0, Ref rho_inf, Ref decay) {
    const long n = t.size(), k = rho0.size();
    Mat rho(n, k), rate(n, k), acceleration(n, k);
    for (long i = 0; i < n; ++i)
      for (long j = 0; j < k; ++j)
        performance(t[i], rho0[j], rho_inf[j], decay[j], rho(i, j), rate(i, j),
                    acceleration(i, j));
    return nb::make_tuple(rho, rate, acceleration);
  });
  m.def("transformation", [](Ref xi, Ref lower, Ref upper, Ref scale) {
    const long k = xi.size();
    Vec T(k), dT(k), ddT(k);
    for (long j = 0; j < k; ++j) transformation(xi[j], lower[j], upper[j], scale[j], T[j], dT[j], ddT[j]);
    return nb::make_tuple(T, dT, ddT);
  });

  nb::class_<Reference>(m, "Reference")
      .def_prop_ro("dim", &Reference::dim)
      .def("evaluate",
           [](const Reference& r, double t) {
             ReferenceRows out;
             r.evaluate(t, out);
             return Mat(out);
           })
      // the values at times t (n): an (n, dim) array
      .def("sample", [](const Reference& r, Ref times) {
        ReferenceRows out;
        Mat values(times.size(), r.dim());
        for (long i = 0; i < times.size(); ++i) {
          r.evaluate(times[i], out);
          values.row(i) = out.row(0);
        }
        return values;
      });
  nb::class_<Constant, Reference>(m, "Constant").def(nb::init<const Vec&>());
  nb::class_<Sinusoid, Reference>(m, "Sinusoid")
      .def(nb::init<const Vec&, const Vec&, double, double>());
  nb::class_<Circle, Reference>(m, "Circle")
      .def(nb::init<const Vec3&, double, double, double, const Vec3&, const Vec3&, double>());
  nb::class_<MinimumJerkRamp, Reference>(m, "MinimumJerkRamp")
      .def(nb::init<const Vec&, const Vec&, double, double>());
  nb::class_<Piecewise, Reference>(m, "Piecewise")
      .def(nb::init<const std::vector<double>&, const Mat&>());
  nb::class_<Shifted, Reference>(m, "Shifted")
      .def(nb::init<std::shared_ptr<const Reference>, const Vec&>());
  nb::class_<CallbackReference, Reference>(m, "CallbackReference")
      .def("__init__", [](CallbackReference* self, int dim, nb::object evaluate) {
        new (self) CallbackReference(dim, [evaluate, dim](double t, ReferenceRows& out) {
          const Mat rows = nb::cast<Mat>(evaluate(t));
          if (rows.rows() != 3 || rows.cols() != dim)
            throw std::invalid_argument("a trajectory's evaluate(t) must return 3 rows of dim");
          out = rows;
        });
      });

  m.def("orientation_jacobians",
        [](const Mat3& target, std::vector<int> rows, const Mat3& rotation, const Mat& Jw,
           const Mat& dJw, Ref dq) {
          const OrientationTarget orientation{target, std::move(rows)};
          Vec e;
          Mat J, dJ;
          orientation.jacobians(rotation, Jw, dJw, dq, e, J, dJ);
          return nb::make_tuple(e, J, dJ);
        });
  m.def("pseudo_inverse", [](const Mat& J, double lambda, const Mat& JJt) {
    Mat J_pinv, W;
    const bool invertible = pseudo_inverse(J, lambda, JJt, J_pinv, W);
    return nb::make_tuple(J_pinv, W, invertible);
  });
  m.def("pseudo_inverse_rate", &pseudo_inverse_rate);

  nb::class_<ForceChannel>(m, "ForceChannel")
      .def("__init__", [](ForceChannel* self, nb::dict settings, double f0) {
        new (self) ForceChannel(force_settings(settings), f0);
      })
      .def("read", [](ForceChannel& c, double f, double normal, double uniform) {
        const ForceReading r = c.read(f, normal, uniform);
        return nb::make_tuple(r.value, r.valid, r.saturated);
      });
  nb::class_<EncoderChannel>(m, "EncoderChannel")
      .def("__init__", [](EncoderChannel* self, nb::dict settings, double period) {
        new (self) EncoderChannel(encoder_settings(settings), period);
      })
      .def("read", [](EncoderChannel& c, Ref q, Ref dq, Ref noise) {
        Vec q_m, dq_m;
        c.read(q, dq, noise, q_m, dq_m);
        return nb::make_tuple(q_m, dq_m);
      });
  nb::class_<Drive>(m, "Drive")
      .def(nb::init<const Vec&, const Vec&>())
      .def("apply", [](Drive& d, Ref command) {
        const Vec u = d.apply(command);
        return nb::make_tuple(u, d.effort_limited, d.rate_limited);
      });

  // The integrator on its own (tests compare it with scipy.integrate.Radau).
  nb::class_<Radau>(m, "Radau")
      .def("__init__",
           [](Radau* self, nb::object fun, nb::object jac, double t0, const Vec& y0,
              double t_bound, double rtol, double atol, double max_step) {
             new (self) Radau(
                 [fun](double t, const Vec& y, Vec& out) { out = nb::cast<Vec>(fun(t, y)); },
                 [jac](double t, const Vec& y) { return nb::cast<Mat>(jac(t, y)); }, t0, y0,
                 t_bound, rtol, atol, max_step);
           })
      .def("step", &Radau::step)
      .def("dense", &Radau::dense)
      .def_prop_ro("t", [](const Radau& r) { return r.s.t; })
      .def_prop_ro("y", [](const Radau& r) { return r.s.y; })
      .def_prop_ro("status", [](const Radau& r) {
        return r.s.status == Radau::kRunning ? "running"
               : r.s.status == Radau::kFinished ? "finished"
                                                 : "failed";
      })
      .def_ro("nfev", &Radau::nfev)
      .def_ro("njev", &Radau::njev)
      .def_ro("nlu", &Radau::nlu);

  nb::class_<Task>(m, "Task")
      .def("__init__",
           [](Task* self, const Eigen::Matrix<double, 3, 2>& basis, const Vec3& normal,
              std::shared_ptr<const Reference> position, std::shared_ptr<const Reference> force,
              std::optional<Mat3> rotation, std::vector<int> rows) {
             std::vector<OrientationTarget> orientation;
             if (rotation) orientation.push_back({*rotation, std::move(rows)});
             new (self) Task(basis, normal, std::move(position), std::move(force),
                             std::move(orientation));
           })
      .def_prop_ro("size", &Task::size)
      .def("errors",
           [](const Task& task, double t, const Vec3& p, double f, const Mat3& rotation) {
             Vec e;
             task.errors(t, p, f, rotation, e);
             return e;
           })
      .def("orientation_jacobians", [](const Task& task, const Mat3& rotation, const Mat& Jw,
                                       const Mat& dJw, Ref dq) {
        Vec e;
        Mat J, dJ;
        task.orientation()->jacobians(rotation, Jw, dJw, dq, e, J, dJ);
        return nb::make_tuple(e, J, dJ);
      });

  nb::class_<PrescribedPerformance>(m, "PrescribedPerformance")
      .def("__init__",
           [](PrescribedPerformance* self, std::shared_ptr<Kinematics> kinematics,
              std::shared_ptr<const Task> task, const Vec& parameters, const Vec& damping,
              std::vector<std::string> names) {
             PPCGains g;
             g.alpha = parameters[0];
             g.beta = parameters[1];
             g.zeta_f = parameters[2];
             g.zeta_r = parameters[3];
             g.jacobian_damping = parameters[4];
             g.force_rate_floor = parameters[5];
             g.saturation_margin = parameters[6];
             g.damping = damping;
             new (self) PrescribedPerformance(std::move(kinematics), std::move(task), g,
                                              std::move(names));
           })
      .def("set_envelopes", &PrescribedPerformance::set_envelopes)
      .def("evaluate", [](PrescribedPerformance& c, double t, Ref q, Ref dq,
                          double f) { return c.evaluate(t, q, dq, f); })
      // u, or None when the evaluation failed (see `evaluate`)
      .def("torque",
           [](PrescribedPerformance& c, double t, Ref q, Ref dq, double f) -> nb::object {
             if (c.evaluate(t, q, dq, f) != -1) return nb::none();
             return nb::cast(c.u);
           })
      .def("signals",
           [](const PrescribedPerformance& c) {
             return nb::make_tuple(c.e, c.rho, c.xi, c.eps, c.v_r, c.f_r, c.dq_r, c.ddq_rk,
                                   c.dpf_df, c.s_q, c.robust_gain, c.u, c.condition);
           })
      .def_ro("xi", &PrescribedPerformance::xi)
      .def_ro("robust_gain", &PrescribedPerformance::robust_gain)
      .def_ro("condition", &PrescribedPerformance::condition)
      .def_prop_ro("saturated", [](const PrescribedPerformance& c) {
        return __builtin_popcount(c.clipped);
      });

  nb::class_<NormalForceLaw>(m, "NormalForceLaw")
      .def("force", &NormalForceLaw::force, "chi"_a, "chi_dot"_a = 0.0);
  nb::class_<PowerLaw, NormalForceLaw>(m, "PowerLaw").def(nb::init<double, double>());
  nb::class_<HuntCrossley, NormalForceLaw>(m, "HuntCrossley")
      .def(nb::init<double, double, double>());
  nb::class_<CallbackNormalForceLaw, NormalForceLaw>(m, "CallbackNormalForceLaw")
      .def("__init__", [](CallbackNormalForceLaw* self, nb::object force) {
        new (self) CallbackNormalForceLaw([force](double chi, double chi_dot) {
          return nb::cast<double>(force(chi, chi_dot));
        });
      });
  nb::class_<FrictionLaw>(m, "FrictionLaw").def("force", &FrictionLaw::force);
  nb::class_<CoulombFriction, FrictionLaw>(m, "CoulombFriction").def(nb::init<double, double>());
  nb::class_<ViscousFriction, FrictionLaw>(m, "ViscousFriction").def(nb::init<double>());
  nb::class_<CallbackFrictionLaw, FrictionLaw>(m, "CallbackFrictionLaw")
      .def("__init__", [](CallbackFrictionLaw* self, nb::object force) {
        new (self) CallbackFrictionLaw([force](double f, const Vec3& slip) {
          return nb::cast<Vec3>(force(f, Vec3(slip)));
        });
      });
  nb::class_<ContactModel>(m, "ContactModel")
      .def(nb::init<const Vec3&, const Vec3&, double, std::shared_ptr<const NormalForceLaw>,
                    std::shared_ptr<const FrictionLaw>>(),
           "point"_a, "normal"_a, "tip_radius"_a, "normal_law"_a, "friction"_a.none())
      .def("evaluate", [](const ContactModel& c, const Vec3& p, const Vec3& v, const Vec3& w) {
        const ContactState s = c.evaluate(p, v, w);
        return nb::make_tuple(s.penetration, s.penetration_rate, s.normal_force, s.force,
                              s.point);
      });

  nb::class_<Plant>(m, "Plant")
      .def(nb::init<std::shared_ptr<Dynamics>, std::shared_ptr<const ContactModel>, const Vec&,
                    const Vec&, double>(),
           "dynamics"_a, "contact"_a.none(), "joint_damping"_a, "joint_friction"_a,
           "friction_velocity"_a)
      .def("mass_matrix", [](Plant& p, Ref q) { return Mat(p.dynamics().mass_matrix(q)); })
      // (penetration, rate, normal force, force, point, tip position, tip rotation)
      .def("contact_state",
           [](Plant& p, Ref q, Ref dq) {
             const ContactState& s = p.contact_state(q, dq);
             return nb::make_tuple(s.penetration, s.penetration_rate, s.normal_force, s.force,
                                   s.point, p.tip_position(), p.tip_rotation());
           })
      .def("acceleration",
           [](Plant& p, Ref q, Ref dq, Ref u, double normal_force, const Vec3& force,
              const Vec3& point) {
             ContactState s;
             s.normal_force = normal_force;
             s.force = force;
             s.point = point;
             return Vec(p.acceleration(q, dq, u, s));
           })
      .def("inverse_dynamics", [](Plant& p, MatRef q, MatRef dq, MatRef ddq) {
        // one row per sample
        Mat out(q.rows(), q.cols());
        for (long i = 0; i < q.rows(); ++i)
          out.row(i) = p.inverse_dynamics(q.row(i).transpose(), dq.row(i).transpose(),
                                          ddq.row(i).transpose())
                           .transpose();
        return out;
      });

  nb::class_<EnvelopeMonitor>(m, "EnvelopeMonitor")
      .def(nb::init<std::shared_ptr<const Task>, const Mat&, std::vector<std::string>>())
      .def("normalized_errors",
           [](const EnvelopeMonitor& mon, double t, const Vec3& p, double f, const Mat3& R) {
             Vec e, rho, xi;
             mon.normalized_errors(t, p, f, R, e, rho, xi);
             return nb::make_tuple(e, rho, xi);
           })
      .def("violation", [](const EnvelopeMonitor& mon, double t, const Vec& xi) {
        return violation_dict(mon.violation(t, xi), mon);
      })
      .def("check", [](EnvelopeMonitor& mon, double t, const Vec& xi, bool interpolated) {
        return violation_dict(mon.check(t, xi, interpolated), mon);
      })
      .def_prop_ro("first_violation", [](const EnvelopeMonitor& mon) {
        return violation_dict(mon.first_violation, mon);
      })
      .def_ro("min_margin", &EnvelopeMonitor::min_margin)
      .def_ro("max_xi", &EnvelopeMonitor::max_xi)
      .def_ro("min_xi", &EnvelopeMonitor::min_xi);

  nb::class_<StepTorque>(m, "StepTorque")
      .def(nb::init<const Plant&, DriveCompensation*, double>(), "plant"_a,
           "compensation"_a.none(), "spacing"_a, nb::keep_alive<1, 3>())
      .def("push",
           [](StepTorque& s, double t, Ref q, Ref dq) {
             std::vector<long> known;
             s.push(t, q, dq, known);
             return known;
           })
      .def("finish",
           [](StepTorque& s) {
             std::vector<long> known;
             s.finish(known);
             return known;
           })
      .def_ro("t", &StepTorque::t)
      .def_ro("u", &StepTorque::u);

  nb::class_<BoundLoop>(m, "ClosedLoop")
      .def("__init__",
           [](BoundLoop* self, Plant& plant, nb::handle controller, nb::handle errors,
              DriveCompensation* compensation, double atol) {
             new (self) BoundLoop(plant, controller, errors, compensation, atol);
           },
           "plant"_a, "controller"_a, "errors"_a, "compensation"_a.none(), "atol"_a,
           nb::keep_alive<1, 2>(), nb::keep_alive<1, 3>(), nb::keep_alive<1, 5>())
      .def("rhs",
           [](BoundLoop& b, double t, const Vec& x) {
             Vec out;
             b.loop.rhs(t, x, out);
             return out;
           })
      .def("jacobian", [](BoundLoop& b, double t, const Vec& x) { return b.loop.jacobian(t, x); });

  m.def(
      "simulate_continuous",
      [](Plant& plant, nb::handle controller, nb::handle errors, EnvelopeMonitor* monitor,
         nb::dict options, const Vec& x0, nb::object progress, DriveCompensation* compensation,
         JointLimits& limits) {
        ControllerHandle handle(controller, errors);
        ContinuousOptions o;
        o.horizon = nb::cast<double>(options["horizon"]);
        o.rtol = nb::cast<double>(options["rtol"]);
        o.atol = nb::cast<double>(options["atol"]);
        o.output_dt = nb::cast<double>(options["output_dt"]);
        o.max_step = nb::cast<double>(options["max_step"]);
        o.max_speed = nb::cast<double>(options["max_speed"]);
        o.max_rollbacks = nb::cast<int>(options["max_rollbacks"]);
        o.condition_warning = nb::cast<double>(options["condition_warning"]);
        o.stop_at_limits = nb::cast<bool>(options["stop_at_limits"]);
        limits.clear();
        Recorder recorder(plant, *handle.controller, monitor, o.condition_warning, "u_raw",
                          limits);
        recorder.torque = std::make_unique<StepTorque>(plant, compensation,
                                                       nb::cast<double>(options["spacing"]));
        recorder.compensation = compensation;
        const RunSummary summary =
            simulate_continuous(plant, *handle.controller, compensation, monitor, o, x0,
                                recorder, progress_callback(progress));
        return run_output(summary, recorder, monitor, handle);
      },
      "plant"_a, "controller"_a, "errors"_a, "monitor"_a.none(), "options"_a, "x0"_a,
      "progress"_a.none(), "compensation"_a.none(), "limits"_a);

  m.def(
      "simulate_sampled",
      [](Plant& plant, nb::handle controller, nb::handle errors, EnvelopeMonitor* monitor,
         nb::dict options, nb::dict force, nb::dict encoders, const Vec& x0, nb::object reset,
         nb::object progress, DriveCompensation* compensation, JointLimits& limits) {
        ControllerHandle handle(controller, errors);
        SampledOptions o;
        o.horizon = nb::cast<double>(options["horizon"]);
        o.control_period = nb::cast<double>(options["control_period"]);
        o.physics_dt = nb::cast<double>(options["physics_dt"]);
        o.max_speed = nb::cast<double>(options["max_speed"]);
        o.condition_warning = nb::cast<double>(options["condition_warning"]);
        o.n_samples = nb::cast<long>(options["n_samples"]);
        o.substeps = nb::cast<int>(options["substeps"]);
        o.stop_at_envelope = nb::cast<bool>(options["stop_at_envelope"]);
        o.stop_at_limits = nb::cast<bool>(options["stop_at_limits"]);
        o.effort = nb::cast<Vec>(options["effort"]);
        o.rate_step = nb::cast<Vec>(options["rate_step"]);
        o.loop_gain_warning = nb::cast<double>(options["loop_gain_warning"]);
        o.loop_gain_limit = nb::cast<double>(options["loop_gain_limit"]);
        o.loop_gain_every = nb::cast<int>(options["loop_gain_every"]);
        ForceDraws f;
        f.settings = force_settings(force);
        f.dropout_policy = nb::cast<int>(force["dropout_policy"]);
        f.normals = nb::cast<Vec>(force["normals"]);
        f.uniforms = nb::cast<Vec>(force["uniforms"]);
        EncoderDraws e;
        e.settings = encoder_settings(encoders);
        e.normals = nb::cast<Mat>(encoders["normals"]);
        if (f.normals.size() <= o.n_samples || f.uniforms.size() <= o.n_samples ||
            e.normals.rows() <= o.n_samples)
          throw std::invalid_argument("the sensors need a draw for each of the n_samples + 1 reads");
        limits.clear();
        Recorder recorder(plant, *handle.controller, monitor, o.condition_warning, "u_command",
                          limits);
        const Reset reset_callback = [reset](const Vec& q, const Vec& dq, double f0) {
          reset(q, dq, f0);
        };
        const RunSummary summary =
            simulate_sampled(plant, *handle.controller, compensation, monitor, o, f, e, x0,
                             recorder, reset_callback, progress_callback(progress));
        return run_output(summary, recorder, monitor, handle);
      },
      "plant"_a, "controller"_a, "errors"_a, "monitor"_a.none(), "options"_a, "force"_a,
      "encoders"_a, "x0"_a, "reset"_a, "progress"_a.none(), "compensation"_a.none(),
      "limits"_a);
}
