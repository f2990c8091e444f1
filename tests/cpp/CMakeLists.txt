find_package(GTest REQUIRED)
add_executable(qsscontrol_tests
  test_executor.cpp
  test_qss2.cpp
  test_npsauv.cpp
  test_remus100.cpp
  test_controller.cpp
  test_guidance.cpp
  test_slopes.cpp
  test_gamma.cpp
)
target_link_libraries(qsscontrol_tests PRIVATE qsscontrol_core GTest::gtest GTest::gtest_main)
# Tests that read ../shared/reference find it through this path.
target_compile_definitions(qsscontrol_tests PRIVATE
  QSSCONTROL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME qsscontrol_tests COMMAND qsscontrol_tests)
add_test(NAME paper_manoeuvre COMMAND qsscontrol_paper --check)
