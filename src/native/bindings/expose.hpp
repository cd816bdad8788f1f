// The exposure of the compiled core to Python, one function per concept (as Pinocchio's
// bindings/python/*/expose-*.cpp): module.cpp calls them in order, base classes first.
#pragma once

#include <nanobind/nanobind.h>

namespace pp::bindings {

namespace nb = nanobind;

void expose_model(nb::module_& m);       // descriptions, kinematics, dynamics, the plant
void expose_task(nb::module_& m);        // references, rho and T, log3, the task
void expose_contact(nb::module_& m);     // force and friction laws, the contact model
void expose_controller(nb::module_& m);  // the gains, the compiled law, the error classes
void expose_sensors(nb::module_& m);     // force sensor, encoders, drives
void expose_verdict(nb::module_& m);     // envelope monitor, joint limits, loop gain
void expose_loops(nb::module_& m);       // options, results, the closed loops
void expose_testing(nb::module_& m);     // _native.testing: what only the tests call

}  // namespace pp::bindings
