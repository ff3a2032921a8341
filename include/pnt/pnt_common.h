/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_common.h — versions, status codes and error reporting.
 *
 * Every pnt function that can fail returns a pnt_status. On failure it also
 * stores a human-readable message for the calling thread, readable with
 * pnt_last_error_message(). pnt never aborts, exits or prints on bad input.
 *
 * The only global mutable state of the library is that per-thread message.
 */
#ifndef PNT_COMMON_H
#define PNT_COMMON_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Export macro ------------------------------------------------------- */
#if defined(_WIN32)
#  if defined(PNT_BUILDING_SHARED)
#    define PNT_API __declspec(dllexport)
#  elif defined(PNT_USING_SHARED)
#    define PNT_API __declspec(dllimport)
#  else
#    define PNT_API
#  endif
#elif defined(__GNUC__)
#  define PNT_API __attribute__((visibility("default")))
#else
#  define PNT_API
#endif

/* ---- Versions ----------------------------------------------------------- */
/* Compile-time version of the headers. Compare with pnt_version_number() at
 * run time to detect a mismatched shared library. */
#define PNT_VERSION_MAJOR 0
#define PNT_VERSION_MINOR 3
#define PNT_VERSION_PATCH 0
#define PNT_VERSION_NUMBER \
  (PNT_VERSION_MAJOR * 10000 + PNT_VERSION_MINOR * 100 + PNT_VERSION_PATCH)
/* The ABI version is the shared library's SONAME suffix (libpnt.so.N). It is
 * bumped whenever a public struct changes size or a function disappears. */
#define PNT_ABI_VERSION 2

/* Run-time version of the linked library: MAJOR*10000 + MINOR*100 + PATCH. */
PNT_API unsigned pnt_version_number(void);
/* Run-time version as "MAJOR.MINOR.PATCH"; static storage, never NULL. */
PNT_API const char *pnt_version_string(void);
/* Run-time ABI version of the linked library: the PNT_ABI_VERSION it was
 * built with, i.e. its SONAME suffix. Bindings that mirror the public structs
 * (e.g. ctypes) ask it instead of guessing from a file name. */
PNT_API unsigned pnt_abi_version(void);

/* ---- Status codes ------------------------------------------------------- */
typedef enum pnt_status {
  PNT_OK = 0,
  PNT_ERROR_INVALID_ARGUMENT = 1, /* NULL pointer, NaN/Inf, degenerate box...*/
  PNT_ERROR_OUT_OF_MEMORY = 2,    /* an allocation failed; nothing changed   */
  PNT_ERROR_TOO_LARGE = 3,        /* resolution or size beyond the limits    */
  PNT_ERROR_IO = 4,               /* open/read/write/rename failed           */
  PNT_ERROR_CORRUPT_DATA = 5,     /* truncated file, bad magic or checksum   */
  PNT_ERROR_UNSUPPORTED_VERSION = 6, /* file written by a newer format       */
  PNT_ERROR_MISMATCH = 7,         /* objects that must match do not (grids,
                                     recorders, array lengths)               */
  PNT_ERROR_OUT_OF_RANGE = 8,     /* a point or cell outside the grid        */
  PNT_ERROR_CANCELLED = 9         /* the caller asked to stop (a flag, a
                                     signal); the work was not finished    */
} pnt_status;

/* A short constant description of a status ("invalid argument", ...); never
 * NULL, also for unknown values. */
PNT_API const char *pnt_status_string(pnt_status status);

/* The message of the last failing pnt call on the calling thread, or "" if
 * none failed yet. Valid until the next failing pnt call on this thread.
 * Successful calls do not clear it (read it right after a failure). */
PNT_API const char *pnt_last_error_message(void);

/* Clears the calling thread's last error message. */
PNT_API void pnt_clear_last_error(void);

/* Sets the calling thread's message, printf-style (truncated to 511 bytes),
 * and returns `status` unchanged, so a failing call can end with
 * `return pnt_set_error(PNT_ERROR_IO, "cannot open %s", path);`.
 * This is the one error channel of pnt: the adapters (trackers, media, SIMD,
 * OpenCL, VDB, renderers) and code that embeds pnt report through it, so a
 * user always reads pnt_last_error_message() after any failing pnt call.
 * An argument may point into the current message (it is formatted into a
 * local buffer first). A NULL format clears the message. Thread-safe: it
 * touches only the calling thread's message. */
PNT_API pnt_status pnt_set_error(pnt_status status, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#ifdef __cplusplus
}
#endif

#endif /* PNT_COMMON_H */
