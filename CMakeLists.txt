cmake_minimum_required(VERSION 3.18)

# The version lives in pyproject.toml only; a plain CMake build reads it from there.
if(NOT DEFINED SKBUILD_PROJECT_VERSION)
  file(READ "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _pyproject)
  string(REGEX MATCH "\nversion = \"([0-9.]+)\"" _ "${_pyproject}")
  set(SKBUILD_PROJECT_VERSION "${CMAKE_MATCH_1}")
endif()
project(qsscontrol VERSION ${SKBUILD_PROJECT_VERSION} LANGUAGES CXX)

option(QSSCONTROL_BUILD_PYTHON "Build the Python module qsscontrol._core" ON)
option(QSSCONTROL_BUILD_TESTS "Build the C++ test executable and register it with ctest" ON)
# CI turns this on (.ci/run): a new warning in the project's own sources then fails the build.
# Only the project's targets get it; Eigen, pybind11 and GoogleTest headers are not ours to fix.
option(QSSCONTROL_WERROR "Treat compiler warnings in the project's own targets as errors" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Eigen3 3.3 CONFIG)
if(NOT Eigen3_FOUND)
  message(FATAL_ERROR
    "Eigen 3.3 or newer was not found (no Eigen3Config.cmake). On Debian or Ubuntu install the "
    "package libeigen3-dev:\n    apt-get install libeigen3-dev\n"
    "(or run `make system-deps`), or point Eigen3_DIR at the folder that holds Eigen3Config.cmake.")
endif()

# -Wall -Wextra for every target built from the project's own sources (core, bindings, tests,
# programs); -Werror on top when QSSCONTROL_WERROR is ON.
function(qsscontrol_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(QSSCONTROL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

add_library(qsscontrol_core STATIC
  cpp/executor.cpp
  cpp/plant.cpp
  cpp/record_budget.cpp
  cpp/qss/core.cpp
  cpp/qss/qss2.cpp
  cpp/qss/qss1.cpp
  cpp/qss/methods.cpp
  cpp/simulation.cpp
  cpp/controllers/odc/objective.cpp
  cpp/controllers/odc/gamma_ladder.cpp
  cpp/controllers/odc/series.cpp
  cpp/controllers/odc/horizon.cpp
  cpp/controllers/odc/odc_controller.cpp
  cpp/controllers/odc/odc_solve.cpp
  cpp/scenario.cpp
  cpp/scenario_validation.cpp
  cpp/guidance.cpp
  cpp/actuators.cpp
  cpp/control.cpp
  cpp/closed_loop.cpp
  cpp/plant_descriptor.cpp
  cpp/plants/registry.cpp
  cpp/plants/basic.cpp
  cpp/plants/npsauv.cpp
  cpp/plants/remus100.cpp
  cpp/controllers/pid_autopilot.cpp cpp/controllers/smc_autopilot.cpp
  cpp/controllers/baseline_controllers.cpp cpp/controllers/controller_registry.cpp
  cpp/controllers/callback_controller.cpp
  cpp/estimation/ocean_current.cpp
  cpp/estimation/sensors.cpp
  cpp/estimation/ekf.cpp
  cpp/estimation/estimated_state.cpp
  cpp/estimation/estimated_loop.cpp
)
target_include_directories(qsscontrol_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
target_link_libraries(qsscontrol_core PUBLIC Eigen3::Eigen)
qsscontrol_warnings(qsscontrol_core)
# Built as position-independent code for the Python module, the core's own functions would
# otherwise be interposable: every call between them goes through the PLT and none is inlined
# (QSS2's per-event helpers, the executor's tree). Nothing interposes them, so say so (GCC and
# Clang); the arithmetic is unchanged, only calls are.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(qsscontrol_core PRIVATE -fno-semantic-interposition)
endif()

if(QSSCONTROL_BUILD_PYTHON)
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE
    bindings/module.cpp
    bindings/plants.cpp
    bindings/qss2.cpp
    bindings/python_plant.cpp
    bindings/npsauv.cpp
    bindings/remus100.cpp
    bindings/controller.cpp
    bindings/baselines.cpp
    bindings/descriptor.cpp
    bindings/plant_registry.cpp
    bindings/estimation.cpp
    bindings/python_controller.cpp
  )
  target_include_directories(_core PRIVATE bindings)
  target_link_libraries(_core PRIVATE qsscontrol_core)
  target_compile_definitions(_core PRIVATE QSSCONTROL_VERSION="${PROJECT_VERSION}")
  qsscontrol_warnings(_core)
  install(TARGETS _core DESTINATION qsscontrol)
  # The scenario files (with any subfolders) as package data: qsscontrol/scenarios/*.toml in the
  # installed package, found through importlib.resources.
  install(DIRECTORY scenarios/ DESTINATION qsscontrol/scenarios
    FILES_MATCHING PATTERN "*.toml")
endif()

if(QSSCONTROL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

# The programs below are left out of the wheel build (nothing installs them).
if(NOT SKBUILD)
  # The paper's manoeuvre as a standalone program (no Python); ctest runs it with --check.
  add_executable(qsscontrol_paper cpp/paper_main.cpp)
  target_link_libraries(qsscontrol_paper PRIVATE qsscontrol_core)
  qsscontrol_warnings(qsscontrol_paper)

  # Benchmark of the NPS AUV II plant (not a test, not registered with ctest;
  # bench/bench_npsauv.py runs it).
  add_executable(qsscontrol_bench_npsauv bench/bench_npsauv.cpp)
  target_link_libraries(qsscontrol_bench_npsauv PRIVATE qsscontrol_core)
  qsscontrol_warnings(qsscontrol_bench_npsauv)
  target_compile_definitions(qsscontrol_bench_npsauv PRIVATE
    QSSCONTROL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
