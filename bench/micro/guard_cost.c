/* SPDX-License-Identifier: Apache-2.0 */
/* guard_cost.c — fixed-input micro-benchmark of the issue-12 guards on the
 * scalar tracker hot path: 20000 rays x ratio tracking, FIXED mode, the
 * standard cloud, 32^3 grid at majorant 2 (traversal-heavy: ~26 segments,
 * ~1 evaluation per ray). Target pnt-guard-cost; compare two builds with
 *   valgrind --tool=callgrind --toggle-collect=pnt_estimate_transmittance \
 *     build/bench/pnt-guard-cost
 * (instruction counts are stable on a loaded machine; the printed mean and
 * counts must be identical between the builds). */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <pnt/pnt_media.h>
#include <pnt/pnt_trackers.h>
int main(void) {
  pnt_grid_desc d; pnt_grid_desc_init(&d);
  for (int k = 0; k < 3; ++k) d.resolution[k] = 32;
  d.initial_majorant = 2.0f;
  pnt_grid *g; if (pnt_grid_create(&d, &g) != PNT_OK) return 1;
  pnt_medium m; pnt_medium_standard(5, &m, NULL);
  pnt_tracker tr; pnt_tracker_init(&tr, g, pnt_medium_density_fn, &m);
  double sum = 0; uint64_t s = 12345;
  for (int i = 0; i < 20000; ++i) {
    float u[4];
    for (int k = 0; k < 4; ++k) { s = s * 6364136223846793005ull + 1442695040888963407ull; u[k] = (float)(s >> 40) / 16777216.0f; }
    float o[3] = {-0.5f, u[0], u[1]}, dir[3] = {1.0f, u[2] - 0.5f, u[3] - 0.5f};
    pnt_rng rng; pnt_rng_init(&rng, 1, (uint32_t)i, 0, 0);
    float T = 0; pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, o, dir, 0.0f, INFINITY, &rng, &T);
    sum += T;
  }
  printf("mean T %.6f, %llu evals, %llu segments\n", sum / 20000, (unsigned long long)tr.counts.evaluations, (unsigned long long)tr.counts.segments);
  pnt_grid_destroy(g);
  return 0;
}
