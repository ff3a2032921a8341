# SPDX-License-Identifier: Apache-2.0
# Tests. Labels used by scripts/test.sh:
#   threaded  - also run under ThreadSanitizer
#   nosan     - skipped in sanitizer builds (too slow there, or nothing to find)
find_package(GTest REQUIRED)
include(GoogleTest)

# The core's own tests, fuzz-corpus replays and packaging checks.
foreach(part core fuzz packaging headers house)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()

# Adapter tests, only when the adapters are built.
if(PNT_BUILD_ADAPTERS)
  set(_pnt_test_parts cpp trackers simd opencl mpi vdb render pbrt)
  if(PNT_PBRT_ONLY)
    set(_pnt_test_parts cpp pbrt)  # the adapters configured (adapters/CMakeLists.txt)
  endif()
  foreach(part IN LISTS _pnt_test_parts)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
      add_subdirectory(${part})
    endif()
  endforeach()
endif()
