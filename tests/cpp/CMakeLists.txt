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
