// pp_pin._native.testing: compiled internals that only the tests call (the integrator against
// scipy's, the pseudo-inverse against finite differences, the plant trap of the model-free
// proof, the motor torque of the steps).
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include "../dynamics.hpp"
#include "../prescribed_performance.hpp"
#include "../radau.hpp"
#include "../step_torque.hpp"
#include "expose.hpp"

namespace pp::bindings {

using namespace nb::literals;
using Ref = Eigen::Ref<const Eigen::VectorXd>;

void expose_testing(nb::module_& m) {
  m.def("trap_plant", &trap_plant, "While enabled, every compiled plant entry point raises.");
  m.def("pseudo_inverse", [](const Mat& J, double lambda, const Mat& JJt) {
    Mat J_pinv, W;
    const bool invertible = pseudo_inverse(J, lambda, JJt, J_pinv, W);
    return nb::make_tuple(J_pinv, W, invertible);
  });
  m.def("pseudo_inverse_rate", &pseudo_inverse_rate);

  nb::class_<Radau>(m, "Radau")
      .def("__init__",
           [](Radau* self, nb::object fun, nb::object jac, double t0, const Vec& y0,
              double t_bound, double rtol, double atol, double max_step, int max_retries) {
             new (self) Radau(
                 [fun](double t, const Vec& y, Vec& out) { out = nb::cast<Vec>(fun(t, y)); },
                 [jac](double t, const Vec& y) { return nb::cast<Mat>(jac(t, y)); }, t0, y0,
                 t_bound, rtol, atol, max_step, max_retries);
           },
           "fun"_a, "jac"_a, "t0"_a, "y0"_a, "t_bound"_a, "rtol"_a, "atol"_a, "max_step"_a,
           "max_retries"_a = 0)
      .def("step", &Radau::step)
      .def("dense", &Radau::dense)
      .def_prop_ro("t", [](const Radau& r) { return r.s.t; })
      .def_prop_ro("y", [](const Radau& r) { return r.s.y; })
      .def_prop_ro("status",
                   [](const Radau& r) {
                     return r.s.status == Radau::kRunning    ? "running"
                            : r.s.status == Radau::kFinished ? "finished"
                                                             : "failed";
                   })
      .def_ro("nfev", &Radau::nfev)
      .def_ro("njev", &Radau::njev)
      .def_ro("nlu", &Radau::nlu)
      .def_ro("retries", &Radau::retries);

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
}

}  // namespace pp::bindings
