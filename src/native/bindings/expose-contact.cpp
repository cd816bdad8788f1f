// The contact: normal force laws with their derivatives, friction laws, the contact model.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/tuple.h>

#include "../contact.hpp"
#include "callbacks.hpp"
#include "expose.hpp"

namespace pp::bindings {

using namespace nb::literals;

void expose_contact(nb::module_& m) {
  nb::class_<NormalForceLaw>(m, "NormalForceLaw")
      .def("force", &NormalForceLaw::force, "chi"_a, "chi_dot"_a = 0.0)
      .def("stiffness", &NormalForceLaw::stiffness, "chi"_a, "chi_dot"_a = 0.0)
      .def("damping", &NormalForceLaw::damping, "chi"_a, "chi_dot"_a = 0.0);
  nb::class_<PowerLaw, NormalForceLaw>(m, "PowerLaw")
      .def(nb::init<double, double>(), "stiffness"_a, "exponent"_a);
  nb::class_<HuntCrossley, NormalForceLaw>(m, "HuntCrossley")
      .def(nb::init<double, double, double>(), "stiffness"_a, "exponent"_a, "damping"_a)
      .def("active", &HuntCrossley::active, "chi"_a, "chi_dot"_a = 0.0);
  nb::class_<CallbackNormalForceLaw, NormalForceLaw>(
      m, "CallbackNormalForceLaw")
      .def(nb::init<nb::object>(), "law"_a);
  nb::class_<FrictionLaw>(m, "FrictionLaw").def("force", &FrictionLaw::force);
  nb::class_<CoulombFriction, FrictionLaw>(m, "CoulombFriction").def(nb::init<double, double>());
  nb::class_<ViscousFriction, FrictionLaw>(m, "ViscousFriction").def(nb::init<double>());
  nb::class_<CallbackFrictionLaw, FrictionLaw>(
      m, "CallbackFrictionLaw")
      .def(nb::init<nb::object>(), "law"_a);
  nb::class_<ContactModel>(m, "ContactModel")
      .def(nb::init<const Vec3&, const Vec3&, double, std::shared_ptr<const NormalForceLaw>,
                    std::shared_ptr<const FrictionLaw>>(),
           "point"_a, "normal"_a, "tip_radius"_a, "normal_law"_a, "friction"_a.none())
      .def("penetration", &ContactModel::penetration, "position"_a)
      // (penetration, rate, normal force, force, point)
      .def("evaluate", [](const ContactModel& c, const Vec3& p, const Vec3& v, const Vec3& w) {
        const ContactState s = c.evaluate(p, v, w);
        return nb::make_tuple(s.penetration, s.penetration_rate, s.normal_force, s.force,
                              s.point);
      });
}

}  // namespace pp::bindings
