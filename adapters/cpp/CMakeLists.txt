# SPDX-License-Identifier: Apache-2.0
# pnt_cpp (pnt::cpp): the renderer-independent, header-only C++17 layer over
# the C core — RAII handles, per-thread recorders, the scattering clamp and
# the progressive driver (pass plan, media, history) every adapter runs.
find_package(Threads REQUIRED)
include(GNUInstallDirs)

add_library(pnt_cpp INTERFACE)
target_include_directories(pnt_cpp INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(pnt_cpp INTERFACE cxx_std_17)
target_link_libraries(pnt_cpp INTERFACE pnt::pnt Threads::Threads)
add_library(pnt::cpp ALIAS pnt_cpp)

# Installed as pnt::cpp (find_package(pnt CONFIG COMPONENTS cpp)).
set_target_properties(pnt_cpp PROPERTIES EXPORT_NAME cpp)
install(TARGETS pnt_cpp EXPORT pntTargets)
install(DIRECTORY include/pnt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set_property(GLOBAL APPEND PROPERTY PNT_PACKAGE_DEPENDENCIES "Threads")
