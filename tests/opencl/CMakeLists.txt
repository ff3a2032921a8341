# SPDX-License-Identifier: Apache-2.0
# Tests of the OpenCL tracker on PoCL (or whatever OpenCL device is found).
if(NOT TARGET pnt_opencl)
  return()
endif()
add_executable(pnt_opencl_tests test_cl_record.cpp test_cl_tracker.cpp test_cl_golden.cpp)
target_link_libraries(pnt_opencl_tests PRIVATE pnt::opencl GTest::gtest_main)
target_include_directories(pnt_opencl_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/shared)
if(TARGET pnt_trackers AND TARGET pnt_media)
  target_link_libraries(pnt_opencl_tests PRIVATE pnt::trackers pnt::media)
  target_compile_definitions(pnt_opencl_tests PRIVATE PNT_TEST_HAVE_SCALAR=1)
endif()
target_compile_options(pnt_opencl_tests PRIVATE -Wall -Wextra)
# PoCL compiles each kernel program once (~0.6 s) and caches the binary:
# keep that cache in the build tree so test runs stay fast and hermetic.
# Leak checks stay on: PoCL/LLVM keep allocations alive until exit, which
# tests/lsan.supp suppresses, so a leak in pnt's adapter still fails. (One
# variable per ENVIRONMENT: gtest_discover_tests flattens its PROPERTIES
# list, so a second "A=1;B=2" entry silently lost B and the label.)
set(pocl_cache ${CMAKE_CURRENT_BINARY_DIR}/pocl-cache)
file(MAKE_DIRECTORY ${pocl_cache})
gtest_discover_tests(pnt_opencl_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES ENVIRONMENT "POCL_CACHE_DIR=${pocl_cache}" LABELS opencl)

# The adapter's error mapping and argument checks, and the transmittance
# kernel's scalar struct on the device (internal headers: not the public API).
add_executable(pnt_opencl_error_tests test_cl_errors.cpp)
target_link_libraries(pnt_opencl_error_tests PRIVATE pnt::opencl GTest::gtest_main)
target_include_directories(pnt_opencl_error_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/adapters/opencl/src ${PROJECT_SOURCE_DIR}/adapters/opencl/kernels
  ${PNT_INTERNAL_INCLUDE_DIR})
target_compile_definitions(pnt_opencl_error_tests PRIVATE
  PNT_TEST_TRACE_PARAMS_H="${PROJECT_SOURCE_DIR}/adapters/opencl/kernels/pnt_cl_trace_params.h")
target_compile_options(pnt_opencl_error_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(pnt_opencl_error_tests DISCOVERY_MODE PRE_TEST
  PROPERTIES ENVIRONMENT "POCL_CACHE_DIR=${pocl_cache}" LABELS opencl)

# A renderer-owned density in OpenCL C against the scalar tracker with the
# same density in plain C (shared with tests/simd).
if(TARGET pnt_trackers AND TARGET pnt_media)
  add_executable(pnt_opencl_user_density_tests test_cl_user_density.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../simd/user_density.c)
  target_link_libraries(pnt_opencl_user_density_tests PRIVATE pnt::opencl GTest::gtest_main)
  target_include_directories(pnt_opencl_user_density_tests PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/../simd ${PROJECT_SOURCE_DIR}/tests/shared
    ${PROJECT_SOURCE_DIR}/adapters/simd/include) # pnt_packet_density.h: header only
  target_compile_definitions(pnt_opencl_user_density_tests PRIVATE
    PNT_TEST_USER_RAMP_CL="${CMAKE_CURRENT_SOURCE_DIR}/user_ramp.cl")
  target_compile_options(pnt_opencl_user_density_tests PRIVATE -Wall -Wextra)
  gtest_discover_tests(pnt_opencl_user_density_tests DISCOVERY_MODE PRE_TEST
    PROPERTIES ENVIRONMENT "POCL_CACHE_DIR=${pocl_cache}" LABELS opencl)
endif()

# Bad input to the OpenCL adapter (build options, overflow, the work bound,
# the host's deadline), checked against the scalar trackers' rules.
if(TARGET pnt_trackers AND TARGET pnt_media)
  add_executable(pnt_opencl_bad_input_tests test_cl_bad_input.cpp)
  target_link_libraries(pnt_opencl_bad_input_tests PRIVATE pnt::opencl pnt::trackers pnt::media
    GTest::gtest_main)
  target_compile_options(pnt_opencl_bad_input_tests PRIVATE -Wall -Wextra)
  gtest_discover_tests(pnt_opencl_bad_input_tests DISCOVERY_MODE PRE_TEST
    PROPERTIES ENVIRONMENT "POCL_CACHE_DIR=${pocl_cache}" LABELS opencl)
endif()

# The NanoVDB density on the device (PNanoVDB.h), against the scalar tracker
# on adapters/vdb's pnt_vdb_density; the fog sphere helper is shared with
# tests/simd.
find_path(PNT_CL_TEST_NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h)
if(TARGET pnt_vdb AND PNT_PNANOVDB_HEADER AND PNT_CL_TEST_NANOVDB_INCLUDE_DIR)
  add_executable(pnt_opencl_nanovdb_tests test_cl_nanovdb.cpp)
  target_link_libraries(pnt_opencl_nanovdb_tests PRIVATE pnt::opencl pnt::trackers pnt::vdb
    GTest::gtest_main)
  target_include_directories(pnt_opencl_nanovdb_tests PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/../simd ${PNT_CL_TEST_NANOVDB_INCLUDE_DIR})
  target_compile_options(pnt_opencl_nanovdb_tests PRIVATE -Wall -Wextra)
  gtest_discover_tests(pnt_opencl_nanovdb_tests DISCOVERY_MODE PRE_TEST
    PROPERTIES ENVIRONMENT "POCL_CACHE_DIR=${pocl_cache}" LABELS opencl)
endif()
