# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.20)
project(pnt VERSION 0.3.0 DESCRIPTION "progressive null-tracking" LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(PNT_BUILD_ADAPTERS "Build the adapters (trackers, media, renderer)" ON)
option(PNT_BUILD_TESTS "Build the tests" ON)
option(PNT_BUILD_BENCH "Build the benchmark programs" ON)
# A parent project that adds pnt with add_subdirectory (pbrt-v4's patch,
# pbrt_patch/) needs only the core and pnt::pbrt: the other adapters'
# package probes (OpenVDB, TBB, Boost, OpenEXR, libpng, ...) are skipped.
# Set it OFF in the parent for every adapter.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(_pnt_subproject OFF)
else()
  set(_pnt_subproject ON)
endif()
option(PNT_PBRT_ONLY "Configure only the core and pnt::pbrt (default: ON when pnt is a subproject)"
       ${_pnt_subproject})
set(PNT_SANITIZE "" CACHE STRING
    "Sanitizers for every target: empty, 'address,undefined' or 'thread'")

if(PNT_SANITIZE)
  add_compile_options(-fsanitize=${PNT_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${PNT_SANITIZE})
endif()

set(PNT_WARNINGS -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
# Internal headers the core shares with the adapters (pnt_fail.h): never
# installed, added PRIVATE by each adapter.
set(PNT_INTERNAL_INCLUDE_DIR ${PROJECT_SOURCE_DIR}/lib/internal)

add_subdirectory(lib)
if(PNT_BUILD_ADAPTERS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/adapters/CMakeLists.txt")
  add_subdirectory(adapters)
endif()
if(PNT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PNT_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
include(PntInstall OPTIONAL)
