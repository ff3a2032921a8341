/* SPDX-License-Identifier: Apache-2.0 */
/* 3D-DDA through the majorant grid: set-up (clip, entry cell, first
 * crossings) here, in double precision; the per-segment step is inline in
 * pnt_traversal.h.
 *
 * The first crossing of each axis comes from the absolute position of its
 * cell face; later ones add the exact double face spacing, so a crossing is
 * off by at most (faces crossed) x 2^-53 relative and the yielded cells
 * agree with the geometry far below float resolution. Segments are rounded
 * to float only on output; a segment that rounds to zero length is skipped,
 * which keeps each t0 equal to the previous t1. */
#include <math.h>
#include <string.h>

#include "pnt_internal.h"

/* The external definition of the inline pnt_segment_iterator_next. */
extern inline int pnt_segment_iterator_next(pnt_segment_iterator *iterator,
                                            pnt_segment *segment);

_Static_assert(sizeof(pnt_segment_walk_) <= sizeof(((pnt_segment_iterator *)0)->opaque_.bytes_),
               "pnt_segment_iterator storage too small");

static int ray_is_valid(const float origin[3], const float direction[3],
                        float t_min, float t_max) {
  for (int a = 0; a < 3; ++a)
    if (!isfinite(origin[a]) || !isfinite(direction[a])) return 0;
  return isfinite(t_min) && !isnan(t_max) && t_max >= t_min;
}

/* Slab test in double: clipped [*t0, *t1] of the ray inside the closed box.
 * Returns 0 when there is no overlap of positive length. */
static int clip_to_box(const pnt_grid *grid, const float origin[3],
                       const float direction[3], double t_min, double t_max,
                       double *t0, double *t1) {
  double lo_t = t_min, hi_t = t_max;
  for (int a = 0; a < 3; ++a) {
    const double o = origin[a], d = direction[a];
    const double lo = grid->desc.box_min[a], hi = grid->desc.box_max[a];
    if (d == 0.0) {
      if (o < lo || o > hi) return 0;
      continue;
    }
    double ta = (lo - o) / d, tb = (hi - o) / d;
    if (ta > tb) {
      double tmp = ta;
      ta = tb;
      tb = tmp;
    }
    if (ta > lo_t) lo_t = ta;
    if (tb < hi_t) hi_t = tb;
  }
  if (!(hi_t > lo_t)) return 0;
  *t0 = lo_t;
  *t1 = hi_t;
  return 1;
}

int pnt_grid_clip_ray(const pnt_grid *grid, const float origin[3],
                      const float direction[3], float t_min, float t_max,
                      float *t0, float *t1) {
  if (!grid || !origin || !direction || !t0 || !t1) return 0;
  if (!ray_is_valid(origin, direction, t_min, t_max)) return 0;
  double a, b;
  if (!clip_to_box(grid, origin, direction, t_min, t_max, &a, &b)) return 0;
  if (!((float)b > (float)a)) return 0;
  *t0 = (float)a;
  *t1 = (float)b;
  return 1;
}

/* Sets up axis a of the walk: entry cell, the first interior face ahead
 * (its t from the face's absolute position), the t between faces, and how
 * many interior faces lie ahead. An axis with no face ahead (parallel ray,
 * or entry in the last cell) gets next_t = t_end: it is never crossed. */
static uint32_t start_axis(pnt_segment_walk_ *w, const pnt_grid *grid, int a,
                           double origin, double direction, double t_entry) {
  const double lo = grid->desc.box_min[a], hi = grid->desc.box_max[a];
  const int32_t res = (int32_t)grid->desc.resolution[a];
  const double cell_size = (hi - lo) / res;
  /* Entry cell from the entry point; for an unbounded start (all-zero
   * direction) the origin itself. */
  const double p = isfinite(t_entry) ? origin + t_entry * direction : origin;
  const double f = (p - lo) / (hi - lo) * res;
  const int32_t c = f <= 0.0 ? 0 : (f >= res ? res - 1 : (int32_t)f);
  const int step = direction > 0.0 ? 1 : (direction < 0.0 ? -1 : 0);
  const uint32_t ahead = step > 0 ? (uint32_t)(res - 1 - c) : (step < 0 ? (uint32_t)c : 0u);
  w->remaining[a] = ahead;
  w->next_t[a] = w->t_end;
  w->delta_t[a] = 0.0;
  if (ahead > 0) {
    const int32_t face = step > 0 ? c + 1 : c;
    w->next_t[a] = (face * cell_size - (origin - lo)) * (1.0 / direction);
    w->delta_t[a] = cell_size / fabs(direction);
  }
  return (uint32_t)c;
}

pnt_status pnt_segment_iterator_init(pnt_segment_iterator *iterator,
                                     const pnt_grid *grid, const float origin[3],
                                     const float direction[3], float t_min,
                                     float t_max) {
  if (!iterator)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "segment iterator is NULL");
  pnt_segment_walk_ *w = &iterator->opaque_.walk_;
  memset(iterator, 0, sizeof *iterator); /* live = 0: yields nothing */
  if (!grid || !origin || !direction)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to segment iterator");
  if (!ray_is_valid(origin, direction, t_min, t_max))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "invalid ray: origin (%g, %g, %g) direction (%g, %g, %g) "
                    "t range [%g, %g]",
                    origin[0], origin[1], origin[2], direction[0], direction[1],
                    direction[2], t_min, t_max);
  double t0, t1;
  if (!clip_to_box(grid, origin, direction, t_min, t_max, &t0, &t1))
    return PNT_OK; /* misses the box or empty range: valid, yields nothing */
  w->t_end = t1;
  w->t = (float)t0;
  w->majorants = grid->majorants;
  const uint32_t rx = grid->desc.resolution[0], ry = grid->desc.resolution[1];
  const uint32_t stride[3] = {1u, rx, rx * ry};
  uint32_t cell[3];
  for (int a = 0; a < 3; ++a) {
    cell[a] = start_axis(w, grid, a, origin[a], direction[a], t0);
    w->stride[a] = direction[a] < 0.0f ? 0u - stride[a] : stride[a];
  }
  w->cell = cell[0] + rx * (cell[1] + ry * cell[2]);
  w->live = 1;
  return PNT_OK;
}
