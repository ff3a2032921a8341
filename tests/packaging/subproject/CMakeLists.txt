# SPDX-License-Identifier: Apache-2.0
# A parent project that adds pnt with add_subdirectory, as pbrt-v4's patch
# does (pbrt_patch/): pnt then configures only the core and pnt::pbrt, and
# probes none of the other adapters' packages. Configure-only (no build).
#   cmake -S tests/packaging/subproject -B <dir> -DPNT_SOURCE_DIR=<pnt>
#         [-DPNT_PBRT_ONLY=OFF -DEXPECT_ALL=ON]
cmake_minimum_required(VERSION 3.20)
project(pnt_subproject_check LANGUAGES C CXX)
option(EXPECT_ALL "Expect every adapter (the parent set PNT_PBRT_ONLY OFF)" OFF)

set(PNT_BUILD_TESTS OFF CACHE BOOL "" FORCE)  # what the patch sets
set(PNT_BUILD_BENCH OFF CACHE BOOL "" FORCE)
add_subdirectory(${PNT_SOURCE_DIR} pnt EXCLUDE_FROM_ALL)

foreach(t pnt::pnt pnt::cpp pnt::pbrt pnt_pbrt_volume)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "subproject: ${t} is missing")
  endif()
endforeach()
# Packages only the other adapters look for (vdb, render, simd, opencl, mpi).
set(others OpenVDB TBB OpenEXR PNG ZLIB hwy OpenCL MPI)
get_property(found GLOBAL PROPERTY PACKAGES_FOUND)
get_property(missing GLOBAL PROPERTY PACKAGES_NOT_FOUND)
set(probed ${found} ${missing})
set(extra "")
foreach(p IN LISTS others)
  if(p IN_LIST probed)
    list(APPEND extra ${p})
  endif()
endforeach()
set(adapters "")
foreach(t pnt_media pnt_trackers pnt_render_core pnt_vdb)
  if(TARGET ${t})
    list(APPEND adapters ${t})
  endif()
endforeach()
if(EXPECT_ALL)
  if(NOT adapters)
    message(FATAL_ERROR "subproject: PNT_PBRT_ONLY OFF configured no other adapter")
  endif()
elseif(extra OR adapters)
  message(FATAL_ERROR "subproject: pnt configured more than the core and pnt::pbrt: "
                      "packages probed [${extra}], targets [${adapters}]")
endif()
message(STATUS "subproject: packages probed: ${probed}")
