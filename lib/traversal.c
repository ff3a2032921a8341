/* Exact 3D-DDA through the majorant grid.
 *
 * Computed in double precision, and each crossing is computed from the
 * absolute position of the cell face (not by accumulating steps), so the
 * yielded cells agree with the geometry to ~1e-15 relative. Segments are
 * rounded to float only on output; a segment that rounds to zero length is
 * skipped, which keeps each t0 equal to the previous t1. */
#include <math.h>
#include <string.h>

#include "pnt_internal.h"

typedef struct dda_state {
  const pnt_grid *grid;
  double origin[3]; /* relative to the box's min corner */
  double cell_size[3];
  double inv_dir[3];
  double t, t_end;
  double next_t[3];
  int32_t cell[3];
  int32_t step[3];
  int done;
} dda_state;

_Static_assert(sizeof(dda_state) <= sizeof(((pnt_segment_iterator *)0)->opaque_),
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

static void update_next_crossing(dda_state *s, int axis) {
  if (s->step[axis] == 0) {
    s->next_t[axis] = INFINITY;
    return;
  }
  const int32_t face = s->step[axis] > 0 ? s->cell[axis] + 1 : s->cell[axis];
  /* The last face is the box face itself, exactly. */
  const pnt_grid_desc *d = &s->grid->desc;
  const double position = (uint32_t)face >= d->resolution[axis]
                              ? (double)d->box_max[axis] - (double)d->box_min[axis]
                              : face * s->cell_size[axis];
  s->next_t[axis] = (position - s->origin[axis]) * s->inv_dir[axis];
}

pnt_status pnt_segment_iterator_init(pnt_segment_iterator *iterator,
                                     const pnt_grid *grid, const float origin[3],
                                     const float direction[3], float t_min,
                                     float t_max) {
  if (!iterator)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "segment iterator is NULL");
  dda_state *s = (dda_state *)(void *)iterator->opaque_.bytes_;
  memset(s, 0, sizeof *s);
  s->done = 1;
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
  s->grid = grid;
  s->t = t0;
  s->t_end = t1;
  for (int a = 0; a < 3; ++a) {
    const double d = direction[a];
    s->origin[a] = (double)origin[a] - (double)grid->desc.box_min[a];
    s->inv_dir[a] = d != 0.0 ? 1.0 / d : 0.0;
    s->step[a] = d > 0.0 ? 1 : (d < 0.0 ? -1 : 0);
    /* Entry cell from the entry point; for an unbounded start (all-zero
     * direction) the origin itself. */
    const double p = isfinite(t0) ? (double)origin[a] + t0 * d : (double)origin[a];
    const double lo = grid->desc.box_min[a], hi = grid->desc.box_max[a];
    const int32_t res = (int32_t)grid->desc.resolution[a];
    s->cell_size[a] = (hi - lo) / res;
    double f = (p - lo) / (hi - lo) * res;
    int32_t c = f <= 0.0 ? 0 : (f >= res ? res - 1 : (int32_t)f);
    s->cell[a] = c;
    update_next_crossing(s, a);
  }
  s->done = 0;
  return PNT_OK;
}

int pnt_segment_iterator_next(pnt_segment_iterator *iterator, pnt_segment *segment) {
  if (!iterator || !segment) return 0;
  dda_state *s = (dda_state *)(void *)iterator->opaque_.bytes_;
  while (!s->done) {
    int axis = 0;
    if (s->next_t[1] < s->next_t[axis]) axis = 1;
    if (s->next_t[2] < s->next_t[axis]) axis = 2;
    const double crossing = s->next_t[axis];
    const double t_next = crossing < s->t_end ? crossing : s->t_end;
    const pnt_grid *g = s->grid;
    const uint32_t cell =
        (uint32_t)s->cell[0] +
        g->desc.resolution[0] *
            ((uint32_t)s->cell[1] + g->desc.resolution[1] * (uint32_t)s->cell[2]);
    const float f0 = (float)s->t, f1 = (float)t_next;
    int emitted = 0;
    if (f1 > f0) {
      segment->t0 = f0;
      segment->t1 = f1;
      segment->majorant = g->majorants[cell];
      segment->cell = cell;
      emitted = 1;
    }
    if (crossing >= s->t_end) {
      s->done = 1;
    } else {
      s->cell[axis] += s->step[axis];
      if (s->cell[axis] < 0 || s->cell[axis] >= (int32_t)g->desc.resolution[axis])
        s->done = 1;
      else
        update_next_crossing(s, axis);
    }
    if (t_next > s->t) s->t = t_next;
    if (emitted) return 1;
  }
  return 0;
}
