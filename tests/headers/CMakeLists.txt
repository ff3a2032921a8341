# SPDX-License-Identifier: Apache-2.0
# Every public header compiles alone: each C header (*.h) as strict C11 and
# as C++17, each C++ header (*.hpp) as C++17, in a translation unit that
# includes nothing else. A header that leans on an include of its user's
# fails the build here. The headers are globbed, so a new one is covered.
set(_pnt_header_roots ${PROJECT_SOURCE_DIR}/include)
set(_pnt_header_targets pnt::pnt)
foreach(part kernel cpp media trackers simd opencl mpi vdb render pbrt)
  if(TARGET pnt::${part})
    list(APPEND _pnt_header_roots ${PROJECT_SOURCE_DIR}/adapters/${part}/include)
    list(APPEND _pnt_header_targets pnt::${part})
  endif()
endforeach()

set(_pnt_header_sources "")
foreach(root IN LISTS _pnt_header_roots)
  file(GLOB_RECURSE _headers RELATIVE ${root} CONFIGURE_DEPENDS
       ${root}/pnt/*.h ${root}/pnt/*.hpp)
  foreach(h IN LISTS _headers)
    string(MAKE_C_IDENTIFIER "${h}" id)
    set(body "#include <${h}>\nint pnt_header_${id}_compiles;\n")
    if(h MATCHES "\\.h$")
      file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/c/${id}.c CONTENT "${body}")
      list(APPEND _pnt_header_sources ${CMAKE_CURRENT_BINARY_DIR}/c/${id}.c)
    endif()
    file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/cxx/${id}.cpp CONTENT "${body}")
    list(APPEND _pnt_header_sources ${CMAKE_CURRENT_BINARY_DIR}/cxx/${id}.cpp)
  endforeach()
endforeach()

add_library(pnt_headers_alone OBJECT ${_pnt_header_sources})
target_link_libraries(pnt_headers_alone PRIVATE ${_pnt_header_targets})
target_compile_options(pnt_headers_alone PRIVATE -Wall -Wextra
  $<$<COMPILE_LANGUAGE:C>:-pedantic -Werror>)
set_target_properties(pnt_headers_alone PROPERTIES C_STANDARD 11
  C_STANDARD_REQUIRED ON C_EXTENSIONS OFF CXX_STANDARD 17)
