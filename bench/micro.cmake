# SPDX-License-Identifier: Apache-2.0
# pnt-guard-cost: fixed-input tracker hot-path run for callgrind comparisons
# of two builds (bench/micro/guard_cost.c).
if(TARGET pnt::trackers AND TARGET pnt::media)
  add_executable(pnt-guard-cost ${CMAKE_CURRENT_LIST_DIR}/micro/guard_cost.c)
  target_link_libraries(pnt-guard-cost PRIVATE pnt::trackers pnt::media m)
endif()

# pnt-clamp-cost: fixed clamp stream, with and without a learned control, for
# callgrind instruction counts (bench/micro/clamp_cost.c).
add_executable(pnt-clamp-cost ${CMAKE_CURRENT_LIST_DIR}/micro/clamp_cost.c)
target_link_libraries(pnt-clamp-cost PRIVATE pnt::pnt)
