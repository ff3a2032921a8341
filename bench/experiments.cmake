# SPDX-License-Identifier: Apache-2.0
# pnt-experiments: the paper's central comparison (relMSE vs evaluations,
# majorant discovery, bias of the progressive average) on the test media,
# with the discovery-probe variants of the scalar trackers.
# Run it with scripts/experiments.sh (tables + PNG plots in out/experiments).
if(TARGET pnt_trackers AND TARGET pnt_media)
  find_package(Threads REQUIRED)
  add_executable(pnt-experiments ${CMAKE_CURRENT_LIST_DIR}/experiments/experiments.c)
  target_link_libraries(pnt-experiments PRIVATE pnt::trackers pnt::media Threads::Threads m)
  target_compile_options(pnt-experiments PRIVATE ${PNT_WARNINGS})
  # residual ratio tracking over the learned control beside ratio tracking
  add_executable(pnt-experiments-residual ${CMAKE_CURRENT_LIST_DIR}/experiments/residual.c)
  target_link_libraries(pnt-experiments-residual PRIVATE pnt::trackers pnt::media Threads::Threads m)
  target_compile_options(pnt-experiments-residual PRIVATE ${PNT_WARNINGS})
endif()
