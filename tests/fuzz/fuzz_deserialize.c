/* SPDX-License-Identifier: Apache-2.0 */
/* fuzz_deserialize.c — libFuzzer target: the majorant-file loader.
 *
 * Each input is tried twice: as is, and with its last 4 bytes replaced by
 * the right CRC-32 of the rest, so mutations get past the checksum and reach
 * the header and majorant checks. Invariants:
 *   - a refused input returns a loader status with a readable message (not
 *     formatted from itself) and *out NULL;
 *   - an accepted one is a valid grid (validate OK, cell count = product of
 *     the resolution, every majorant finite and > 0) that serializes to the
 *     same number of bytes, round-trips unchanged, and survives one pass
 *     (clamp above every majorant, merge: nothing decreases, all finite). */
#include <pnt/pnt.h>

#include "fuzz_crc.h"
#include "fuzz_input.h"

static void exercise(pnt_grid *grid) {
  const uint32_t cells = pnt_grid_cell_count(grid);
  pnt_recorder *rec = NULL;
  FUZZ_CHECK(pnt_recorder_create(grid, &rec) == PNT_OK, "recorder on a loaded grid");
  float *before = (float *)malloc(cells * sizeof(float));
  FUZZ_CHECK(before != NULL, "malloc");
  memcpy(before, pnt_grid_majorants(grid), cells * sizeof(float));
  for (uint32_t c = 0; c < cells; ++c) {
    const float d = 2.0f * before[c]; /* may be +Inf: must not be recorded */
    const float mu = pnt_clamp(rec, c, d);
    FUZZ_CHECK(mu == before[c], "clamp cell %u of %g gave %g", c, d, mu);
  }
  pnt_pass_stats stats;
  FUZZ_CHECK(pnt_grid_end_pass(grid, &rec, 1, &stats) == PNT_OK, "end_pass: %s",
             pnt_last_error_message());
  const float *after = pnt_grid_majorants(grid);
  for (uint32_t c = 0; c < cells; ++c)
    FUZZ_CHECK(isfinite(after[c]) && after[c] >= before[c], "cell %u: %g -> %g", c,
               before[c], after[c]);
  FUZZ_CHECK(stats.evaluations == cells, "evaluations %llu", (unsigned long long)stats.evaluations);
  /* A ray through the loaded box. */
  pnt_grid_desc d;
  pnt_grid_get_desc(grid, &d);
  float o[3], dir[3] = {1.0f, 0.7f, 0.3f};
  for (int a = 0; a < 3; ++a) o[a] = d.box_min[a] - (d.box_max[a] - d.box_min[a]) * 0.25f;
  pnt_segment_iterator it;
  pnt_segment s;
  if (pnt_segment_iterator_init(&it, grid, o, dir, 0.0f, INFINITY) == PNT_OK) {
    uint32_t n = 0;
    float prev = 0.0f;
    while (pnt_segment_iterator_next(&it, &s)) {
      FUZZ_CHECK(++n <= d.resolution[0] + d.resolution[1] + d.resolution[2] + 1, "segments");
      FUZZ_CHECK(s.t1 > s.t0 && (n == 1 || s.t0 == prev), "tiling");
      FUZZ_CHECK(s.cell < cells && s.majorant == after[s.cell], "segment cell");
      prev = s.t1;
    }
  }
  pnt_recorder_destroy(rec);
  free(before);
}

static void try_load(const uint8_t *data, size_t size) {
  pnt_grid *grid = (pnt_grid *)1;
  pnt_clear_last_error();
  const pnt_status st = pnt_grid_deserialize(data, size, &grid);
  if (st != PNT_OK) {
    FUZZ_CHECK(grid == NULL, "*out not NULL after status %d", st);
    FUZZ_CHECK(st == PNT_ERROR_CORRUPT_DATA || st == PNT_ERROR_UNSUPPORTED_VERSION ||
                   st == PNT_ERROR_TOO_LARGE || st == PNT_ERROR_OUT_OF_MEMORY,
               "unexpected loader status %d", st);
    const char *msg = pnt_last_error_message();
    FUZZ_CHECK(msg[0] != '\0', "status %d without a message", st);
    /* A message that repeats its own start was formatted from itself (an
     * overlapping vsnprintf: undefined behaviour, garbled text). */
    char head[25];
    snprintf(head, sizeof head, "%s", msg);
    FUZZ_CHECK(strlen(msg) < 24 || strstr(msg + 1, head) == NULL,
               "garbled error message: \"%s\"", msg);
    return;
  }
  pnt_grid_desc d;
  pnt_grid_get_desc(grid, &d);
  FUZZ_CHECK(pnt_grid_desc_validate(&d) == PNT_OK, "loaded an invalid descriptor: %s",
             pnt_last_error_message());
  const uint32_t cells = pnt_grid_cell_count(grid);
  FUZZ_CHECK((uint64_t)cells == (uint64_t)d.resolution[0] * d.resolution[1] * d.resolution[2],
             "cell count %u", cells);
  const float *m = pnt_grid_majorants(grid);
  for (uint32_t c = 0; c < cells; ++c)
    FUZZ_CHECK(isfinite(m[c]) && m[c] > 0.0f, "loaded majorant %u = %g", c, m[c]);

  const uint64_t n = pnt_grid_serialized_size(grid);
  FUZZ_CHECK(n == size, "reserializes to %llu bytes, input had %zu", (unsigned long long)n,
             size);
  uint8_t *again = (uint8_t *)malloc((size_t)n);
  FUZZ_CHECK(again != NULL, "malloc");
  uint64_t written = 0;
  FUZZ_CHECK(pnt_grid_serialize(grid, again, n, &written) == PNT_OK && written == n,
             "reserialize");
  pnt_grid *copy = NULL;
  FUZZ_CHECK(pnt_grid_deserialize(again, n, &copy) == PNT_OK, "round trip: %s",
             pnt_last_error_message());
  pnt_grid_desc d2;
  pnt_grid_get_desc(copy, &d2);
  FUZZ_CHECK(memcmp(&d, &d2, sizeof d) == 0, "round trip changed the descriptor");
  FUZZ_CHECK(pnt_grid_pass_count(copy) == pnt_grid_pass_count(grid), "round trip pass count");
  FUZZ_CHECK(memcmp(pnt_grid_majorants(copy), m, cells * sizeof(float)) == 0,
             "round trip majorants");
  pnt_grid_destroy(copy);
  free(again);
  exercise(grid);
  pnt_grid_destroy(grid);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_try_with_fixed_crc(data, size, SIZE_MAX, try_load);
  return 0;
}
