// SPDX-License-Identifier: Apache-2.0
// The OpenCL adapter's error reporting, named after the defects it had:
// every kernel failure was reported as OUT_OF_MEMORY, and only the last
// clSetKernelArg result of a launch was looked at (a failing argument in the
// middle went unnoticed). Also: the transmittance kernel's scalar struct has
// the same layout on the host and on the device.
#include <gtest/gtest.h>

#include "cl_test_env.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

extern "C" {
#include "cl_internal.h"
#include "pnt_cl_trace_params.h"
}

namespace {

struct Row {
  cl_int code;
  pnt_status status;
};

// One row per class of the mapping (cl_error.c), the three memory codes
// each.
const Row kMapping[] = {
    {CL_SUCCESS, PNT_OK},
    {CL_OUT_OF_RESOURCES, PNT_ERROR_OUT_OF_MEMORY},
    {CL_OUT_OF_HOST_MEMORY, PNT_ERROR_OUT_OF_MEMORY},
    {CL_MEM_OBJECT_ALLOCATION_FAILURE, PNT_ERROR_OUT_OF_MEMORY},
    {CL_INVALID_ARG_SIZE, PNT_ERROR_INVALID_ARGUMENT},
    {CL_INVALID_ARG_VALUE, PNT_ERROR_INVALID_ARGUMENT},
    {CL_INVALID_ARG_INDEX, PNT_ERROR_INVALID_ARGUMENT},
    {CL_INVALID_KERNEL, PNT_ERROR_INVALID_ARGUMENT},
    {CL_INVALID_KERNEL_ARGS, PNT_ERROR_INVALID_ARGUMENT},
    {CL_INVALID_MEM_OBJECT, PNT_ERROR_INVALID_ARGUMENT},
    {CL_INVALID_COMMAND_QUEUE, PNT_ERROR_INVALID_ARGUMENT},
    {CL_INVALID_BUFFER_SIZE, PNT_ERROR_TOO_LARGE},
    {CL_INVALID_WORK_GROUP_SIZE, PNT_ERROR_TOO_LARGE},
    {CL_BUILD_PROGRAM_FAILURE, PNT_ERROR_CORRUPT_DATA},
    {CL_DEVICE_NOT_AVAILABLE, PNT_ERROR_UNSUPPORTED_VERSION},
    {-1001, PNT_ERROR_UNSUPPORTED_VERSION},
    {CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST, PNT_ERROR_IO},
    {-9999, PNT_ERROR_IO},  // not an OpenCL code at all
};

TEST(ClErrors, KernelFailuresAreNotAllOutOfMemory) {
  for (const Row &r : kMapping)
    EXPECT_EQ(r.status, pnt_cl_status(r.code)) << "code " << r.code << " ("
                                               << pnt_cl_error_string(r.code) << ")";
}

TEST(ClErrors, TheMessageNamesTheCallTheErrorAndItsCode) {
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_cl_report(CL_INVALID_KERNEL, "clFoo(%s)", "bar"));
  EXPECT_STREQ("clFoo(bar): CL_INVALID_KERNEL (-48)", pnt_last_error_message());
  EXPECT_EQ(PNT_ERROR_IO, pnt_cl_report(-9999, "clBaz"));
  EXPECT_STREQ("clBaz: unknown OpenCL error (-9999)", pnt_last_error_message());
  // A report is a failure: CL_SUCCESS never turns into PNT_OK there.
  EXPECT_NE(PNT_OK, pnt_cl_report(CL_SUCCESS, "nothing"));
}

cl_kernel BuildKernel(const std::string &source, const char *name, cl_program *program) {
  const char *src = source.c_str();
  cl_int err;
  *program = clCreateProgramWithSource(g_ctx->context, 1, &src, nullptr, &err);
  EXPECT_EQ(CL_SUCCESS, err);
  err = clBuildProgram(*program, 1, &g_ctx->device, "-cl-std=CL1.2", nullptr, nullptr);
  EXPECT_EQ(CL_SUCCESS, err);
  cl_kernel k = clCreateKernel(*program, name, &err);
  EXPECT_EQ(CL_SUCCESS, err);
  return k;
}

