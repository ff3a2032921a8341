# SPDX-License-Identifier: Apache-2.0
# Tests of the SIMD tracker against the exact media and the scalar tracker.
if(NOT TARGET pnt_simd)
  return()
endif()
add_executable(pnt_simd_tests test_simd_tracker.cpp test_simd_path.cpp
  test_simd_bad_input.cpp test_simd_residual_control.cpp c_callers.c)
target_link_libraries(pnt_simd_tests PRIVATE pnt::simd GTest::gtest_main)
target_include_directories(pnt_simd_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/shared)
target_compile_options(pnt_simd_tests PRIVATE -Wall -Wextra)
# The progressive-discovery tests run hundreds of passes: ~100 s each under
# ASan, so they run in the release stage only.
gtest_discover_tests(pnt_simd_tests DISCOVERY_MODE PRE_TEST TEST_FILTER "-*Progressive*")
gtest_discover_tests(pnt_simd_tests DISCOVERY_MODE PRE_TEST TEST_FILTER "*Progressive*"
  PROPERTIES LABELS nosan)

# A renderer-owned packet density in a plain C file (no Highway).
add_executable(pnt_simd_user_density_tests test_simd_user_density.cpp user_density.c)
target_link_libraries(pnt_simd_user_density_tests PRIVATE pnt::simd GTest::gtest_main)
target_include_directories(pnt_simd_user_density_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/shared)
target_compile_options(pnt_simd_user_density_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(pnt_simd_user_density_tests DISCOVERY_MODE PRE_TEST)

# The NanoVDB density: a fog sphere made in the test, the scalar reference
# through adapters/vdb (pnt_vdb_density).
if(TARGET pnt_vdb AND PNT_SIMD_NANOVDB_INCLUDE_DIR)
  add_executable(pnt_simd_nanovdb_tests test_simd_nanovdb.cpp)
  target_link_libraries(pnt_simd_nanovdb_tests PRIVATE pnt::simd pnt::vdb GTest::gtest_main)
  target_include_directories(pnt_simd_nanovdb_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    ${PNT_SIMD_NANOVDB_INCLUDE_DIR})
  target_compile_options(pnt_simd_nanovdb_tests PRIVATE -Wall -Wextra)
  gtest_discover_tests(pnt_simd_nanovdb_tests DISCOVERY_MODE PRE_TEST)
endif()

# Process-wide queries from many threads (also run under ThreadSanitizer).
add_executable(pnt_simd_threaded_tests test_simd_threaded.cpp)
target_link_libraries(pnt_simd_threaded_tests PRIVATE pnt::simd GTest::gtest_main)
target_compile_options(pnt_simd_threaded_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(pnt_simd_threaded_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS threaded)
