# SPDX-License-Identifier: Apache-2.0
# pnt_media: test media with exact answers (density, optical depth, clamped
# depth, per-box maximum), reused by every tracker adapter and test.
add_library(pnt_media STATIC
  src/media_density.c
  src/media_standard.c
  src/media_hard.c
  src/media_quadrature.c
  src/media_depth.c
  src/media_max.c
)
target_include_directories(pnt_media PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${PNT_INTERNAL_INCLUDE_DIR})
target_link_libraries(pnt_media PUBLIC pnt::pnt m)
target_compile_options(pnt_media PRIVATE ${PNT_WARNINGS})
set_target_properties(pnt_media PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(pnt::media ALIAS pnt_media)
