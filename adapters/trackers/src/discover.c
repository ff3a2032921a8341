/* SPDX-License-Identifier: Apache-2.0 */
/* discover.c — the probe-only walk of discovery (pnt_tracker_discover). */
#include "trackers_internal.h"

/* One recorded-only evaluation at ray parameter t inside segment seg (its
 * cell); returns the density (negative when invalid). */
static float probe_at(pnt_tracker *tr, pnt_tr_walk *walk, const pnt_segment *seg, float t) {
  const float *o = walk->origin, *d = walk->direction;
  const float p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
  const float raw = tr->density(tr->density_user, p);
  int exceeded = 0;
  tr->counts.evaluations += 1;
  tr->counts.probes += 1;
  if (!(raw >= 0.0f) || raw == INFINITY) {
    tr->counts.invalid += 1;
  } else if (raw > seg->majorant) {
    tr->counts.probe_exceeded += 1;
    exceeded = 1;
  }
  /* same invalid-value rules as pnt_clamp: NaN/Inf are never recorded */
  pnt_recorder_record(tr->recorder, seg->cell, raw);
  pnt_recorder_observe(tr->recorder, seg->cell, raw);
  pnt_recorder_record_control(tr->recorder, seg->cell, raw); /* lowers floors too */
  pnt_recorder_add_counts(tr->recorder, 1, (uint64_t)exceeded);
  return raw >= 0.0f && raw < INFINITY ? raw : -1.0f;
}

/* One recorded-only evaluation at a uniform point of stratum k of n of the
 * segment. */
static void probe_segment(pnt_tracker *tr, pnt_tr_walk *walk, const pnt_segment *seg,
                          uint32_t k, uint32_t n, pnt_rng *rng) {
  const float u = ((float)k + pnt_rng_next_float(rng)) / (float)n;
  float t = seg->t0 + u * (seg->t1 - seg->t0);
  if (!(t < seg->t1)) t = seg->t0; /* keep the point inside this cell */
  (void)probe_at(tr, walk, seg, t);
}

pnt_status pnt_tracker_discover(pnt_tracker *tracker, const float origin[3],
                                const float direction[3], float t_min, float t_max,
                                uint32_t points, pnt_rng *rng, uint64_t *evaluations) {
  if (evaluations) *evaluations = 0;
  if (points < 1u || points > 65536u)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "discovery points must be in 1..65536");
  if (tracker && tracker->mode != PNT_MAJORANT_PROGRESSIVE)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "discovery needs progressive mode");
  pnt_tr_walk walk;
  pnt_status st = pnt_tr_begin(tracker, &walk, origin, direction, t_min, t_max, rng);
  if (st != PNT_OK) return st;
  walk.probe_probability = 0.0f; /* the walk probes every segment itself */
  const uint64_t before = tracker->counts.evaluations;
  pnt_segment seg;
  while (pnt_tr_next_segment(tracker, &walk, &seg))
    for (uint32_t k = 0; k < points; ++k) probe_segment(tracker, &walk, &seg, k, points, rng);
  pnt_tr_finish(tracker, &walk, INFINITY);
  if (evaluations) *evaluations = tracker->counts.evaluations - before;
  if (walk.over_budget) return pnt_tr_over_budget(); /* stopped by the work bound */
  return PNT_OK;
}

pnt_status pnt_tracker_discover_points(pnt_tracker *tracker, const float origin[3],
                                       const float direction[3], float t_min, float t_max,
                                       uint32_t points, pnt_rng *rng, float *t_pick,
                                       uint64_t *evaluations) {
  if (evaluations) *evaluations = 0;
  if (t_pick) *t_pick = INFINITY;
  if (points < 1u || points > 65536u)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "discovery points must be in 1..65536");
  if (tracker && tracker->mode != PNT_MAJORANT_PROGRESSIVE)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "discovery needs progressive mode");
  pnt_tr_walk walk;
  pnt_status st = pnt_tr_begin(tracker, &walk, origin, direction, t_min, t_max, rng);
  if (st != PNT_OK) return st;
  walk.probe_probability = 0.0f;
  float c0, c1; /* the strata tile the part of the ray inside the grid */
  if (!pnt_grid_clip_ray(tracker->grid, origin, direction, t_min, t_max, &c0, &c1)) {
    pnt_tr_finish(tracker, &walk, INFINITY);
    return PNT_OK;
  }
  const uint64_t before = tracker->counts.evaluations;
  const float span = c1 - c0;
  double total = 0.0; /* weighted reservoir: a point with probability ~ density */
  uint32_t k = 0;
  float t = c0 + pnt_rng_next_float(rng) * span / (float)points;
  pnt_segment seg;
  while (k < points && pnt_tr_next_segment(tracker, &walk, &seg)) {
    while (k < points && t < seg.t1) {
      const float tk = t < seg.t0 ? seg.t0 : t; /* float rounding at the seams */
      const float mu = probe_at(tracker, &walk, &seg, tk);
      if (mu > 0.0f) {
        total += (double)mu;
        if (t_pick && (double)pnt_rng_next_float(rng) * total < (double)mu) *t_pick = tk;
      }
      if (++k < points) t = c0 + ((float)k + pnt_rng_next_float(rng)) * span / (float)points;
    }
  }
  pnt_tr_finish(tracker, &walk, INFINITY);
  if (evaluations) *evaluations = tracker->counts.evaluations - before;
  if (walk.over_budget) return pnt_tr_over_budget();
  return PNT_OK;
}
