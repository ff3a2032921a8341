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

# The pass plan behind a C entry for ctypes (python/tests/test_driver_replay.py
# finds it through PNT_DRIVER_REPLAY_LIB or under build/*/tests/cpp).
add_library(pnt_driver_replay SHARED driver_replay.cpp)
# pnt_cpp's headers over the shared libpnt (pnt::cpp itself links the static one)
target_include_directories(pnt_driver_replay PRIVATE
  $<TARGET_PROPERTY:pnt_cpp,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(pnt_driver_replay PRIVATE pnt::pnt_shared)
target_compile_options(pnt_driver_replay PRIVATE ${PNT_WARNINGS})
