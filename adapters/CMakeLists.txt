# SPDX-License-Identifier: Apache-2.0
# Adapters depend on the core, never the reverse. Listed in dependency order;
# each folder owns its CMakeLists.txt and finds its optional dependencies.
foreach(part kernel cpp media trackers simd opencl mpi vdb render pbrt)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
