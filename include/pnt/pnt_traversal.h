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

/* Caller-allocated iterator state. The contents are private. */
typedef struct pnt_segment_iterator {
  union {
    double align_;
    unsigned char bytes_[160];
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
 * walk is done (and keeps returning 0). */
PNT_API int pnt_segment_iterator_next(pnt_segment_iterator *iterator,
                                      pnt_segment *segment);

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
