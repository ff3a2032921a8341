/* SPDX-License-Identifier: Apache-2.0 */
/* The public headers compile as strict C11 and work from C. */
#include <pnt/pnt.h>

#include <stdio.h>

int main(void) {
  pnt_grid_desc desc;
  pnt_grid *grid = NULL;
  pnt_recorder *rec = NULL;
  pnt_pass_stats stats;
  pnt_segment_iterator it;
  pnt_segment seg;
  const float o[3] = {-1.0f, 0.5f, 0.5f}, d[3] = {1.0f, 0.0f, 0.0f};
  unsigned segments = 0;

  if (pnt_version_number() != PNT_VERSION_NUMBER) return 1;
  pnt_grid_desc_init(&desc);
  desc.resolution[0] = desc.resolution[1] = desc.resolution[2] = 8;
  if (pnt_grid_create(&desc, &grid) != PNT_OK) return 2;
  if (pnt_recorder_create(grid, &rec) != PNT_OK) return 3;
  pnt_segment_iterator_init(&it, grid, o, d, 0.0f, 10.0f);
  while (pnt_segment_iterator_next(&it, &seg)) {
    (void)pnt_clamp(rec, seg.cell, 1.0f);
    ++segments;
  }
  if (segments != 8) return 4;
  if (pnt_grid_end_pass(grid, &rec, 1, &stats) != PNT_OK) return 5;
  if (stats.cells_raised != 8) return 6;
  printf("pnt %s: %u segments, %u cells raised\n", pnt_version_string(), segments,
         stats.cells_raised);
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(grid);
  return 0;
}
