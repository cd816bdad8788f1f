// The adapters through which compiled code calls Python: a pp_pin.control.Controller, a
// user's own contact law, friction law or trajectory, the progress callback; and how a
// Python error raised in them travels back (a stop is raised again as it, an inadmissible
// state ends the run with its status).
#pragma once

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../contact.hpp"
#include "../controller.hpp"
#include "../loop.hpp"
#include "../prescribed_performance.hpp"
#include "../references.hpp"

namespace pp::bindings {

namespace nb = nanobind;

// A Python exception that stops the program rather than the run: KeyboardInterrupt,
// SystemExit, pp_pin's Terminated (a signal's handler raised it in a Python callback). It is
// no std::exception, so that no handler of the loops (which end a run with a status on any
// std::exception) takes it; Python sees it raised again (the translator in module.cpp).
struct Stop {
  nb::object value;
};

inline void raise_again(const nb::object& value) {
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(value.ptr())), value.ptr());
}

// The stop an error is, or was raised in (C code that a handler interrupted turns its
// KeyboardInterrupt into a SystemError whose context it is); invalid if none.
inline nb::object stop_of(nb::handle error) {
  nb::object value = nb::borrow(error);
  for (int depth = 0; depth < 2 && value.is_valid() && !value.is_none(); ++depth) {
    if (PyObject_IsInstance(value.ptr(), PyExc_Exception) == 0) return value;
    value = nb::steal(PyException_GetContext(value.ptr()));
  }
  return {};
}

// Call a loop; a Python error raised in one of its callbacks that was a stop, raised as it.
template <typename Loop>
RunSummary reraise_stop(Loop&& loop) {
  try {
    return loop();
  } catch (nb::python_error& error) {
    nb::object stop = stop_of(error.value());
    if (!stop.is_valid() || stop.is(error.value())) throw;
    raise_again(stop);
    throw nb::python_error();
  }
}

// pp_pin.exceptions' classes of the errors a controller raises at an inadmissible state,
// given once by pp_pin._compiled (`register_errors`); a Python controller's error of
// another class is not an inadmissible state.
struct ControllerErrors {
  nb::handle outside_domain, singular_jacobian, inadmissible_state;
};

// The classes given (borrowed references kept for the interpreter's life).
inline ControllerErrors& controller_errors() {
  static ControllerErrors errors;
  return errors;
}

// A pp_pin.control.Controller written in Python, called from the compiled loops.
class PythonController : public Controller {
 public:
  explicit PythonController(nb::object controller) : controller_(std::move(controller)) {}
  ControlVerdict torque(double t, CRef q, CRef dq, double f, Vec& u) override {
    ControlVerdict verdict;
    const ControllerErrors& errors = controller_errors();
    try {
      u = nb::cast<Vec>(controller_.attr("torque")(t, Vec(q), Vec(dq), f));
    } catch (nb::python_error& error) {
      if (errors.outside_domain.is_valid() && error.matches(errors.outside_domain)) {
        verdict.kind = ControlVerdict::kOutsideDomain;
        verdict.signal = nb::cast<std::string>(error.value().attr("signal"));
        verdict.xi = nb::cast<double>(error.value().attr("xi"));
      } else if (errors.singular_jacobian.is_valid() && error.matches(errors.singular_jacobian)) {
        verdict.kind = ControlVerdict::kSingular;
      } else if (errors.inadmissible_state.is_valid() &&
                 error.matches(errors.inadmissible_state)) {
        verdict.kind = ControlVerdict::kInadmissible;
      } else {
        nb::object stop = stop_of(error.value());
        if (stop.is_valid()) throw Stop{stop};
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
  // The names are those of the first call (a controller's diagnostics are known once it
  // ran); a name missing later is NaN.
  void diagnostics(std::vector<double>& values) override {
    nb::object diagnostics = controller_.attr("diagnostics")();
    items_.clear();
    for (nb::handle item : diagnostics.attr("items")())
      items_.push_back(nb::cast<std::pair<std::string, double>>(item));
    if (!named_) {
      for (const auto& [name, value] : items_) names_.push_back(name);
      named_ = true;
    }
    values.clear();
    for (const std::string& name : names_) {
      double value = NAN;
      for (const auto& item : items_)
        if (item.first == name) value = item.second;
      values.push_back(value);
    }
  }
  nb::object pending = nb::none();  // the last inadmissible-state exception

 private:
  nb::object controller_;
  std::vector<std::string> names_;
  std::vector<std::pair<std::string, double>> items_;
  bool named_ = false;
};

// The compiled controller, or a Python one behind an adapter.
struct ControllerHandle {
  Controller* controller = nullptr;
  std::unique_ptr<PythonController> adapter;
  explicit ControllerHandle(nb::handle object) {
    PrescribedPerformance* native = nullptr;
    if (nb::try_cast<PrescribedPerformance*>(object, native) && native) {
      controller = native;
    } else {
      adapter = std::make_unique<PythonController>(nb::borrow(object));
      controller = adapter.get();
    }
  }
  // Raise the inadmissible-state error that a Python controller raised, if it did.
  void raise_pending() const {
    if (!adapter || adapter->pending.is_none()) return;
    raise_again(adapter->pending);
    throw nb::python_error();
  }
};

// Called at every accepted step or sample: Python's signal handlers run there (a SIGINT or
// SIGTERM stops a long compiled run as it stops Python code), then `progress` if given.
inline Progress progress_callback(nb::object progress) {
  return [progress](double t) {
    if (PyErr_CheckSignals() != 0) throw nb::python_error();
    if (!progress.is_none()) progress(t);
  };
}

// A pp_pin.contact.NormalForceLaw of one's own: its force, stiffness and damping methods (of
// a weak proxy: the law owns this adapter).
class CallbackNormalForceLaw : public NormalForceLaw {
 public:
  explicit CallbackNormalForceLaw(nb::object law) : law_(std::move(law)) {}
  double force(double chi, double chi_dot) const override { return call("force", chi, chi_dot); }
  double stiffness(double chi, double chi_dot) const override {
    return call("stiffness", chi, chi_dot);
  }
  double damping(double chi, double chi_dot) const override {
    return call("damping", chi, chi_dot);
  }

 private:
  double call(const char* method, double chi, double chi_dot) const {
    return nb::cast<double>(law_.attr(method)(chi, chi_dot));
  }
  nb::object law_;
};

// A pp_pin.contact.FrictionLaw of one's own: its force(f, slip) (of a weak proxy).
class CallbackFrictionLaw : public FrictionLaw {
 public:
  explicit CallbackFrictionLaw(nb::object law) : law_(std::move(law)) {}
  Vec3 force(double normal_force, const Vec3& slip) const override {
    return nb::cast<Vec3>(law_.attr("force")(normal_force, Vec3(slip)));
  }

 private:
  nb::object law_;
};

// A pp_pin.trajectories.Trajectory of one's own: its evaluate(t), 3 rows of `dim`.
class CallbackReference : public Reference {
 public:
  CallbackReference(int dim, nb::object evaluate) : Reference(dim), evaluate_(std::move(evaluate)) {}
  void evaluate(double t, ReferenceRows& out) const override {
    const Mat rows = nb::cast<Mat>(evaluate_(t));
    if (rows.rows() != 3 || rows.cols() != dim())
      throw std::invalid_argument("a trajectory's evaluate(t) must return 3 rows of dim");
    out = rows;
  }

 private:
  nb::object evaluate_;
};

}  // namespace pp::bindings
