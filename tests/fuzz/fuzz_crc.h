/* SPDX-License-Identifier: Apache-2.0 */
/* fuzz_crc.h — for the targets whose format ends in a CRC-32 (saved grids,
 * schedule states): a second try of each input with its trailing CRC made
 * right, so mutations reach the parser behind the checksum. */
#ifndef PNT_FUZZ_CRC_H
#define PNT_FUZZ_CRC_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../shared/crc32_reference.h" /* also in the standalone fuzz build */
#include "fuzz_input.h"

/* try_load(data, size); then, for 4 <= size <= max_size, try_load of a
 * copy whose last 4 bytes are the CRC of the rest (little-endian). */
static inline void fuzz_try_with_fixed_crc(const uint8_t *data, size_t size, size_t max_size,
                                           void (*try_load)(const uint8_t *, size_t)) {
  try_load(data, size);
  if (size < 4 || size > max_size) return;
  uint8_t *fixed = (uint8_t *)malloc(size);
  FUZZ_CHECK(fixed != NULL, "malloc");
  memcpy(fixed, data, size);
  test_set_trailing_crc(fixed, size);
  try_load(fixed, size);
  free(fixed);
}

#endif
