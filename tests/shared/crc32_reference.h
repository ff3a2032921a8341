/* SPDX-License-Identifier: Apache-2.0 */
/* crc32_reference.h — the CRC-32 that ends pnt's saved grids and schedule
 * states, written here independently of the library's (lib/crc32.c), for
 * the tests and fuzz targets that forge or repair such files. C and C++. */
#ifndef PNT_TEST_CRC32_REFERENCE_H
#define PNT_TEST_CRC32_REFERENCE_H

#include <stddef.h>
#include <stdint.h>

/* CRC-32 (IEEE 802.3, reflected 0xEDB88320), bit by bit. */
static inline uint32_t test_crc32_ieee(const unsigned char *p, size_t n) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

/* Makes the last 4 of the `size` bytes the CRC of the others, little-
 * endian, as the files carry it (fewer than 4 bytes: nothing to do). */
static inline void test_set_trailing_crc(unsigned char *bytes, size_t size) {
  if (size < 4) return;
  const uint32_t crc = test_crc32_ieee(bytes, size - 4);
  for (int i = 0; i < 4; ++i) bytes[size - 4 + (size_t)i] = (unsigned char)(crc >> (8 * i));
}

#endif
