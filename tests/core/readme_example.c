/* SPDX-License-Identifier: Apache-2.0 */
/* readme_example.c — the "Using the core" snippet of README.md, verbatim
 * between the markers, built and run in CI so the README cannot rot. One
 * thread here (NT = 1); a renderer runs the loop body on every thread. */
/* README-BEGIN */
#include <pnt/pnt.h>

#include <math.h>
#include <stdio.h>

#define NT 1 /* threads */

static float my_density(const float x[3]) { return 5.0f * x[0]; } /* yours */

/* Learns majorants for a unit box over `passes` passes; 0 on success. */
int learn(int passes) {
  pnt_grid_desc desc;
  pnt_grid_desc_init(&desc);  /* 64^3 cells, every majorant 0.01, delta 0.2 */
  desc.max_majorant = 1e6f;   /* outlier cap: choose one for your scene's scale */
  /* desc.box_min / box_max = the medium's bounds; desc.resolution = cells per axis */
  pnt_grid *grid = NULL;
  pnt_recorder *rec[NT] = {NULL};
  int ok = pnt_grid_create(&desc, &grid) == PNT_OK;
  for (int i = 0; ok && i < NT; ++i) /* one per thread, sparse */
    ok = pnt_recorder_create(grid, &rec[i]) == PNT_OK;
  for (int pass = 0; ok && pass < passes; ++pass) {
    /* every thread t, for every ray: the grid is read-only during the pass */
    const int t = 0;
    const float origin[3] = {-1.0f, 0.5f, 0.5f}, direction[3] = {1.0f, 0.0f, 0.0f};
    pnt_segment_iterator it; /* caller memory, no heap */
    pnt_segment s;
    ok = pnt_segment_iterator_init(&it, grid, origin, direction, 0.0f, INFINITY) == PNT_OK;
    while (ok && pnt_segment_iterator_next(&it, &s)) {
      /* sample tentative points in [s.t0, s.t1) with rate s.majorant ... */
      const float tm = 0.5f * (s.t0 + s.t1);
      const float x[3] = {origin[0] + tm * direction[0], origin[1], origin[2]};
      float mu = pnt_clamp(rec[t], s.cell, my_density(x)); /* min(density, majorant) */
      (void)mu; /* ... */
    }
    /* one thread, after all threads stopped: merge, raise, reset, stats */
    pnt_pass_stats st;
    ok = ok && pnt_grid_end_pass(grid, rec, NT, &st) == PNT_OK;
    if (ok)
      printf("pass %llu: %llu evaluations, %llu clamped, %u cells raised\n",
             (unsigned long long)st.pass_index, (unsigned long long)st.evaluations,
             (unsigned long long)st.clamps, st.cells_raised);
  }
  /* atomic; pnt_grid_load_majorants warm-starts the next run */
  ok = ok && pnt_grid_save(grid, "learned.pntgrid") == PNT_OK;
  if (!ok) fprintf(stderr, "pnt: %s\n", pnt_last_error_message());
  for (int i = 0; i < NT; ++i) pnt_recorder_destroy(rec[i]);
  pnt_grid_destroy(grid);
  return ok ? 0 : 1;
}
/* README-END */

int main(void) { return learn(3); }
