# SPDX-License-Identifier: Apache-2.0
# pnt_kernel: the per-sample tracking specification, header only, in the C
# subset that C11, C++17, OpenCL C 1.2 and CUDA compile (pnt/pnt_kernel.h):
# the estimator / mode / free-flight lists, ray validity, density
# sanitising, the probe decision, the per-point estimator updates, the
# random stream and the cloud noise. The scalar, SIMD and OpenCL trackers
# and the media include it; the Mitsuba helper's constants are checked
# against it (python/tests/test_kernel_constants.py). Not part of the core.
add_library(pnt_kernel INTERFACE)
target_include_directories(pnt_kernel INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_library(pnt::kernel ALIAS pnt_kernel)
