/* SPDX-License-Identifier: Apache-2.0 */
/* clamp_cost.c — fixed-input clamp stream for instruction counts of the
 * learned control's cost (issue 21): 2^20 clamps of coherent cells (8 per
 * cell, as along rays) of a 64^3 grid at majorant 1, densities below it.
 *   pnt-clamp-cost plain      pnt_clamp on a grid without a control
 *   pnt-clamp-cost control    pnt_clamp on a grid with a control
 *   pnt-clamp-cost residual   pnt_clamp_residual on a grid with a control
 * Compare with
 *   valgrind --tool=callgrind --toggle-collect='pnt_clamp*' build/bench/pnt-clamp-cost MODE
 * (instruction counts are stable on a loaded machine). Build with
 * -DCLAMP_COST_PLAIN_ONLY against a library without the control. */
#include <pnt/pnt.h>

#include <stdio.h>
#include <string.h>

int main(int argc, char **argv) {
  const char *mode = argc > 1 ? argv[1] : "plain";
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