// Argument 1 of 3 gets a value of the wrong size (CL_INVALID_ARG_SIZE on
// PoCL and every conforming driver); the arguments after it succeed. The
// launch must report argument 1, not the last argument's success.
TEST(ClErrors, AFailingKernelArgumentInTheMiddleIsReported) {
  cl_program program;
  cl_kernel k = BuildKernel(
      "__kernel void three(__global float *a, uint n, __global float *b) {"
      "  if (get_global_id(0) < n) b[get_global_id(0)] = a[get_global_id(0)]; }",
      "three", &program);
  ASSERT_NE(nullptr, k);
  cl_mem buf = nullptr;
  const cl_ulong wrong = 4;  // 8 bytes for a 4-byte uint
  pnt_cl_args a;
  pnt_cl_args_begin(&a, k);
  pnt_cl_arg(&a, sizeof(cl_mem), &buf);
  pnt_cl_arg(&a, sizeof wrong, &wrong);
  pnt_cl_arg(&a, sizeof(cl_mem), &buf);
  EXPECT_EQ(3u, a.next);
  EXPECT_EQ(PNT_ERROR_INVALID_ARGUMENT, pnt_cl_args_status(&a, "three"));
  const std::string msg = pnt_last_error_message();
  EXPECT_NE(std::string::npos, msg.find("three, argument 1 of 3")) << msg;
  EXPECT_NE(std::string::npos, msg.find("CL_INVALID_ARG_SIZE")) << msg;
  // The defect: the last call's result, all the old code looked at, is a
  // success although argument 1 was never set.
  EXPECT_EQ(CL_INVALID_ARG_SIZE, clSetKernelArg(k, 1, sizeof wrong, &wrong));
  EXPECT_EQ(CL_SUCCESS, clSetKernelArg(k, 2, sizeof(cl_mem), &buf));

  // The same arguments with the right size: no failure.
  const cl_uint right = 4;
  pnt_cl_args_begin(&a, k);
  pnt_cl_arg(&a, sizeof(cl_mem), &buf);
  pnt_cl_arg(&a, sizeof right, &right);
  pnt_cl_arg(&a, sizeof(cl_mem), &buf);
  EXPECT_EQ(PNT_OK, pnt_cl_args_status(&a, "three"));
  clReleaseKernel(k);
  clReleaseProgram(program);
}

// The struct the transmittance kernel takes by value, compiled by the
// device from the same header: every member read back on the device equals
// the host's (a layout difference would shift them).
TEST(ClErrors, TraceParamsHaveTheSameLayoutOnTheDevice) {
  static_assert(sizeof(pnt_cl_trace_params) == PNT_CL_TRACE_PARAMS_WORDS * 4,
                "host layout: 17 packed 4-byte words");
  std::ifstream in(PNT_TEST_TRACE_PARAMS_H);
  ASSERT_TRUE(in.good()) << PNT_TEST_TRACE_PARAMS_H;
  std::stringstream header;
  header << in.rdbuf();
  const std::string source = header.str() +
      "__kernel void echo(const pnt_cl_trace_params P, __global uint *out) {"
      "  for (int a = 0; a < 3; ++a) {"
      "    out[a] = as_uint(P.box_min[a]); out[3 + a] = as_uint(P.box_max[a]);"
      "    out[6 + a] = (uint)P.res[a]; }"
      "  out[9] = P.n; out[10] = P.cell_count; out[11] = (uint)P.estimator;"
      "  out[12] = (uint)P.mode; out[13] = (uint)P.walk_on;"
      "  out[14] = as_uint(P.adaptive_floor); out[15] = as_uint(P.initial_majorant);"
      "  out[16] = as_uint(P.max_work); out[17] = (uint)sizeof(pnt_cl_trace_params); }";
  cl_program program;
  cl_kernel k = BuildKernel(source, "echo", &program);
  ASSERT_NE(nullptr, k);
  pnt_cl_trace_params p;
  uint32_t words[PNT_CL_TRACE_PARAMS_WORDS];
  for (uint32_t i = 0; i < PNT_CL_TRACE_PARAMS_WORDS; ++i) words[i] = 0x01000000u + i;
  std::memcpy(&p, words, sizeof p);  // member i holds the word i: no padding
  cl_int err;
  cl_mem out = clCreateBuffer(g_ctx->context, CL_MEM_WRITE_ONLY, sizeof words + 4, nullptr,
                              &err);
  ASSERT_EQ(CL_SUCCESS, err);
  pnt_cl_args a;
  pnt_cl_args_begin(&a, k);
  pnt_cl_arg(&a, sizeof p, &p);
  pnt_cl_arg(&a, sizeof(cl_mem), &out);
  ASSERT_EQ(PNT_OK, pnt_cl_args_status(&a, "echo")) << pnt_last_error_message();
  const size_t one = 1;
  ASSERT_EQ(CL_SUCCESS, clEnqueueNDRangeKernel(g_ctx->queue, k, 1, nullptr, &one, &one, 0,
                                               nullptr, nullptr));
  uint32_t back[PNT_CL_TRACE_PARAMS_WORDS + 1];
  ASSERT_EQ(CL_SUCCESS, clEnqueueReadBuffer(g_ctx->queue, out, CL_TRUE, 0, sizeof back, back,
                                            0, nullptr, nullptr));
  for (uint32_t i = 0; i < PNT_CL_TRACE_PARAMS_WORDS; ++i)
    EXPECT_EQ(words[i], back[i]) << "member word " << i;
  EXPECT_EQ(sizeof p, back[PNT_CL_TRACE_PARAMS_WORDS]) << "device sizeof";
  clReleaseMemObject(out);
  clReleaseKernel(k);
  clReleaseProgram(program);
}

}  // namespace
