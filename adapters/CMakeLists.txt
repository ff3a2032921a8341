# SPDX-License-Identifier: Apache-2.0
# Adapters depend on the core, never the reverse. Listed in dependency order;
# each folder owns its CMakeLists.txt and finds its optional dependencies.
set(_pnt_parts cpp media trackers simd opencl mpi vdb render pbrt)
if(PNT_PBRT_ONLY)
  set(_pnt_parts cpp pbrt)  # pnt::pbrt's dependencies only (top-level CMakeLists.txt)
endif()
foreach(part IN LISTS _pnt_parts)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
