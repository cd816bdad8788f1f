// What the verdict is made of: the envelope monitor and its violations, the joint limits and
// their crossings, the sampled loop's gain.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include "../limits.hpp"
#include "../loop_gain.hpp"
#include "../monitor.hpp"
#include "expose.hpp"

namespace pp::bindings {

using namespace nb::literals;
using Ref = Eigen::Ref<const Eigen::VectorXd>;

void expose_verdict(nb::module_& m) {
  nb::class_<Violation>(m, "Violation")
      .def(
          "__init__",
          [](Violation* self, double t, std::string signal, double xi, double lower,
             double upper, bool interpolated) {
            new (self) Violation{t, std::move(signal), xi, lower, upper, interpolated};
          },
          "t"_a, "signal"_a, "xi"_a, "lower"_a, "upper"_a, "interpolated"_a = false)
      .def_ro("t", &Violation::t)
      .def_ro("signal", &Violation::signal)
      .def_ro("xi", &Violation::xi)
      .def_ro("lower", &Violation::lower)
      .def_ro("upper", &Violation::upper)
      .def_ro("interpolated", &Violation::interpolated)
      .def("describe", &Violation::describe);
  nb::class_<EnvelopeMonitor>(m, "EnvelopeMonitor")
      .def(nb::init<std::shared_ptr<const Task>, const Mat&, std::vector<std::string>>())
      .def("normalized_errors",
           [](const EnvelopeMonitor& mon, double t, const Vec3& p, double f, const Mat3& R) {
             Vec e, rho, xi;
             mon.normalized_errors(t, p, f, R, e, rho, xi);
             return nb::make_tuple(e, rho, xi);
           })
      .def("violation", &EnvelopeMonitor::violation, "t"_a, "xi"_a)
      .def("check", &EnvelopeMonitor::check, "t"_a, "xi"_a, "interpolated"_a)
      .def_ro("first_violation", &EnvelopeMonitor::first_violation)
      .def_ro("min_margin", &EnvelopeMonitor::min_margin)
      .def_ro("max_xi", &EnvelopeMonitor::max_xi)
      .def_ro("min_xi", &EnvelopeMonitor::min_xi);

  m.def("limit_status", [](const std::string& kind) { return std::string(status_of(kind)); },
        "kind"_a, "The status of a run that a crossing of this kind ends.");
  nb::class_<LimitCrossing>(m, "LimitCrossing")
      .def_ro("kind", &LimitCrossing::kind)
      .def_ro("t", &LimitCrossing::t)
      .def_ro("joint", &LimitCrossing::joint)
      .def_ro("value", &LimitCrossing::value)
      .def_ro("limit", &LimitCrossing::limit);
  nb::class_<JointLimits>(m, "JointLimits")
      .def(nb::init<const Vec&, const Vec&, const Vec&, const Vec&, double>(), "lower"_a,
           "upper"_a, "velocity"_a, "effort"_a, "startup_window"_a)
      .def("check_state", &JointLimits::check_state, "t"_a, "q"_a, "dq"_a,
           nb::rv_policy::copy)
      .def("check_torque", &JointLimits::check_torque, "t"_a, "u"_a, nb::rv_policy::copy)
      .def("over_effort", &JointLimits::over_effort, "times"_a, "torque"_a)
      .def("clear", &JointLimits::clear)
      .def_ro("crossings", &JointLimits::crossings);

  m.def("loop_gain_ratio", &loop_gain_ratio, "period"_a, "gain"_a, "mass"_a,
        "T_s lambda_max(M^-1 K) for period T_s [s], velocity gain K [N m s/rad] and mass "
        "matrix M [kg m^2].");
}

}  // namespace pp::bindings
