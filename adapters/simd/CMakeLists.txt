# SPDX-License-Identifier: Apache-2.0
# pnt_simd: the SIMD CPU tracker (Google Highway, run-time dispatch across
# AVX-512 / AVX2 / SSE4 / SSSE3 / scalar). Needs the scalar trackers' and
# media's headers (same formulas, same random streams).
find_package(hwy CONFIG QUIET)
if(NOT hwy_FOUND OR NOT TARGET pnt_trackers OR NOT TARGET pnt_media)
  message(STATUS "pnt: Highway or trackers/media missing, skipping adapters/simd")
  return()
endif()
add_library(pnt_simd STATIC src/simd_api.cc src/simd_kernels.cc)
target_include_directories(pnt_simd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PNT_INTERNAL_INCLUDE_DIR})
target_link_libraries(pnt_simd PUBLIC pnt::pnt pnt::trackers pnt::media
  PRIVATE hwy::hwy)
# NanoVDB (header-only) for the nanovdb_grid density, when found.
find_path(PNT_SIMD_NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h)
if(PNT_SIMD_NANOVDB_INCLUDE_DIR)
  target_include_directories(pnt_simd PRIVATE ${PNT_SIMD_NANOVDB_INCLUDE_DIR})
  target_compile_definitions(pnt_simd PRIVATE PNT_SIMD_HAVE_NANOVDB=1)
endif()
# No FMA contraction: the lanes round like the scalar tracker's C code.
target_compile_options(pnt_simd PRIVATE ${PNT_WARNINGS} -ffp-contract=off
  -Wno-conversion -Wno-shadow)
set_target_properties(pnt_simd PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(pnt::simd ALIAS pnt_simd)
