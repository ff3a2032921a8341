/* SPDX-License-Identifier: Apache-2.0 */
/* fuzz_schedule_state.c — libFuzzer target: pnt_schedule_load, the reader of
 * the schedule's saved state (what pnt-render's checkpoints hold).
 *
 * Each input is tried twice: as is, and with its last 4 bytes replaced by
 * the right CRC-32 of the rest, so mutations get past the checksum and reach
 * the field checks. Invariants:
 *   - a refused input returns CORRUPT_DATA or UNSUPPORTED_VERSION with a
 *     message, and leaves *out as it was;
 *   - an accepted one saves to the same bytes, and a renderer's protocol
 *     (a discovery round while discovering, else a pass; a new image-pass
 *     count now and then) keeps it a state that loads again, with
 *     warm-up + entered = passes, weights 0 or the samples, finite totals;
 *     a refused set_image_passes changes nothing. */
#include <pnt/pnt.h>

#include "fuzz_crc.h"
#include "fuzz_input.h"

/* The state as bytes (at most 4096). */
static size_t state_of(const pnt_schedule *s, uint8_t *buf) {
  const uint64_t n = pnt_schedule_state_size(s);
  FUZZ_CHECK(n > 0 && n <= 4096, "state size %llu", (unsigned long long)n);
  uint64_t written = 0;
  FUZZ_CHECK(pnt_schedule_save(s, buf, n, &written) == PNT_OK && written == n, "save: %s",
             pnt_last_error_message());
  return (size_t)n;
}

static void drive(pnt_schedule *s, uint32_t seed) {
  uint8_t a[4096], b[4096];
  for (int step = 0; step < 24; ++step) {
    seed = seed * 1664525u + 1013904223u;
    pnt_pass_stats st;
    memset(&st, 0, sizeof st);
    st.evaluations = (seed >> 8) % 5000u;
    st.clamps = st.evaluations ? (seed >> 4) % (st.evaluations + 1u) : 0;
    st.initial_path_fraction = (double)((seed >> 16) % 1001u) / 1000.0;
    const double samples = (double)(seed % 5u);
    const double w = pnt_schedule_pass_weight(s, samples);
    FUZZ_CHECK(w == 0.0 || w == samples, "weight %g of %g samples", w, samples);
    if ((seed >> 28) == 0) { /* a resumed render with another N */
      const size_t n = state_of(s, a);
      const uint64_t passes = (uint64_t)((seed >> 3) % 200u);
      const pnt_status r = pnt_schedule_set_image_passes(s, passes);
      FUZZ_CHECK(r == PNT_OK || r == PNT_ERROR_MISMATCH, "set_image_passes %d", (int)r);
      if (r != PNT_OK)
        FUZZ_CHECK(state_of(s, b) == n && memcmp(a, b, n) == 0, "refused N changed the state");
    } else if (pnt_schedule_discovering(s)) {
      const uint32_t points = pnt_schedule_discovery_points(s);
      FUZZ_CHECK(points >= 1 && points <= 65536u, "points %u", points);
      pnt_schedule_end_round(s, &st);
    } else {
      FUZZ_CHECK(pnt_schedule_end_pass(s, &st, samples) == PNT_OK, "end_pass: %s",
                 pnt_last_error_message());
    }
    FUZZ_CHECK(pnt_schedule_warmup_passes(s) + pnt_schedule_entered_passes(s) ==
                   pnt_schedule_passes(s),
               "warm-up + entered != passes");
    const double total = pnt_schedule_entered_samples(s);
    FUZZ_CHECK(total >= 0.0 && isfinite(total), "entered samples %g", total);
    const size_t n = state_of(s, a);
    pnt_schedule *again = NULL;
    FUZZ_CHECK(pnt_schedule_load(a, n, &again) == PNT_OK, "a reached state does not load: %s",
               pnt_last_error_message());
    FUZZ_CHECK(state_of(again, b) == n && memcmp(a, b, n) == 0, "reload changed the state");
    pnt_schedule_destroy(again);
  }
}

static void try_load(const uint8_t *data, size_t size) {
  pnt_schedule *sentinel = (pnt_schedule *)&sentinel;
  pnt_schedule *s = sentinel;
  const pnt_status st = pnt_schedule_load(data, size, &s);
  if (st != PNT_OK) {
    FUZZ_CHECK(st == PNT_ERROR_CORRUPT_DATA || st == PNT_ERROR_UNSUPPORTED_VERSION,
               "status %d", (int)st);
    FUZZ_CHECK(s == sentinel, "a refused load set *out");
    FUZZ_CHECK(pnt_last_error_message()[0] != '\0', "refused without a message");
    return;
  }
  uint8_t again[4096];
  FUZZ_CHECK(state_of(s, again) == size && memcmp(again, data, size) == 0,
             "an accepted state saves to other bytes");
  drive(s, test_crc32_ieee(data, size));
  pnt_schedule_destroy(s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_try_with_fixed_crc(data, size, 4096, try_load);
  return 0;
}
