/* SPDX-License-Identifier: Apache-2.0 */
/* Errors of the OpenCL adapter: one table gives each OpenCL error code its
 * name and its pnt_status; pnt_cl_report puts the failed call, the name and
 * the code in the core's one channel (pnt_fail). pnt_cl_args sets a
 * kernel's arguments in order and keeps the first failure, so no
 * clSetKernelArg result is dropped. */
#include <stdarg.h>
#include <stdio.h>

#include "cl_internal.h"

/* Device or host memory ran out: OUT_OF_MEMORY. A bad handle, argument or
 * kernel (a bug of the caller or of this adapter): INVALID_ARGUMENT. A size
 * beyond what the device allows: TOO_LARGE. A program that does not build:
 * CORRUPT_DATA (as pnt_cl_get_program). No device or compiler:
 * UNSUPPORTED_VERSION (as a missing platform). Anything else, e.g. a kernel
 * that failed on the device: IO (the device is the far side of the call). */
#define PNT_CL_ERRORS(X)                                              \
  X(CL_SUCCESS, PNT_OK)                                               \
  X(CL_DEVICE_NOT_FOUND, PNT_ERROR_UNSUPPORTED_VERSION)               \
  X(CL_DEVICE_NOT_AVAILABLE, PNT_ERROR_UNSUPPORTED_VERSION)           \
  X(CL_COMPILER_NOT_AVAILABLE, PNT_ERROR_UNSUPPORTED_VERSION)         \
  X(CL_MEM_OBJECT_ALLOCATION_FAILURE, PNT_ERROR_OUT_OF_MEMORY)        \
  X(CL_OUT_OF_RESOURCES, PNT_ERROR_OUT_OF_MEMORY)                     \
  X(CL_OUT_OF_HOST_MEMORY, PNT_ERROR_OUT_OF_MEMORY)                   \
  X(CL_PROFILING_INFO_NOT_AVAILABLE, PNT_ERROR_IO)                    \
  X(CL_MEM_COPY_OVERLAP, PNT_ERROR_INVALID_ARGUMENT)                  \
  X(CL_BUILD_PROGRAM_FAILURE, PNT_ERROR_CORRUPT_DATA)                 \
  X(CL_MAP_FAILURE, PNT_ERROR_IO)                                     \
  X(CL_MISALIGNED_SUB_BUFFER_OFFSET, PNT_ERROR_INVALID_ARGUMENT)      \
  X(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST, PNT_ERROR_IO)       \
  X(CL_COMPILE_PROGRAM_FAILURE, PNT_ERROR_CORRUPT_DATA)               \
  X(CL_LINK_PROGRAM_FAILURE, PNT_ERROR_CORRUPT_DATA)                  \
  X(CL_INVALID_VALUE, PNT_ERROR_INVALID_ARGUMENT)                     \
  X(CL_INVALID_DEVICE_TYPE, PNT_ERROR_INVALID_ARGUMENT)               \
  X(CL_INVALID_PLATFORM, PNT_ERROR_INVALID_ARGUMENT)                  \
  X(CL_INVALID_DEVICE, PNT_ERROR_INVALID_ARGUMENT)                    \
  X(CL_INVALID_CONTEXT, PNT_ERROR_INVALID_ARGUMENT)                   \
  X(CL_INVALID_QUEUE_PROPERTIES, PNT_ERROR_INVALID_ARGUMENT)          \
  X(CL_INVALID_COMMAND_QUEUE, PNT_ERROR_INVALID_ARGUMENT)             \
  X(CL_INVALID_HOST_PTR, PNT_ERROR_INVALID_ARGUMENT)                  \
  X(CL_INVALID_MEM_OBJECT, PNT_ERROR_INVALID_ARGUMENT)                \
  X(CL_INVALID_BINARY, PNT_ERROR_CORRUPT_DATA)                        \
  X(CL_INVALID_BUILD_OPTIONS, PNT_ERROR_INVALID_ARGUMENT)             \
  X(CL_INVALID_PROGRAM, PNT_ERROR_INVALID_ARGUMENT)                   \
  X(CL_INVALID_PROGRAM_EXECUTABLE, PNT_ERROR_INVALID_ARGUMENT)        \
  X(CL_INVALID_KERNEL_NAME, PNT_ERROR_INVALID_ARGUMENT)               \
  X(CL_INVALID_KERNEL_DEFINITION, PNT_ERROR_INVALID_ARGUMENT)         \
  X(CL_INVALID_KERNEL, PNT_ERROR_INVALID_ARGUMENT)                    \
  X(CL_INVALID_ARG_INDEX, PNT_ERROR_INVALID_ARGUMENT)                 \
  X(CL_INVALID_ARG_VALUE, PNT_ERROR_INVALID_ARGUMENT)                 \
  X(CL_INVALID_ARG_SIZE, PNT_ERROR_INVALID_ARGUMENT)                  \
  X(CL_INVALID_KERNEL_ARGS, PNT_ERROR_INVALID_ARGUMENT)               \
  X(CL_INVALID_WORK_DIMENSION, PNT_ERROR_INVALID_ARGUMENT)            \
  X(CL_INVALID_WORK_GROUP_SIZE, PNT_ERROR_TOO_LARGE)                  \
  X(CL_INVALID_WORK_ITEM_SIZE, PNT_ERROR_TOO_LARGE)                   \
  X(CL_INVALID_GLOBAL_OFFSET, PNT_ERROR_INVALID_ARGUMENT)             \
  X(CL_INVALID_EVENT_WAIT_LIST, PNT_ERROR_INVALID_ARGUMENT)           \
  X(CL_INVALID_EVENT, PNT_ERROR_INVALID_ARGUMENT)                     \
  X(CL_INVALID_OPERATION, PNT_ERROR_INVALID_ARGUMENT)                 \
  X(CL_INVALID_BUFFER_SIZE, PNT_ERROR_TOO_LARGE)                      \
  X(CL_INVALID_GLOBAL_WORK_SIZE, PNT_ERROR_TOO_LARGE)                 \
  X(CL_INVALID_PROPERTY, PNT_ERROR_INVALID_ARGUMENT)

