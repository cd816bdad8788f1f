// The task: the references (trajectories), rho(t) and T(xi), log3 and its Jacobians, and the
// task's errors.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include "../envelope.hpp"
#include "../task.hpp"
#include "callbacks.hpp"
#include "expose.hpp"

namespace pp::bindings {

using namespace nb::literals;
using Ref = Eigen::Ref<const Eigen::VectorXd>;

namespace {

void expose_performance(nb::module_& m) {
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
    for (long j = 0; j < k; ++j)
      transformation(xi[j], lower[j], upper[j], scale[j], T[j], dT[j], ddT[j]);
    return nb::make_tuple(T, dT, ddT);
  });
  // per error: xi strictly inside (lower, upper)
  m.def("inside_domain", [](Ref xi, Ref lower, Ref upper) {
    Eigen::Matrix<bool, Eigen::Dynamic, 1> inside(xi.size());
    for (long j = 0; j < xi.size(); ++j) inside[j] = inside_domain(xi[j], lower[j], upper[j]);
    return inside;
  });
}

void expose_references(nb::module_& m) {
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
      .def(nb::init<int, nb::object>(), "dim"_a, "evaluate"_a);
}

void expose_orientation(nb::module_& m) {
  m.attr("SMALL_ANGLE") = kSmallAngle;
  m.def("log3", &log3);
  m.def("jlog3", [](const Mat3& R, const Vec3& r) { return jlog3_series(R, r); });
  m.def("jlog3_derivative", [](const Mat3& R, const Vec3& v, const Vec3& r, const Mat3& jlog) {
    return jlog3_derivative(R, v, r, jlog);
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
}

}  // namespace

void expose_task(nb::module_& m) {
  expose_performance(m);
  expose_references(m);
  expose_orientation(m);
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
      // (E^T (p - p_d), E^T (v - dp_d)) at t [s] for tip position p [m] and velocity v [m/s]
      .def("tangent_errors",
           [](const Task& task, double t, const Vec3& p, const Vec3& v) {
             ReferenceRows position, force;
             task.references(t, position, force);
             return nb::make_tuple(Eigen::Vector2d(task.tangent(p - position.row(0).transpose())),
                                   Eigen::Vector2d(task.tangent(v - position.row(1).transpose())));
           })
      // E^T J_v (2 x nv) and n^T J_v (nv) of the linear tip Jacobian J_v (its first 3 rows)
      .def("tangent_rows",
           [](const Task& task, const Mat& J) {
             Mat rows(2, J.cols());
             for (long j = 0; j < J.cols(); ++j) rows.col(j) = task.tangent(J.col(j));
             return rows;
           })
      .def("force_row",
           [](const Task& task, const Mat& J) {
             Vec row(J.cols());
             for (long j = 0; j < J.cols(); ++j) row[j] = task.along_normal(J.col(j));
             return row;
           })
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
}

}  // namespace pp::bindings
