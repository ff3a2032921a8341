# SPDX-License-Identifier: Apache-2.0
# Unit tests of the pbrt-v4 adapter (adapters/pbrt); no pbrt-v4 needed.
if(NOT TARGET pnt_pbrt)
  return()
endif()

add_executable(pnt_pbrt_tests test_handles.cpp test_clamp.cpp
  test_iterators.cpp test_progressive.cpp test_convergence.cpp
  test_probes.cpp)
target_link_libraries(pnt_pbrt_tests PRIVATE pnt::pbrt GTest::gtest_main)
target_compile_options(pnt_pbrt_tests PRIVATE ${PNT_WARNINGS})
gtest_discover_tests(pnt_pbrt_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES ENVIRONMENT "PNT_TEST_TMPDIR=${CMAKE_CURRENT_BINARY_DIR}")

# Several threads share one pool of recorders, and the learning phase's
# wave loop runs over threads: also run under TSan.
add_executable(pnt_pbrt_threaded_tests test_threaded.cpp test_learning.cpp)
target_link_libraries(pnt_pbrt_threaded_tests PRIVATE pnt::pbrt GTest::gtest_main)
target_compile_options(pnt_pbrt_threaded_tests PRIVATE ${PNT_WARNINGS})
gtest_discover_tests(pnt_pbrt_threaded_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS threaded)
