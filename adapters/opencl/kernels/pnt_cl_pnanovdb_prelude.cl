/* SPDX-License-Identifier: Apache-2.0 */
/* pnt_cl_pnanovdb_prelude.cl: what NanoVDB's PNanoVDB.h needs to compile as
 * OpenCL C 1.2. It is prepended to the header at build time
 * (embed_sources.cmake), which also drops the header's `#include
 * <stdint.h>` (OpenCL C has no such header) and puts its lookup tables in
 * __constant memory (OpenCL 1.2 allows no other program-scope variables).
 * PNanoVDB's C path (PNANOVDB_C, 64-bit addresses) is used with a custom
 * buffer: a __global pointer to the grid's 32-bit words. */
#define PNANOVDB_C
#define PNANOVDB_BUF_CUSTOM
#define PNANOVDB_MEMCPY_CUSTOM

/* stdint.h: the fixed-width types of OpenCL C. */
typedef uchar uint8_t;
typedef char int8_t;
typedef ushort uint16_t;
typedef short int16_t;
typedef uint uint32_t;
typedef int int32_t;
typedef ulong uint64_t;
typedef long int64_t;

/* PNanoVDB reinterprets bits with memcpy between private variables. */
void pnt_cl_copy_private(void *dst, const void *src, size_t n) {
  for (size_t i = 0; i < n; ++i) ((uchar *)dst)[i] = ((const uchar *)src)[i];
}
#define pnanovdb_memcpy(dst, src, n) pnt_cl_copy_private((void *)(dst), (const void *)(src), (n))

/* The buffer: the grid's bytes in global memory, read as 32-bit words. */
typedef struct pnanovdb_buf_t {
  __global const uint *data;
} pnanovdb_buf_t;
#define PNANOVDB_BUF_FORCE_INLINE static inline __attribute__((always_inline))
PNANOVDB_BUF_FORCE_INLINE uint pnanovdb_buf_read_uint32(pnanovdb_buf_t buf, ulong byte_offset) {
  return buf.data[byte_offset >> 2];
}
/* Two word reads: NanoVDB aligns 64-bit fields to 8 bytes, but a __global
 * ulong load of a uint pointer would need that alignment of the buffer. */
PNANOVDB_BUF_FORCE_INLINE ulong pnanovdb_buf_read_uint64(pnanovdb_buf_t buf, ulong byte_offset) {
  const ulong w = byte_offset >> 2;
  return (ulong)buf.data[w] | ((ulong)buf.data[w + 1] << 32);
}
typedef uint pnanovdb_grid_type_t;
#define PNANOVDB_GRID_TYPE_GET(grid_typeIn, nameIn) pnanovdb_grid_type_constants[grid_typeIn].nameIn
