# SPDX-License-Identifier: Apache-2.0
# pnt-bench-traversal: the segment iterator vs a plain float 3D-DDA, side by
# side on 16^3, 64^3 and 128^3 grids (ns per segment).
add_executable(pnt-bench-traversal ${CMAKE_CURRENT_LIST_DIR}/traversal/bench_traversal.c)
target_link_libraries(pnt-bench-traversal PRIVATE pnt::pnt m)