const char *pnt_cl_error_string(cl_int err) {
  switch (err) {
#define PNT_CL_NAME(code, status) case code: return #code;
    PNT_CL_ERRORS(PNT_CL_NAME)
#undef PNT_CL_NAME
    case -1001: return "CL_PLATFORM_NOT_FOUND_KHR (no OpenCL platform installed)";
    default: return "unknown OpenCL error";
  }
}

pnt_status pnt_cl_status(cl_int err) {
  switch (err) {
#define PNT_CL_STATUS(code, status) case code: return status;
    PNT_CL_ERRORS(PNT_CL_STATUS)
#undef PNT_CL_STATUS
    case -1001: return PNT_ERROR_UNSUPPORTED_VERSION;
    default: return PNT_ERROR_IO;
  }
}

pnt_status pnt_cl_report(cl_int err, const char *format, ...) {
  char what[256];
  va_list args;
  va_start(args, format);
  vsnprintf(what, sizeof what, format, args);
  va_end(args);
  const pnt_status st = pnt_cl_status(err);
  return pnt_fail(st == PNT_OK ? PNT_ERROR_IO : st, "%s: %s (%d)", what,
                  pnt_cl_error_string(err), (int)err);
}

void pnt_cl_args_begin(pnt_cl_args *args, cl_kernel kernel) {
  args->kernel = kernel;
  args->next = 0;
  args->failed = 0;
  args->err = CL_SUCCESS;
}

void pnt_cl_arg(pnt_cl_args *args, size_t size, const void *value) {
  const cl_uint index = args->next++;
  const cl_int err = clSetKernelArg(args->kernel, index, size, value);
  if (err != CL_SUCCESS && args->err == CL_SUCCESS) { /* the first one counts */
    args->err = err;
    args->failed = index;
  }
}

pnt_status pnt_cl_args_status(const pnt_cl_args *args, const char *kernel_name) {
  if (args->err == CL_SUCCESS) return PNT_OK;
  return pnt_cl_report(args->err, "clSetKernelArg(%s, argument %u of %u)", kernel_name,
                       (unsigned)args->failed, (unsigned)args->next);
}
