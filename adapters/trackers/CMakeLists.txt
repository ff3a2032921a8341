# SPDX-License-Identifier: Apache-2.0
# pnt_trackers: the reference scalar C11 trackers (ratio, track-length,
# residual ratio, adaptive ratio; delta and weighted delta free flights) over
# a black-box density, on pnt's segment traversal and clamp queries.
add_library(pnt_trackers STATIC
  src/trackers_common.c
  src/transmittance.c
  src/free_flight.c
  src/discover.c
)
target_include_directories(pnt_trackers PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${PNT_INTERNAL_INCLUDE_DIR})
target_link_libraries(pnt_trackers PUBLIC pnt::pnt PRIVATE m)
target_compile_options(pnt_trackers PRIVATE ${PNT_WARNINGS})
set_target_properties(pnt_trackers PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(pnt::trackers ALIAS pnt_trackers)
