/* SPDX-License-Identifier: Apache-2.0 */
/* fuzz_input.h — turns fuzzer bytes into the values the targets need.
 *
 * Reads past the end give zeros, so every input is a complete program.
 * Floats come either from a table of the values that break numeric code
 * (NaN, +-Inf, +-0, subnormals, FLT_MAX, 2^24+1, ...) or from raw bits, so
 * libFuzzer reaches the special cases in a few mutations. */
#ifndef PNT_FUZZ_INPUT_H
#define PNT_FUZZ_INPUT_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct fuzz_input {
  const uint8_t *data;
  size_t size;
  size_t pos;
} fuzz_input;

static inline int fuzz_done(const fuzz_input *in) { return in->pos >= in->size; }

static inline uint8_t fuzz_u8(fuzz_input *in) {
  return in->pos < in->size ? in->data[in->pos++] : 0;
}

static inline uint32_t fuzz_u32(fuzz_input *in) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= (uint32_t)fuzz_u8(in) << (8 * i);
  return v;
}

static inline float fuzz_raw_float(fuzz_input *in) {
  uint32_t bits = fuzz_u32(in);
  float f;
  memcpy(&f, &bits, sizeof f);
  return f;
}

/* 0..n-1 (n > 0). */
static inline uint32_t fuzz_below(fuzz_input *in, uint32_t n) {
  return n ? fuzz_u8(in) % n : 0;
}

/* A float that is usually "interesting": a special value, a small
 * fraction of `scale`, or raw bits. */
static inline float fuzz_float(fuzz_input *in, float scale) {
  static const float special[] = {
      0.0f,     -0.0f,   1.0f,     -1.0f,    0.5f,      2.0f,    0.01f,
      0.2f,     1e-30f,  1e30f,    FLT_MIN,  1e-45f /* subnormal */,
      FLT_MAX,  -FLT_MAX, 16777217.0f, 1e7f, 3.0f, 100.0f};
  const uint8_t sel = fuzz_u8(in);
  if (sel < 3) return NAN;
  if (sel < 6) return sel == 3 ? INFINITY : (sel == 4 ? -INFINITY : -NAN);
  if (sel < 6 + sizeof special / sizeof special[0]) return special[sel - 6];
  if (sel < 200) return scale * (float)fuzz_u8(in) / 64.0f - scale; /* [-s, 3s) */
  return fuzz_raw_float(in);
}

/* Invariant failures abort: libFuzzer reports them as crashes with the
 * input, the replay test fails. */
#define FUZZ_CHECK(cond, ...)                                          \
  do {                                                                 \
    if (!(cond)) {                                                     \
      fprintf(stderr, "%s:%d: invariant failed: %s\n  ", __FILE__,     \
              __LINE__, #cond);                                        \
      fprintf(stderr, __VA_ARGS__);                                    \
      fprintf(stderr, "\n");                                           \
      abort();                                                         \
    }                                                                  \
  } while (0)

#endif /* PNT_FUZZ_INPUT_H */
