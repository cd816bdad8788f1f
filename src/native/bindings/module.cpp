// pp_pin._native: the compiled core's Python module (one exposure file per concept).
#include "callbacks.hpp"
#include "expose.hpp"

namespace nb = nanobind;
using namespace pp;
using namespace pp::bindings;

NB_MODULE(_native, m) {
  m.doc() = "pp_pin's compiled core: Pinocchio's C++ for the arm, the controller and the loops";
  m.attr("pinocchio_version") = PP_PIN_PINOCCHIO_VERSION;  // the libpinocchio it was built on
  nb::exception<FloatingPointError>(m, "NativeFloatingPointError", PyExc_FloatingPointError);
  nb::register_exception_translator([](const std::exception_ptr& error, void*) {
    try {
      std::rethrow_exception(error);
    } catch (const Stop& stop) {
      raise_again(stop.value);
    }
  });
  expose_model(m);
  expose_task(m);
  expose_contact(m);
  expose_controller(m);
  expose_sensors(m);
  expose_verdict(m);
  expose_loops(m);
  nb::module_ testing = m.def_submodule("testing", "compiled internals that only the tests call");
  expose_testing(testing);
}
