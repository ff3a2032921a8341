# SPDX-License-Identifier: Apache-2.0
# Tests of the renderer-independent C++ layer (adapters/cpp): the
# progressive driver.
if(NOT TARGET pnt_cpp OR NOT TARGET pnt_pbrt)
  return()
endif()

# Prints the fixed workload's dump (see driver_record_gen.cpp's header).
add_executable(pnt_driver_record_gen driver_record_gen.cpp)
target_link_libraries(pnt_driver_record_gen PRIVATE pnt::pbrt)
target_compile_options(pnt_driver_record_gen PRIVATE ${PNT_WARNINGS})

add_executable(pnt_driver_tests test_driver.cpp)
target_link_libraries(pnt_driver_tests PRIVATE pnt::cpp GTest::gtest_main)
target_compile_options(pnt_driver_tests PRIVATE ${PNT_WARNINGS})
gtest_discover_tests(pnt_driver_tests DISCOVERY_MODE PRE_TEST)
