# SPDX-License-Identifier: Apache-2.0
# libpnt: the C11 core. Static and shared builds of the same sources; the
# shared one exports only pnt_* symbols and carries the ABI version in its
# SONAME.
set(PNT_CORE_SOURCES
  error.c
  version.c
  grid.c
  traversal.c
  recorder.c
  pass.c
  learn.c
  control.c
  schedule.c
  schedule_state.c
  io.c
  file_guard.c
  crc32.c
)

add_library(pnt_objects OBJECT ${PNT_CORE_SOURCES})
target_include_directories(pnt_objects PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_options(pnt_objects PRIVATE ${PNT_WARNINGS})
target_compile_definitions(pnt_objects PRIVATE PNT_BUILDING_SHARED)
set_target_properties(pnt_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

add_library(pnt_static STATIC $<TARGET_OBJECTS:pnt_objects>)
add_library(pnt_shared SHARED $<TARGET_OBJECTS:pnt_objects>)
foreach(t pnt_static pnt_shared)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  set_target_properties(${t} PROPERTIES OUTPUT_NAME pnt)
  target_link_libraries(${t} PRIVATE m)
endforeach()
set_target_properties(pnt_shared PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION 2
  LINK_FLAGS "-Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/pnt.map")
set_property(TARGET pnt_shared APPEND PROPERTY LINK_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/pnt.map)

# In-tree users link the static library (no rpath games in tests).
add_library(pnt::pnt ALIAS pnt_static)
add_library(pnt::pnt_shared ALIAS pnt_shared)
