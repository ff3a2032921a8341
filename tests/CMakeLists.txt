# Tests. Labels used by scripts/test.sh:
#   threaded  - also run under ThreadSanitizer
#   nosan     - skipped in sanitizer builds (too slow there, or nothing to find)
find_package(GTest REQUIRED)
include(GoogleTest)

# Core unit tests (C API driven from C++ GoogleTest).
add_subdirectory(core)

foreach(part trackers simd opencl vdb render pbrt packaging)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
