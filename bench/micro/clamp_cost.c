/* SPDX-License-Identifier: Apache-2.0 */
/* clamp_cost.c — fixed-input clamp stream for instruction counts of the
 * learned control's cost (issue 21): 2^20 clamps of coherent cells (8 per
 * cell, as along rays) of a 64^3 grid at majorant 1, densities below it.
 *   pnt-clamp-cost plain      pnt_clamp on a grid without a control
 *   pnt-clamp-cost control    pnt_clamp on a grid with a control
 *   pnt-clamp-cost residual   pnt_clamp_residual on a grid with a control
 *   pnt-clamp-cost merge-plain | merge-learn | merge-control   one
 *       recorder, 2^16 random cells of a 256^3 grid clamped (merge-learn:
 *       a grid with PNT_LEARN_OBSERVE, whose observation pages are the
 *       same design), then the pass boundary (count with
 *       --toggle-collect=pnt_grid_end_pass)
 * Compare with
 *   valgrind --tool=callgrind --toggle-collect='pnt_clamp*' build/bench/pnt-clamp-cost MODE
 * (instruction counts are stable on a loaded machine). Build with
 * -DCLAMP_COST_PLAIN_ONLY against a library without the control. */
#include <pnt/pnt.h>

#include <stdio.h>
#include <string.h>

static int merge(int control, int learn) {
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  for (int k = 0; k < 3; ++k) d.resolution[k] = 256;
  pnt_grid *g = NULL;
  if (pnt_grid_create(&d, &g) != PNT_OK) return 1;
#ifndef CLAMP_COST_PLAIN_ONLY
  if (control && pnt_grid_enable_control(g) != PNT_OK) return 1;
#endif
  if (learn) {
    pnt_learn_desc l;
    pnt_learn_desc_init(&l);
    l.flags = PNT_LEARN_OBSERVE; /* observation pages only, no inference */
    if (pnt_grid_set_learning(g, &l) != PNT_OK) return 1;
  }
  pnt_recorder *r = NULL;
  if (pnt_recorder_create(g, &r) != PNT_OK) return 1;
  uint32_t s = 12345u;
  for (uint32_t i = 0; i < (1u << 16); ++i) {
    s = s * 1664525u + 1013904223u;
    pnt_clamp(r, s >> 8, 0.005f); /* below the majorant: evidence, no raise */
  }
  pnt_pass_stats st;
  const pnt_status status = pnt_grid_end_pass(g, &r, 1, &st);
  printf("merge-%s: %s, %llu evaluations\n", control ? "control" : learn ? "learn" : "plain",
         status == PNT_OK ? "ok" : "failed", (unsigned long long)st.evaluations);
  pnt_recorder_destroy(r);
  pnt_grid_destroy(g);
  return status != PNT_OK;
}

int main(int argc, char **argv) {
  const char *mode = argc > 1 ? argv[1] : "plain";
  if (!strncmp(mode, "merge-", 6))
    return merge(!strcmp(mode, "merge-control"), !strcmp(mode, "merge-learn"));
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  d.initial_majorant = 1.0f;
  pnt_grid *g = NULL;
  if (pnt_grid_create(&d, &g) != PNT_OK) return 1;
#ifndef CLAMP_COST_PLAIN_ONLY
  if (strcmp(mode, "plain") != 0 && pnt_grid_enable_control(g) != PNT_OK) return 1;
#endif
  pnt_recorder *r = NULL;
  if (pnt_recorder_create(g, &r) != PNT_OK) return 1;
  const uint32_t n_cells = pnt_grid_cell_count(g);
  uint32_t s = 12345u;
  float acc = 0.0f;
  for (uint32_t i = 0; i < (1u << 20); ++i) {
    s = s * 1664525u + 1013904223u;
    const uint32_t cell = (i / 8) % n_cells;
    const float x = (float)(s >> 8) * (1.0f / 16777216.0f);
#ifndef CLAMP_COST_PLAIN_ONLY
    if (mode[0] == 'r') {
      acc += pnt_clamp_residual(r, cell, x);
      continue;
    }
#endif
    acc += pnt_clamp(r, cell, x);
  }
  printf("%s: sum %.6g\n", mode, (double)acc);
  pnt_recorder_destroy(r);
  pnt_grid_destroy(g);
  return 0;
}
