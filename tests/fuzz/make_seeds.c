/* SPDX-License-Identifier: Apache-2.0 */
/* make_seeds.c — writes the seed corpora of the fuzz targets with pnt's own
 * saver (no hand-made binaries):
 *   OUT/deserialize/  grid files of a few shapes, policies and pass counts;
 *   OUT/grid_api/     byte programs from a fixed-seed generator;
 *   OUT/schedule_state/ pnt_schedule_save states of a few renders.
 * Usage: make_seeds OUT   (OUT/deserialize, OUT/grid_api and
 * OUT/schedule_state must exist).
 * The committed corpus/ folders were made by this tool; rerun it after a
 * file-format change. */
#include <pnt/pnt.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int save(const char *dir, const char *name, const pnt_grid_desc *desc,
                int passes, float spike) {
  pnt_grid *grid = NULL;
  pnt_recorder *rec = NULL;
  if (pnt_grid_create(desc, &grid) != PNT_OK || pnt_recorder_create(grid, &rec) != PNT_OK) {
    fprintf(stderr, "make_seeds: %s: %s\n", name, pnt_last_error_message());
    return 1;
  }
  const uint32_t cells = pnt_grid_cell_count(grid);
  for (int p = 0; p < passes; ++p) {
    for (uint32_t c = 0; c < cells; c += 1 + (uint32_t)p)
      (void)pnt_clamp(rec, c, spike * (float)(1 + (c % 5)));
    if (pnt_grid_end_pass(grid, &rec, 1, NULL) != PNT_OK) return 1;
  }
  char path[4096];
  snprintf(path, sizeof path, "%s/deserialize/%s", dir, name);
  const pnt_status st = pnt_grid_save(grid, path);
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(grid);
  if (st != PNT_OK) {
    fprintf(stderr, "make_seeds: %s: %s\n", path, pnt_last_error_message());
    return 1;
  }
  return 0;
}

static pnt_pass_stats record(uint64_t evals, uint64_t clamps, double fraction) {
  pnt_pass_stats st;
  memset(&st, 0, sizeof st);
  st.evaluations = evals;
  st.clamps = clamps;
  st.path_length = 1.0;
  st.initial_path_length = fraction;
  st.initial_path_fraction = fraction;
  return st;
}

/* The state of a schedule of n passes after `rounds` discovery rounds and
 * `passes` passes whose indicator falls from 0.9 by `fall` per record. */
static int save_schedule(const char *dir, const char *name, int warmup, uint64_t n, int rounds,
                         int passes, double fall) {
  pnt_schedule_desc d;
  pnt_schedule_desc_init(&d);
  d.discovery_budget = 1e6;
  d.warmup = warmup;
  pnt_schedule *s = NULL;
  if (pnt_schedule_create(&d, n, &s) != PNT_OK) return 1;
  double f = 0.9;
  for (int r = 0; r < rounds && pnt_schedule_discovering(s); ++r, f *= fall) {
    const pnt_pass_stats st = record(1000u << r, 100, f);
    pnt_schedule_end_round(s, &st);
  }
  for (int p = 0; p < passes; ++p, f *= fall) {
    const pnt_pass_stats st = record(10000, (uint64_t)(500 * f), f);
    if (pnt_schedule_end_pass(s, &st, 2.0) != PNT_OK) return 1;
  }
  unsigned char buf[4096];
  uint64_t written = 0;
  char path[4096];
  snprintf(path, sizeof path, "%s/schedule_state/%s", dir, name);
  FILE *out = fopen(path, "wb");
  const int bad = pnt_schedule_save(s, buf, sizeof buf, &written) != PNT_OK || !out ||
                  fwrite(buf, 1, (size_t)written, out) != written;
  if (out) fclose(out);
  pnt_schedule_destroy(s);
  if (bad) fprintf(stderr, "make_seeds: cannot write %s\n", path);
  return bad;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: make_seeds OUT\n");
    return 2;
  }
  const char *out = argv[1];
  int bad = 0;
  pnt_grid_desc d;

  pnt_grid_desc_init(&d);
  d.resolution[0] = d.resolution[1] = d.resolution[2] = 1;
  bad |= save(out, "unit_1x1x1.pntgrid", &d, 0, 1.0f);

  pnt_grid_desc_init(&d);
  d.resolution[0] = 4, d.resolution[1] = 3, d.resolution[2] = 2;
  bad |= save(out, "raised_4x3x2.pntgrid", &d, 2, 0.5f);

  pnt_grid_desc_init(&d);
  d.box_min[0] = -10.0f, d.box_max[0] = 10.0f;
  d.box_min[1] = 1e3f, d.box_max[1] = 1e3f + 0.125f;
  d.resolution[0] = 8, d.resolution[1] = 2, d.resolution[2] = 1;
  d.initial_majorant = 1.0f, d.delta_absolute = 0.0f, d.delta_relative = 0.25f;
  d.max_majorant = 3.0f;
  bad |= save(out, "capped_relative_8x2x1.pntgrid", &d, 3, 2.0f);

  pnt_grid_desc_init(&d);
  d.resolution[0] = 16, d.resolution[1] = 1, d.resolution[2] = 4;
  d.initial_majorant = 1e-30f;
  bad |= save(out, "tiny_majorants_16x1x4.pntgrid", &d, 1, 1e20f);

  bad |= save_schedule(out, "fresh_64.bin", 1, 64, 0, 0, 1.0);
  bad |= save_schedule(out, "discovering_64.bin", 1, 64, 2, 0, 0.7);
  bad |= save_schedule(out, "warming_64.bin", 1, 64, 4, 3, 0.7);
  bad |= save_schedule(out, "settled_64.bin", 1, 64, 4, 12, 0.99);
  bad |= save_schedule(out, "at_cap_16.bin", 1, 16, 1, 6, 0.5);
  bad |= save_schedule(out, "open_ended.bin", 1, 0, 3, 10, 0.8);
  bad |= save_schedule(out, "no_warmup_8.bin", 0, 8, 2, 4, 0.8);

  /* Byte programs for fuzz_grid_api: deterministic xorshift noise. */
  uint64_t x = 0x9E3779B97F4A7C15ull;
  for (int i = 0; i < 12; ++i) {
    char path[4096];
    snprintf(path, sizeof path, "%s/grid_api/program_%02d", out, i);
    FILE *f = fopen(path, "wb");
    if (!f) {
      fprintf(stderr, "make_seeds: cannot write %s\n", path);
      return 1;
    }
    const int n = 32 + 40 * i;
    for (int k = 0; k < n; ++k) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      unsigned char b = (unsigned char)(x >> 24);
      if (k == 0) b = (unsigned char)(i * 16); /* mostly sane descriptors */
      fputc(b, f);
    }
    fclose(f);
  }
  return bad;
}
