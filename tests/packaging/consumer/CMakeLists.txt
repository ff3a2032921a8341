# SPDX-License-Identifier: Apache-2.0
# An external project that uses an installed pnt through its CMake package.
#   cmake -S . -B b -DCMAKE_PREFIX_PATH=<prefix> [-DPNT_USE_STATIC_LIBS=ON]
cmake_minimum_required(VERSION 3.20)
project(pnt_consumer LANGUAGES C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

find_package(pnt 0.3 CONFIG REQUIRED)
message(STATUS "pnt ${pnt_VERSION} (ABI ${pnt_ABI_VERSION}) from ${pnt_DIR}")

add_executable(consumer consumer.c)
target_compile_options(consumer PRIVATE -Wall -Wextra -Werror -pedantic-errors)
target_link_libraries(consumer PRIVATE pnt::pnt)
