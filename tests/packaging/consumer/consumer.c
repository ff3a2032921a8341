/* SPDX-License-Identifier: Apache-2.0 */
/* A tiny external program built against an INSTALLED pnt (see
 * run_packaging_test.sh): one progressive pass over a 4^3 grid whose
 * majorant (0.01) is far below the density (1.0), then checks that the pass
 * boundary raised every cell the ray crossed to at least the density.
 * Exit status 0 on success; pure C11, only the public headers. */
#include <pnt/pnt.h>

#include <math.h>
#include <stdio.h>

static int fail(const char *what, pnt_status s) {
  fprintf(stderr, "consumer: %s: %s (%s)\n", what, pnt_status_string(s),
          pnt_last_error_message());
  return 1;
}

int main(void) {
  if (pnt_version_number() != PNT_VERSION_NUMBER) {
    fprintf(stderr, "consumer: headers %d but library %u\n",
            PNT_VERSION_NUMBER, pnt_version_number());
    return 1;
  }
  pnt_grid_desc desc;
  pnt_grid_desc_init(&desc);
  desc.resolution[0] = desc.resolution[1] = desc.resolution[2] = 4;
  pnt_grid *grid = NULL;
  pnt_status s = pnt_grid_create(&desc, &grid);
  if (s != PNT_OK) return fail("pnt_grid_create", s);
  pnt_recorder *rec = NULL;
  s = pnt_recorder_create(grid, &rec);
  if (s != PNT_OK) return fail("pnt_recorder_create", s);

  /* A ray along x through the middle row: crosses 4 cells. */
  const float origin[3] = {-1.0f, 0.6f, 0.6f};
  const float direction[3] = {1.0f, 0.0f, 0.0f};
  const float density = 1.0f;
  pnt_segment_iterator it;
  s = pnt_segment_iterator_init(&it, grid, origin, direction, 0.0f, INFINITY);
  if (s != PNT_OK) return fail("pnt_segment_iterator_init", s);
  pnt_segment seg;
  uint32_t crossed[16];
  int n = 0;
  while (pnt_segment_iterator_next(&it, &seg) && n < 16) {
    float mu = pnt_clamp(rec, seg.cell, density);
    if (mu != seg.majorant) {
      fprintf(stderr, "consumer: clamp gave %g, majorant %g\n", mu, seg.majorant);
      return 1;
    }
    crossed[n++] = seg.cell;
  }
  if (n != 4) {
    fprintf(stderr, "consumer: expected 4 segments, got %d\n", n);
    return 1;
  }

  pnt_pass_stats stats;
  s = pnt_grid_end_pass(grid, &rec, 1, &stats);
  if (s != PNT_OK) return fail("pnt_grid_end_pass", s);
  if (stats.cells_raised != 4 || stats.evaluations != 4 || stats.clamps != 4) {
    fprintf(stderr, "consumer: stats raised %u evaluations %llu clamps %llu\n",
            stats.cells_raised, (unsigned long long)stats.evaluations,
            (unsigned long long)stats.clamps);
    return 1;
  }
  for (int i = 0; i < n; ++i) {
    if (!(pnt_grid_majorant(grid, crossed[i]) >= density)) {
      fprintf(stderr, "consumer: cell %u still at %g\n", crossed[i],
              pnt_grid_majorant(grid, crossed[i]));
      return 1;
    }
  }
  printf("consumer: pnt %s, pass %llu raised %u cells to >= %g\n",
         pnt_version_string(), (unsigned long long)stats.pass_index,
         stats.cells_raised, density);
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(grid);
  return 0;
}
