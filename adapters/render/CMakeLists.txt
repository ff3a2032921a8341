# SPDX-License-Identifier: Apache-2.0
# adapters/render: pnt-render, a progressive volumetric path tracer on pnt.
#   PNT_WITH_OPENEXR (ON when OpenEXR's CMake config is found): EXR output.
#   PNT_WITH_PNG     (ON when libpng is found): the PNG preview.
# Needs the scalar trackers (pnt_trackers) and test media (pnt_media); the
# .vdb/.nvdb media come from adapters/vdb (pnt_vdb) when it was built.
if(NOT TARGET pnt_trackers OR NOT TARGET pnt_media OR NOT TARGET pnt_vdb OR NOT TARGET pnt_simd)
  message(STATUS "pnt render: needs pnt_trackers, pnt_media, pnt_vdb and pnt_simd -> pnt-render SKIPPED")
  return()
endif()
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)

find_package(OpenEXR CONFIG QUIET)
if(OpenEXR_FOUND)
  set(_pnt_exr_default ON)
else()
  set(_pnt_exr_default OFF)
endif()
option(PNT_WITH_OPENEXR "pnt-render writes OpenEXR images" ${_pnt_exr_default})
find_package(PNG QUIET)
if(PNG_FOUND)
  set(_pnt_png_default ON)
else()
  set(_pnt_png_default OFF)
endif()
option(PNT_WITH_PNG "pnt-render writes PNG previews" ${_pnt_png_default})

add_library(pnt_render_core STATIC
  src/scene_parser.cpp
  src/scene_params.cpp
  src/text_file.cpp
  src/medium.cpp
  src/render.cpp
  src/render_passes.cpp
  src/render_film.cpp
  src/render_checkpoint.cpp
  src/render_simd.cpp
  src/render_bounce.cpp
  src/progress.cpp
  src/options.cpp
  src/checkpoint_io.cpp
  src/fingerprint.cpp
  src/render_dist.cpp
)
# Only include/ is public: src/ (which holds a math.h) stays private; the
# tests that reach into the renderer's internals add it themselves.
target_include_directories(pnt_render_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PNT_INTERNAL_INCLUDE_DIR})
target_link_libraries(pnt_render_core PUBLIC pnt::cpp pnt::trackers pnt::media pnt::vdb pnt::pnt
                      Threads::Threads ZLIB::ZLIB)
add_library(pnt::render ALIAS pnt_render_core)
set(PNT_RENDER_PRIVATE_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src CACHE INTERNAL
    "pnt-render's private sources, for its white-box tests")
# The SIMD fast path (render_simd.cpp).
target_link_libraries(pnt_render_core PUBLIC pnt::simd)
target_compile_options(pnt_render_core PRIVATE ${PNT_WARNINGS})

if(PNT_WITH_OPENEXR)
  message(STATUS "pnt render: OpenEXR found -> EXR output enabled")
  target_sources(pnt_render_core PRIVATE src/exr_io.cpp)
  target_link_libraries(pnt_render_core PUBLIC OpenEXR::OpenEXR)
else()
  message(STATUS "pnt render: OpenEXR not found -> EXR output SKIPPED")
  target_sources(pnt_render_core PRIVATE src/exr_stub.cpp)
endif()
if(PNT_WITH_PNG)
  message(STATUS "pnt render: libpng found -> PNG preview enabled")
  target_sources(pnt_render_core PRIVATE src/png_io.cpp)
  target_link_libraries(pnt_render_core PUBLIC PNG::PNG)
else()
  message(STATUS "pnt render: libpng not found -> PNG preview SKIPPED")
  target_sources(pnt_render_core PRIVATE src/png_stub.cpp)
endif()

# Several processes under mpirun (render_dist.h) when pnt_mpi was built.
if(TARGET pnt_mpi)
  message(STATUS "pnt render: MPI found -> pnt-render runs under mpirun")
  target_sources(pnt_render_core PRIVATE src/render_mpi.cpp)
  target_link_libraries(pnt_render_core PUBLIC pnt::mpi)
else()
  message(STATUS "pnt render: MPI not found -> one process only")
  target_sources(pnt_render_core PRIVATE src/render_mpi_stub.cpp)
endif()

add_executable(pnt-render src/main.cpp)
target_include_directories(pnt-render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                           ${PNT_INTERNAL_INCLUDE_DIR})
target_link_libraries(pnt-render PRIVATE pnt::render)
target_compile_options(pnt-render PRIVATE ${PNT_WARNINGS})
