// The arm: its description, the controller's kinematics, the plant's dynamics, the drives'
// compensation and the ground-truth plant.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include "../dynamics.hpp"
#include "../kinematics.hpp"
#include "../plant.hpp"
#include "expose.hpp"

namespace pp::bindings {

using namespace nb::literals;
using Ref = Eigen::Ref<const Eigen::VectorXd>;
using MatRef = Eigen::Ref<const Eigen::MatrixXd>;

void expose_model(nb::module_& m) {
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

  m.def("joint_types", &joint_types, "The Pinocchio joint types the compiled core builds.");
  m.def("continuous_joint_types", &continuous_joint_types,
        "Those of them whose q is (cos theta, sin theta).");

  nb::class_<Kinematics>(m, "Kinematics")
      .def(nb::init<const ModelDescription&>())
      .def_prop_ro("nq", &Kinematics::nq)
      .def_prop_ro("nv", &Kinematics::nv)
      // (p [m], R, J, dJ): the tip frame's, world-aligned
      .def("evaluate",
           [](Kinematics& k, Ref q, Ref dq) {
             const TipKinematics& tip = k.evaluate(q, dq);
             return nb::make_tuple(Vec3(tip.position), Mat3(tip.rotation), Mat(tip.jacobian),
                                   Mat(tip.jacobian_dot));
           })
      .def("tip_position", [](Kinematics& k, Ref q) { return k.tip_position(q); })
      .def("bias_acceleration",
           [](Kinematics& k, Ref q, Ref dq) { return Vec(k.bias_acceleration(q, dq)); });
  nb::class_<Dynamics>(m, "Dynamics")
      .def(nb::init<const ModelDescription&>())
      .def_prop_ro("nv", &Dynamics::nv);
  nb::class_<DriveCompensation>(m, "Compensation")
      .def(nb::init<const ModelDescription&, const Vec&, bool, bool, double>(), "model"_a,
           "coulomb"_a, "gravity"_a, "friction"_a, "friction_velocity"_a)
      .def("torque", [](DriveCompensation& c, Ref q, Ref dq) { return Vec(c.torque(q, dq)); });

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
      // one row per sample
      .def("inverse_dynamics", [](Plant& p, MatRef q, MatRef dq, MatRef ddq) {
        Mat out(q.rows(), q.cols());
        for (long i = 0; i < q.rows(); ++i)
          out.row(i) = p.inverse_dynamics(q.row(i).transpose(), dq.row(i).transpose(),
                                          ddq.row(i).transpose())
                           .transpose();
        return out;
      });
}

}  // namespace pp::bindings
