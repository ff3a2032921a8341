# SPDX-License-Identifier: Apache-2.0
# Benchmark and experiment programs (not tests: they print tables).
file(GLOB PNT_BENCH_PARTS "${CMAKE_CURRENT_SOURCE_DIR}/*.cmake")
list(SORT PNT_BENCH_PARTS)
foreach(part ${PNT_BENCH_PARTS})
  include(${part})
endforeach()
