# SPDX-License-Identifier: Apache-2.0
# pnt_pbrt: the header-only C++17 adapter for pbrt-v4-style renderers.
# It has no pbrt-v4 dependency of its own; pbrt_patch/ wires it into pbrt-v4.
find_package(Threads REQUIRED)

add_library(pnt_pbrt INTERFACE)
target_include_directories(pnt_pbrt INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(pnt_pbrt INTERFACE cxx_std_17)
target_link_libraries(pnt_pbrt INTERFACE pnt::cpp pnt::pnt Threads::Threads)
add_library(pnt::pbrt ALIAS pnt_pbrt)

# Scene tools (test volumes for pbrt_patch/scenes); the .nvdb writer needs
# NanoVDB's headers (libnanovdb-dev), which are header-only.
find_path(PNT_NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h)
add_executable(pnt_pbrt_volume tools/pnt_pbrt_volume.cpp)
target_compile_options(pnt_pbrt_volume PRIVATE ${PNT_WARNINGS})
if(PNT_NANOVDB_INCLUDE_DIR)
  target_include_directories(pnt_pbrt_volume SYSTEM PRIVATE ${PNT_NANOVDB_INCLUDE_DIR})
  target_compile_definitions(pnt_pbrt_volume PRIVATE PNT_HAVE_NANOVDB=1)
endif()

# Installed as pnt::pbrt (find_package(pnt CONFIG COMPONENTS pbrt)), see
# cmake/PntInstall.cmake: the headers and the interface target.
include(GNUInstallDirs)
set_target_properties(pnt_pbrt PROPERTIES EXPORT_NAME pbrt)
target_include_directories(pnt_pbrt INTERFACE
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS pnt_pbrt EXPORT pntTargets)
install(DIRECTORY include/pnt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set_property(GLOBAL APPEND PROPERTY PNT_PACKAGE_DEPENDENCIES "Threads")
