/* SPDX-License-Identifier: Apache-2.0 */
/* Status strings and the per-thread last-error message. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "pnt_internal.h"

#define PNT_MESSAGE_CAPACITY 512

/* The library's only mutable global state: one message per thread. */
static _Thread_local char pnt_last_message[PNT_MESSAGE_CAPACITY];

const char *pnt_status_string(pnt_status status) {
  switch (status) {
  case PNT_OK: return "ok";
  case PNT_ERROR_INVALID_ARGUMENT: return "invalid argument";
  case PNT_ERROR_OUT_OF_MEMORY: return "out of memory";
  case PNT_ERROR_TOO_LARGE: return "too large";
  case PNT_ERROR_IO: return "input/output error";
  case PNT_ERROR_CORRUPT_DATA: return "corrupt data";
  case PNT_ERROR_UNSUPPORTED_VERSION: return "unsupported version";
  case PNT_ERROR_MISMATCH: return "mismatch";
  case PNT_ERROR_OUT_OF_RANGE: return "out of range";
  case PNT_ERROR_CANCELLED: return "cancelled";
  }
  return "unknown status";
}

const char *pnt_last_error_message(void) { return pnt_last_message; }

void pnt_clear_last_error(void) { pnt_last_message[0] = '\0'; }

pnt_status pnt_set_error(pnt_status status, const char *format, ...) {
  if (!format) {
    pnt_last_message[0] = '\0';
    return status;
  }
  /* Format into a local buffer first: an argument may be the current
   * message itself (a wrapper adding context to an inner error). */
  char message[PNT_MESSAGE_CAPACITY];
  va_list args;
  va_start(args, format);
  vsnprintf(message, sizeof message, format, args);
  va_end(args);
  memcpy(pnt_last_message, message, sizeof message);
  return status;
}
