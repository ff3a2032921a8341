// SPDX-License-Identifier: Apache-2.0
// The OpenCL test programs' one context: created once per test program
// (a GoogleTest environment) on the default device, PoCL here; g_ctx is it.
// Include it in one translation unit per test executable.
#pragma once

#include <gtest/gtest.h>

#include <pnt/pnt_opencl.h>

namespace {

pnt_cl_context *g_ctx = nullptr;

class ClEnv : public ::testing::Environment {
 public:
  void SetUp() override {
    pnt_cl_context_desc desc;
    pnt_cl_context_desc_init(&desc);
    ASSERT_EQ(pnt_cl_context_create(&desc, &g_ctx), PNT_OK) << pnt_last_error_message();
  }
  void TearDown() override { pnt_cl_context_destroy(g_ctx); }
};
const auto *g_env = ::testing::AddGlobalTestEnvironment(new ClEnv);

}  // namespace
