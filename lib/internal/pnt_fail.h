/* SPDX-License-Identifier: Apache-2.0 */
/* pnt_fail.h — the one internal name for reporting an error, shared by the
 * core and every adapter (not installed, not part of the ABI).
 *
 * `return pnt_fail(PNT_ERROR_IO, "cannot open %s", path);` stores the
 * printf-style message in the core's per-thread channel (pnt_set_error,
 * pnt_common.h; read back with pnt_last_error_message) and returns the
 * status. An argument may be the current message (the core formats into a
 * local buffer first). No adapter keeps a wrapper of its own
 * (scripts/check-house.sh). */
#ifndef PNT_FAIL_H
#define PNT_FAIL_H

#include <pnt/pnt_common.h>

#define pnt_fail pnt_set_error

#endif /* PNT_FAIL_H */
