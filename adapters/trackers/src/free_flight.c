/* SPDX-License-Identifier: Apache-2.0 */
/* free_flight.c — delta and weighted delta tracking free-flight sampling
 * (formulas in pnt_trackers.h). */
#include "trackers_internal.h"

#include <string.h>

/* Fills a real collision at parameter t. */
static void collide(pnt_collision *out, const float o[3], const float d[3],
                    float t, const pnt_segment *seg, pnt_tr_sample s,
                    float weight) {
  out->collided = 1;
  out->clamped = s.exceeded;
  out->t = t;
  for (int i = 0; i < 3; ++i) out->point[i] = o[i] + t * d[i];
  out->weight = weight;
  out->density = s.mu;
  out->majorant = seg->majorant;
  out->cell = seg->cell;
}

/* FIXED mode with densities far above m: the signed weight overflowed. */
static pnt_status weight_overflow(pnt_collision *out) {
  out->weight = 0.0f;
  return pnt_fail(PNT_ERROR_OUT_OF_RANGE,
                     "weighted-delta weight overflowed (densities far above the "
                     "fixed majorant): weight set to 0");
}

pnt_status pnt_sample_free_flight(pnt_tracker *tracker,
                                  pnt_free_flight_method method,
                                  const float origin[3],
                                  const float direction[3], float t_min,
                                  float t_max, pnt_rng *rng,
                                  pnt_collision *out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "collision is NULL");
  memset(out, 0, sizeof *out);
  out->t = t_max;
  if (method != PNT_FREE_FLIGHT_DELTA && method != PNT_FREE_FLIGHT_WEIGHTED_DELTA)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown free-flight method");
  pnt_tr_walk walk;
  pnt_status st = pnt_tr_begin(tracker, &walk, origin, direction, t_min, t_max, rng);
  if (st != PNT_OK) return st;

  float w = 1.0f;
  pnt_tr_point p = {0};
  while (pnt_tr_next_point(tracker, &walk, origin, direction, rng, &p)) {
    const float m = p.seg.majorant, t = p.t;
    const pnt_tr_sample s = p.s;
    const float u = pnt_rng_next_float(rng);
    if (method == PNT_FREE_FLIGHT_DELTA || s.mu <= m) {
      /* probability min(1, mu/m), weight unchanged */
      if (u * m < s.mu) {
        collide(out, origin, direction, t, &p.seg, s, w);
        pnt_tr_finish(tracker, &walk, t);
        return PNT_OK;
      }
      continue;
    }
    /* weighted delta with mu > m (FIXED mode only): q = mu / (2 mu - m),
     * real weight (2 mu - m)/m, null weight -(2 mu - m)/m. */
    const float a = s.mu - m;
    const float q = s.mu / (s.mu + a);
    const float factor = (s.mu + a) / m;
    if (u < q) {
      collide(out, origin, direction, t, &p.seg, s, w * factor);
      pnt_tr_finish(tracker, &walk, t);
      if (isfinite(out->weight)) return PNT_OK;
      return weight_overflow(out);
    }
    w *= -factor;
    if (!isfinite(w)) return weight_overflow(out);
  }
  pnt_tr_finish(tracker, &walk, INFINITY);
  if (walk.over_budget) return pnt_tr_over_budget(); /* escaped, weight 0 */
  out->weight = w;
  return PNT_OK;
}
