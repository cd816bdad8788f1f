# pp_pin's compiled core (pp_pin._native): Pinocchio's C++ for the arm, the controller and the
# closed loops. Built at install time by scikit-build-core against the `pin` wheel's headers and
# libraries (site-packages/cmeel.prefix) and the `cmeel-eigen` wheel's Eigen.
cmake_minimum_required(VERSION 3.18)
project(pp_pin_native LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")  # not -O3: the install compiles it, -O2 is quicker
find_program(CCACHE ccache)
if(CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE}")
endif()

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# The libpinocchio and cmeel-eigen wheels install into <site-packages>/cmeel.prefix.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
          "import importlib.metadata as m; print(m.distribution('libpinocchio').locate_file('cmeel.prefix'), m.distribution('cmeel-eigen').locate_file('cmeel.prefix'), m.version('libpinocchio'), sep=';')"
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE wheels RESULT_VARIABLE wheels_found)
list(LENGTH wheels wheels_length)
if(NOT wheels_found EQUAL 0 OR NOT wheels_length EQUAL 3)
  message(FATAL_ERROR "the libpinocchio and cmeel-eigen wheels (build requirements in "
                      "pyproject.toml) are not installed: ${wheels}")
endif()
list(GET wheels 0 PINOCCHIO_PREFIX)
list(GET wheels 1 EIGEN_PREFIX)
list(GET wheels 2 PINOCCHIO_VERSION)
find_library(PINOCCHIO_DEFAULT pinocchio_default PATHS "${PINOCCHIO_PREFIX}/lib"
             NO_DEFAULT_PATH REQUIRED)
set(PINOCCHIO_INCLUDE "${PINOCCHIO_PREFIX}/include")
set(EIGEN_INCLUDE "${EIGEN_PREFIX}/include/eigen3")

# Pinocchio in three translation units that change rarely (its templates are heavy; they call
# the wheel's precompiled instantiations); everything else sees Eigen only.
add_library(pp_pin_rigid_body OBJECT src/native/model.cpp src/native/kinematics.cpp
                                     src/native/dynamics.cpp)
target_include_directories(pp_pin_rigid_body SYSTEM PRIVATE "${PINOCCHIO_INCLUDE}" "${EIGEN_INCLUDE}")
target_compile_definitions(
  pp_pin_rigid_body
  PRIVATE BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30
          BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION)
set_target_properties(pp_pin_rigid_body PROPERTIES POSITION_INDEPENDENT_CODE ON)

# NOMINSIZE: the loops are the hot path, compiled for speed (-O2), not for size (-Os)
# src/native/bindings: the Python module, one exposure file per concept (as Pinocchio's)
nanobind_add_module(
  _native NB_STATIC NOMINSIZE
  src/native/bindings/module.cpp src/native/bindings/expose-model.cpp
  src/native/bindings/expose-task.cpp src/native/bindings/expose-contact.cpp
  src/native/bindings/expose-controller.cpp src/native/bindings/expose-sensors.cpp
  src/native/bindings/expose-verdict.cpp src/native/bindings/expose-loops.cpp
  src/native/bindings/expose-testing.cpp
  src/native/references.cpp src/native/task.cpp src/native/prescribed_performance.cpp
  src/native/contact.cpp src/native/plant.cpp src/native/monitor.cpp src/native/recorder.cpp
  src/native/radau.cpp src/native/sensors.cpp src/native/closed_loop.cpp
  src/native/continuous_loop.cpp src/native/sampled_loop.cpp src/native/run_result.cpp
  src/native/limits.cpp src/native/step_torque.cpp src/native/physics.cpp
  $<TARGET_OBJECTS:pp_pin_rigid_body>)
target_include_directories(_native SYSTEM PRIVATE "${EIGEN_INCLUDE}")
target_compile_definitions(_native PRIVATE PP_PIN_PINOCCHIO_VERSION="${PINOCCHIO_VERSION}")
target_link_libraries(_native PRIVATE "${PINOCCHIO_DEFAULT}")
# the extension sits in site-packages/pp_pin; Pinocchio's libraries in site-packages/cmeel.prefix
set_target_properties(_native PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS _native LIBRARY DESTINATION pp_pin)
# the bundled URDFs (a source checkout reads urdf/ directly, see pp_pin/_resources.py)
install(DIRECTORY urdf/ DESTINATION pp_pin/urdf)
