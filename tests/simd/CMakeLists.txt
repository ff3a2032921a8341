# Tests of the SIMD tracker against the exact media and the scalar tracker.
if(NOT TARGET pnt_simd)
  return()
endif()
add_executable(pnt_simd_tests test_simd_tracker.cpp)
target_link_libraries(pnt_simd_tests PRIVATE pnt::simd GTest::gtest_main)
target_compile_options(pnt_simd_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(pnt_simd_tests DISCOVERY_MODE PRE_TEST)
