find_package(GTest)
if(NOT GTest_FOUND)
  message(FATAL_ERROR
    "GoogleTest was not found. On Debian or Ubuntu install the package libgtest-dev:\n"
    "    apt-get install libgtest-dev\n"
    "(or run `make system-deps`), or configure with -DQSSCONTROL_BUILD_TESTS=OFF.")
endif()
add_executable(qsscontrol_tests
  test_executor.cpp
  test_qss2.cpp
  test_qss1.cpp
  test_npsauv.cpp
  test_npsauv_input_columns.cpp
  test_remus100.cpp
  test_remus100_input_columns.cpp
  test_controller.cpp
  test_guidance.cpp
  test_slopes.cpp
  test_gamma.cpp
  test_baselines.cpp
  test_scenario_validation.cpp
  test_descriptor.cpp
  test_closed_loop.cpp
  test_baseline_loop.cpp
  test_estimation.cpp
  test_callback_controller.cpp
  test_scenario_controller.cpp
  test_estimated_loop.cpp
  test_vehicle.cpp
  test_registered_plants.cpp
  test_controller_kinds.cpp
)
target_link_libraries(qsscontrol_tests PRIVATE qsscontrol_core GTest::gtest GTest::gtest_main)
qsscontrol_warnings(qsscontrol_tests)
# The toolbox reference values are committed in tests/data (its README gives their provenance).
target_compile_definitions(qsscontrol_tests PRIVATE
  QSSCONTROL_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_test(NAME qsscontrol_tests COMMAND qsscontrol_tests)
add_test(NAME paper_manoeuvre COMMAND qsscontrol_paper --check)
