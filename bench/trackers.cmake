# SPDX-License-Identifier: Apache-2.0
# pnt-bench-trackers: scalar vs SIMD (every dispatched target) vs OpenCL
# trackers, density evaluations/s and rays/s as ratios against scalar.
if(TARGET pnt_simd AND TARGET pnt_trackers)
  add_executable(pnt-bench-trackers ${CMAKE_CURRENT_LIST_DIR}/trackers/bench_trackers.cpp)
  target_link_libraries(pnt-bench-trackers PRIVATE pnt::simd)
  # the random rays shared with the tracker tests
  target_include_directories(pnt-bench-trackers PRIVATE ${PROJECT_SOURCE_DIR}/tests/shared)
  if(TARGET pnt_opencl)
    target_link_libraries(pnt-bench-trackers PRIVATE pnt::opencl)
    target_compile_definitions(pnt-bench-trackers PRIVATE PNT_BENCH_HAVE_OPENCL=1)
  endif()
endif()
