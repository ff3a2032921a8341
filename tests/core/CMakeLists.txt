# SPDX-License-Identifier: Apache-2.0
# Unit tests of the pnt core C API.
add_executable(pnt_core_tests
  test_version_errors.cpp
  test_grid.cpp
  test_traversal.cpp
  test_recorder.cpp
  test_pass.cpp
  test_io.cpp
  test_bad_files.cpp
  test_indicator.cpp
  test_schedule.cpp
  test_learning.cpp
  test_control.cpp)
target_link_libraries(pnt_core_tests PRIVATE pnt::pnt GTest::gtest_main)
target_include_directories(pnt_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/shared)
target_compile_options(pnt_core_tests PRIVATE -Wall -Wextra)
target_compile_definitions(pnt_core_tests PRIVATE
  PNT_SCHEDULE_DECISIONS="${CMAKE_CURRENT_SOURCE_DIR}/data/schedule_decisions.txt")
gtest_discover_tests(pnt_core_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES ENVIRONMENT "PNT_TEST_TMPDIR=${CMAKE_CURRENT_BINARY_DIR}")

# The threaded merge test also runs under ThreadSanitizer.
add_executable(pnt_core_threaded_tests test_threaded.cpp)
target_link_libraries(pnt_core_threaded_tests PRIVATE pnt::pnt GTest::gtest_main)
gtest_discover_tests(pnt_core_threaded_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS threaded)

# The public headers must compile as strict C11 (and C++17 above).
add_executable(pnt_c11_header_test test_c11_header.c)
target_link_libraries(pnt_c11_header_test PRIVATE pnt::pnt)
target_compile_options(pnt_c11_header_test PRIVATE -Wall -Wextra -pedantic -Werror)
add_test(NAME pnt_c11_header_test COMMAND pnt_c11_header_test)

# README.md's core snippet, compiled as strict C11 and run (in the test's
# temporary directory, where it writes learned.pntgrid).
add_executable(pnt_readme_example readme_example.c)
target_link_libraries(pnt_readme_example PRIVATE pnt::pnt m)
target_compile_options(pnt_readme_example PRIVATE -Wall -Wextra -pedantic -Werror)
add_test(NAME pnt_readme_example COMMAND pnt_readme_example
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# Writes data/schedule_decisions.txt (the schedule's decisions on fixed pass
# statistics; only for a deliberate change of the rule, see its header).
add_executable(pnt_schedule_decisions_gen schedule_decisions_gen.c)
target_link_libraries(pnt_schedule_decisions_gen PRIVATE pnt::pnt m)
target_compile_options(pnt_schedule_decisions_gen PRIVATE -Wall -Wextra -pedantic)
