/* SPDX-License-Identifier: Apache-2.0 */
/* The host's deadline on device work (pnt_cl_context_set_deadline): a
 * kernel launch is waited for by polling its event, so a kernel that does
 * not finish (an endless loop in a renderer's pnt_density) costs the caller
 * at most the deadline, never a blocked thread. OpenCL 1.2 cannot cancel a
 * running kernel: the launch is kept (event, kernel, buffers) and every
 * later call of the context returns TOO_LARGE until it has ended. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <time.h>

#include "cl_internal.h"

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_seconds(double s) {
  struct timespec ts;
  ts.tv_sec = (time_t)s;
  ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
  nanosleep(&ts, NULL);
}

pnt_status pnt_cl_context_set_deadline(pnt_cl_context *ctx, double seconds) {
  if (!ctx) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "context is NULL");
  if (!(seconds > 0.0)) /* NaN, 0, negative; +INFINITY = no deadline */
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                       "deadline must be > 0 seconds (INFINITY: none), got %g", seconds);
  ctx->deadline_s = seconds;
  return PNT_OK;
}

double pnt_cl_context_deadline(const pnt_cl_context *ctx) {
  return ctx ? ctx->deadline_s : PNT_CL_DEFAULT_DEADLINE_S;
}

int pnt_cl_context_is_stuck(pnt_cl_context *ctx) {
  return ctx && pnt_cl_context_ready(ctx) != PNT_OK;
}

/* Status of an event: CL_COMPLETE (0), a running state (> 0) or an error
 * (< 0, also when the query itself fails). */
static cl_int event_status(cl_event event) {
  cl_int status = CL_COMPLETE;
  const cl_int err = clGetEventInfo(event, CL_EVENT_COMMAND_EXECUTION_STATUS,
                                    sizeof status, &status, NULL);
  return err != CL_SUCCESS ? err : status;
}

pnt_status pnt_cl_context_ready(pnt_cl_context *ctx) {
  if (!ctx->stuck_event) return PNT_OK;
  if (event_status(ctx->stuck_event) > CL_COMPLETE)
    return pnt_fail(PNT_ERROR_TOO_LARGE,
                       "a kernel of this OpenCL context passed its deadline and still runs "
                       "(an endless loop in pnt_density?): the context's queue is blocked "
                       "until it ends (pnt_cl_context_is_stuck)");
  /* It ended after all: release what it kept; the context is usable. */
  clReleaseEvent(ctx->stuck_event);
  ctx->stuck_event = NULL;
  if (ctx->stuck_kernel) clReleaseKernel(ctx->stuck_kernel);
  ctx->stuck_kernel = NULL;
  for (int i = 0; i < ctx->stuck_mem_count; ++i) clReleaseMemObject(ctx->stuck_mems[i]);
  ctx->stuck_mem_count = 0;
  return PNT_OK;
}

pnt_status pnt_cl_wait(pnt_cl_context *ctx, cl_event event, cl_kernel kernel,
                       const cl_mem *mems, int n_mems, const char *what) {
  cl_int status = clFlush(ctx->queue);
  const double start = now_seconds();
  double pause = 20e-6; /* doubles up to 2 ms: short launches return at once */
  if (status == CL_SUCCESS) status = event_status(event);
  while (status > CL_COMPLETE) {
    const double elapsed = now_seconds() - start;
    if (elapsed >= ctx->deadline_s) {
      ctx->stuck_event = event; /* kept with what it uses until it ends */
      ctx->stuck_kernel = kernel;
      ctx->stuck_mem_count = 0;
      for (int i = 0; i < n_mems && i < PNT_CL_MAX_LAUNCH_BUFFERS; ++i)
        if (mems[i]) ctx->stuck_mems[ctx->stuck_mem_count++] = mems[i];
      return pnt_fail(PNT_ERROR_TOO_LARGE,
                         "%s did not finish within the context's deadline of %g s "
                         "(pnt_cl_context_set_deadline; an endless loop in pnt_density?): "
                         "it may still run, and the context refuses device work until "
                         "it ends", what, ctx->deadline_s);
    }
    const double left = ctx->deadline_s - elapsed;
    sleep_seconds(pause < left ? pause : left);
    if (pause < 2e-3) pause *= 2.0;
    status = event_status(event);
  }
  clReleaseEvent(event);
  if (status < 0)
    return pnt_cl_report(status, "%s failed on the device", what);
  return PNT_OK;
}
