# SPDX-License-Identifier: Apache-2.0
# Micro-benchmark of the core: clamp, traversal, merge.
add_executable(pnt_core_bench ${CMAKE_CURRENT_LIST_DIR}/core_bench.c)
target_link_libraries(pnt_core_bench PRIVATE pnt::pnt Threads::Threads m)
find_package(Threads REQUIRED)
