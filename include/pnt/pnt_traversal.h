/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_traversal.h — majorant segments along a ray (3D-DDA).
 *
 * A segment iterator walks a ray r(t) = origin + t * direction, t in
 * [t_min, t_max], through the grid and yields, in order of increasing t, the
 * segments where the ray is inside one cell: (t0, t1, majorant, cell). The
 * segments tile the part of [t_min, t_max] inside the box exactly: the first
 * t0 is the clipped entry, each t0 equals the previous t1, the last t1 is the
 * clipped exit. Segments of zero length are never yielded.
 *
 * Memory: the iterator lives in caller memory (on the stack): no heap, no
 * destroy call. Like Open VKL's interval iterators.
 * Threading: one iterator per ray per thread; the grid it reads is shared
 * and must not change while the iterator is used (grid is read-only during a
 * pass). The iterator copies the majorants it yields at the time of next().
 */
#ifndef PNT_TRAVERSAL_H
#define PNT_TRAVERSAL_H

#include "pnt_grid.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One majorant segment. */
typedef struct pnt_segment {
  float t0;       /* segment start (ray parameter)            */
  float t1;       /* segment end, > t0                        */
  float majorant; /* the cell's majorant, constant in [t0,t1] */
  uint32_t cell;  /* the cell index (pnt_grid.h numbering)    */
} pnt_segment;

/* The walk state, private: set by pnt_segment_iterator_init and read by the
 * inline pnt_segment_iterator_next below; never written by the caller. All
 * zero (e.g. a zero-initialised iterator) means "finished". */
typedef struct pnt_segment_walk_ {
  double next_t[3];      /* t of the next interior face per axis (t_end: none) */
  double delta_t[3];     /* t between two faces per axis                   */
  double t_end;          /* clipped exit                                    */
  const float *majorants; /* the grid's majorants, read at next() time      */
  float t;               /* start of the next segment (= previous end)      */
  uint32_t cell;         /* current cell index                              */
  uint32_t stride[3];    /* cell index step per axis (two's complement)     */
  uint32_t remaining[3]; /* interior faces still ahead per axis             */
  int32_t live;          /* 1 while segments may remain                     */
} pnt_segment_walk_;

/* Caller-allocated iterator state. The contents are private. */
typedef struct pnt_segment_iterator {
  union {
    double align_;
    unsigned char bytes_[160];
    pnt_segment_walk_ walk_;
  } opaque_;
} pnt_segment_iterator;

/* Starts a walk. direction need not be normalised (t is in its units) and
 * may have zero components (rays parallel to axes or planes); an all-zero
 * direction yields the origin's cell over the whole range, if it is inside.
 * t_max may be +INFINITY. A ray that misses the box, or an empty range
 * (t_min == t_max), is valid and yields nothing.
 * Errors: INVALID_ARGUMENT for NULL pointers, a NaN or infinite origin or
 * direction component, a t_min that is not finite, a NaN t_max or
 * t_max < t_min; the iterator then yields nothing. */
PNT_API pnt_status pnt_segment_iterator_init(pnt_segment_iterator *iterator,
                                             const pnt_grid *grid,
                                             const float origin[3],
                                             const float direction[3],
                                             float t_min, float t_max);

/* Writes the next segment to *segment and returns 1, or returns 0 when the
 * walk is done (and keeps returning 0). NULL arguments, an iterator whose
 * init failed and a zero-initialised iterator that was never initialised
 * all return 0 (never crash).
 *
 * Defined inline here (C99/C11 inline; the library holds the external
 * definition, so the symbol exists for every caller) because it is the
 * per-segment hot path of every tracker: one compare-select over three
 * axes, one add, one load. Crossings advance incrementally in double from
 * the exact first face, so each differs from the absolute face position by
 * at most (faces crossed) x 2^-53 relative, far below the float rounding
 * of the yielded t. The last segment ends exactly at the clipped exit. */
PNT_API inline int pnt_segment_iterator_next(pnt_segment_iterator *iterator,
                                             pnt_segment *segment) {
  if (!iterator || !segment) return 0;
  pnt_segment_walk_ *w = &iterator->opaque_.walk_;
  while (w->live) {
    const int a01 = w->next_t[1] < w->next_t[0];
    const int axis = w->next_t[2] < w->next_t[a01] ? 2 : a01;
    const double crossing = w->next_t[axis];
    const uint32_t cell = w->cell;
    const float t0 = w->t;
    float t1;
    if (crossing < w->t_end) {
      t1 = (float)crossing;
      w->cell = cell + w->stride[axis];
      w->next_t[axis] =
          --w->remaining[axis] ? crossing + w->delta_t[axis] : w->t_end;
    } else {
      t1 = (float)w->t_end;
      w->live = 0;
    }
    if (t1 > t0) {
      segment->t0 = t0;
      segment->t1 = t1;
      segment->majorant = w->majorants[cell];
      segment->cell = cell;
      w->t = t1;
      return 1;
    }
  }
  return 0;
}

/* Clips a ray to the grid's box: returns 1 and the clipped [*t0, *t1] if the
 * ray overlaps the box with positive length, else 0. Same input rules as
 * pnt_segment_iterator_init (invalid input returns 0). */
PNT_API int pnt_grid_clip_ray(const pnt_grid *grid, const float origin[3],
                              const float direction[3], float t_min,
                              float t_max, float *t0, float *t1);

#ifdef __cplusplus
}
#endif

#endif /* PNT_TRAVERSAL_H */
