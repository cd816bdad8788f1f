// The controller: its gains, the compiled prescribed-performance law, and the classes of the
// errors a Python controller raises at an inadmissible state.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include "../prescribed_performance.hpp"
#include "callbacks.hpp"
#include "expose.hpp"

namespace pp::bindings {

using namespace nb::literals;
using Ref = Eigen::Ref<const Eigen::VectorXd>;

void expose_controller(nb::module_& m) {
  m.def(
      "register_errors",
      [](nb::type_object outside_domain, nb::type_object singular_jacobian,
         nb::type_object inadmissible_state) {
        // kept for the interpreter's life: the loops compare against them at every error
        controller_errors() = {outside_domain.release(), singular_jacobian.release(),
                               inadmissible_state.release()};
      },
      "outside_domain"_a, "singular_jacobian"_a, "inadmissible_state"_a,
      "The classes of pp_pin.exceptions that a Python controller raises at an inadmissible "
      "state (pp_pin._compiled registers them once).");

  m.def("velocity_gain", &velocity_gain, "damping"_a, "robust_gain"_a,
        "D + (robustifying gain) I [N m s/rad] for D's diagonal [N m s/rad] (Eq. (27)).");
  nb::class_<PPCGains>(m, "PPCGains")
      .def(nb::init<>())
      .def_rw("alpha", &PPCGains::alpha)
      .def_rw("beta", &PPCGains::beta)
      .def_rw("zeta_f", &PPCGains::zeta_f)
      .def_rw("zeta_r", &PPCGains::zeta_r)
      .def_rw("jacobian_damping", &PPCGains::jacobian_damping)
      .def_rw("force_rate_floor", &PPCGains::force_rate_floor)
      .def_rw("saturation_margin", &PPCGains::saturation_margin)
      .def_rw("damping", &PPCGains::damping);

  nb::class_<PrescribedPerformance>(m, "PrescribedPerformance")
      .def(nb::init<std::shared_ptr<Kinematics>, std::shared_ptr<const Task>, PPCGains,
                    std::vector<std::string>>(),
           "kinematics"_a, "task"_a, "gains"_a, "names"_a)
      .def_prop_ro("gains", [](const PrescribedPerformance& c) { return c.gains(); })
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
      .def("velocity_gain",
           [](PrescribedPerformance& c) {
             Mat K;
             c.velocity_gain(K);
             return K;
           })
      .def_ro("xi", &PrescribedPerformance::xi)
      .def_ro("robust_gain", &PrescribedPerformance::robust_gain)
      .def_ro("condition", &PrescribedPerformance::condition)
      .def_prop_ro("saturated", [](const PrescribedPerformance& c) {
        return __builtin_popcount(c.clipped);
      });
}

}  // namespace pp::bindings
