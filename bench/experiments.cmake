# SPDX-License-Identifier: Apache-2.0
# pnt-experiments: the paper's central comparison (relMSE vs evaluations,
# majorant discovery, bias of the progressive average) on the test media,
# with the discovery-probe variants of the scalar trackers.
# Run it with scripts/experiments.sh (tables + PNG plots in out/experiments).
if(TARGET pnt_trackers AND TARGET pnt_media)
  find_package(Threads REQUIRED)
  # what both programs share (bench_common.h): rays' stream, curve reading,
  # list parsing, the thread pool
  add_library(pnt_bench_experiments_common STATIC ${CMAKE_CURRENT_LIST_DIR}/experiments/bench_common.c)
  target_link_libraries(pnt_bench_experiments_common PUBLIC Threads::Threads m)
  target_compile_options(pnt_bench_experiments_common PRIVATE ${PNT_WARNINGS})
  add_executable(pnt-experiments ${CMAKE_CURRENT_LIST_DIR}/experiments/experiments.c)
  target_link_libraries(pnt-experiments PRIVATE pnt_bench_experiments_common pnt::trackers pnt::media)
  target_compile_options(pnt-experiments PRIVATE ${PNT_WARNINGS})
  # residual ratio tracking over the learned control beside ratio tracking
  add_executable(pnt-experiments-residual ${CMAKE_CURRENT_LIST_DIR}/experiments/residual.c)
  target_link_libraries(pnt-experiments-residual PRIVATE pnt_bench_experiments_common pnt::trackers pnt::media)
  target_compile_options(pnt-experiments-residual PRIVATE ${PNT_WARNINGS})
endif()
