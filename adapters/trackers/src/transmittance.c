/* SPDX-License-Identifier: Apache-2.0 */
/* transmittance.c — the four transmittance estimators (formulas in
 * pnt_trackers.h). Each walks the ray's majorant segments; exponential
 * steps restart at every segment boundary (memorylessness). */
#include "trackers_internal.h"

/* Ratio tracking: rate m, weight *= 1 - mu/m. */
static float ratio_tracking(pnt_tracker *tr, pnt_tr_walk *walk,
                            const float o[3], const float d[3], pnt_rng *rng) {
  float w = 1.0f;
  pnt_tr_point p = {0};
  while (pnt_tr_next_point(tr, walk, o, d, rng, &p)) {
    w *= 1.0f - p.s.mu / p.seg.majorant;
    if (w == 0.0f && !tr->walk_on) { pnt_tr_finish(tr, walk, p.t); return 0.0f; }
  }
  pnt_tr_finish(tr, walk, INFINITY);
  return w;
}

/* Track-length (delta, binary) tracking: 0 at the first real collision. */
static float track_length(pnt_tracker *tr, pnt_tr_walk *walk,
                          const float o[3], const float d[3], pnt_rng *rng) {
  pnt_tr_point p = {0};
  while (pnt_tr_next_point(tr, walk, o, d, rng, &p)) {
    if (pnt_rng_next_float(rng) * p.seg.majorant < p.s.mu) {
      pnt_tr_finish(tr, walk, p.t);
      return 0.0f;
    }
  }
  pnt_tr_finish(tr, walk, INFINITY);
  return 1.0f;
}

/* The segment's control density: the callback's value when it is a finite
 * number >= 0, else half the majorant. */
static float control_density(const pnt_tracker *tr, const pnt_segment *seg) {
  if (tr->control) {
    float c = tr->control(tr->control_user, seg);
    if (c >= 0.0f && c < INFINITY) return c;
  }
  return PNT_K_RESIDUAL_CONTROL * seg->majorant;
}

/* pnt_tr_density for the learned control: the density clamped into
 * [floor, m] (CLAMPED; PROGRESSIVE through pnt_clamp_residual, which also
 * records the excess and the undershoot), raw in FIXED. Same counts and
 * invalid-value rules. */
static pnt_tr_sample residual_density(pnt_tracker *tr, const pnt_segment *seg, float floor,
                                      const float o[3], const float d[3], float t) {
  const float p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
  const float raw = tr->density(tr->density_user, p);
  float value = raw;
  pnt_tr_sample s;
  tr->counts.evaluations += 1;
  if (!(raw >= 0.0f)) { /* NaN or negative */
    value = 0.0f;
    tr->counts.invalid += 1;
  } else if (raw == INFINITY) {
    value = seg->majorant;
    tr->counts.invalid += 1;
  }
  s.exceeded = value > seg->majorant;
  tr->counts.exceeded += (uint64_t)s.exceeded;
  switch (tr->mode) {
  case PNT_MAJORANT_CLAMPED:
    s.mu = s.exceeded ? seg->majorant : (value < floor ? floor : value);
    break;
  case PNT_MAJORANT_PROGRESSIVE:
    s.mu = pnt_clamp_residual(tr->recorder, seg->cell, raw);
    break;
  default:
    s.mu = value;
    break;
  }
  return s;
}

/* Residual ratio tracking over the grid's learned control: per segment
 * c = control, f = floor of its cell, rate r = max(m - c, c - f) (the bound
 * on |mu - c| for mu clamped into [f, m]); r = 0 means f = c = m, and the
 * segment is exactly exp(-c L). */
static float residual_learned(pnt_tracker *tr, pnt_tr_walk *walk,
                              const float o[3], const float d[3], pnt_rng *rng) {
  const float *controls = pnt_grid_controls(tr->grid), *floors = pnt_grid_floors(tr->grid);
  float w = 1.0f;
  pnt_segment seg;
  while (pnt_tr_next_segment(tr, walk, &seg)) {
    const float m = seg.majorant, c = controls[seg.cell], f = floors[seg.cell];
    const float r = fmaxf(m - c, c - f);
    w *= expf(-c * (seg.t1 - seg.t0));
    if (!(r > 0.0f)) continue;
    float t = seg.t0;
    for (;;) {
      t = pnt_tr_advance(t, pnt_tr_step(rng, r));
      if (t >= seg.t1) break;
      pnt_tr_sample s = residual_density(tr, &seg, f, o, d, t);
      w *= 1.0f - (s.mu - c) / r;
      if (w == 0.0f && !tr->walk_on) { pnt_tr_finish(tr, walk, t); return 0.0f; }
    }
  }
  pnt_tr_finish(tr, walk, INFINITY);
  return w;
}

/* Residual ratio tracking: exp(-c L) per segment, rate r = max(m - c, c),
 * weight *= 1 - (mu - c)/r per point. */
static float residual_ratio(pnt_tracker *tr, pnt_tr_walk *walk,
                            const float o[3], const float d[3], pnt_rng *rng) {
  if (!tr->control && pnt_grid_has_control(tr->grid))
    return residual_learned(tr, walk, o, d, rng);
  float w = 1.0f;
  pnt_segment seg;
  while (pnt_tr_next_segment(tr, walk, &seg)) {
    const float m = seg.majorant;
    const float c = control_density(tr, &seg);
    const float r = fmaxf(m - c, c);
    w *= expf(-c * (seg.t1 - seg.t0));
    if (!(r > 0.0f)) continue; /* c = 0 = m cannot happen (m > 0) */
    float t = seg.t0;
    for (;;) {
      t = pnt_tr_advance(t, pnt_tr_step(rng, r));
      if (t >= seg.t1) break;
      pnt_tr_sample s = pnt_tr_density(tr, &seg, o, d, t);
      w *= 1.0f - (s.mu - c) / r;
      if (w == 0.0f && !tr->walk_on) { pnt_tr_finish(tr, walk, t); return 0.0f; }
    }
  }
  pnt_tr_finish(tr, walk, INFINITY);
  return w;
}

/* Adaptive ratio tracking (Misso et al. 2023). lambda is predictable: it is
 * fixed before each step from the last evaluated density, so
 * W(t) exp(int_0^t mu) is a martingale for any positive lambda and any mu,
 * and the estimator is unbiased also where m changes (segment boundaries)
 * or mu > m (FIXED mode). lambda <= m always, so exp(-(m - lambda) dt) <= 1. */
static float adaptive_ratio(pnt_tracker *tr, pnt_tr_walk *walk,
                            const float o[3], const float d[3], pnt_rng *rng) {
  const float f = tr->adaptive_floor;
  float w = 1.0f;
  int have_mu = 0;
  float mu_last = 0.0f;
  pnt_segment seg;
  while (pnt_tr_next_segment(tr, walk, &seg)) {
    const float m = seg.majorant;
    float lambda = have_mu ? fmaxf(m - mu_last, f * m) : m;
    float t = seg.t0;
    for (;;) {
      float next = pnt_tr_advance(t, pnt_tr_step(rng, lambda));
      if (next >= seg.t1) {
        w *= expf(-(m - lambda) * (seg.t1 - t));
        break;
      }
      w *= expf(-(m - lambda) * (next - t));
      t = next;
      pnt_tr_sample s = pnt_tr_density(tr, &seg, o, d, t);
      w *= (m - s.mu) / lambda;
      mu_last = s.mu;
      have_mu = 1;
      lambda = fmaxf(m - s.mu, f * m);
      if (w == 0.0f && !tr->walk_on) { pnt_tr_finish(tr, walk, t); return 0.0f; }
    }
  }
  pnt_tr_finish(tr, walk, INFINITY);
  return w;
}

pnt_status pnt_estimate_transmittance(pnt_tracker *tracker,
                                      pnt_transmittance_estimator estimator,
                                      const float origin[3],
                                      const float direction[3], float t_min,
                                      float t_max, pnt_rng *rng,
                                      float *estimate) {
  if (!estimate)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "estimate is NULL");
  *estimate = 0.0f;
  if (estimator < PNT_ESTIMATOR_RATIO || estimator > PNT_ESTIMATOR_ADAPTIVE_RATIO)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown transmittance estimator");
  pnt_tr_walk walk;
  pnt_status st = pnt_tr_begin(tracker, &walk, origin, direction, t_min, t_max, rng);
  if (st != PNT_OK) return st;
  switch (estimator) {
  case PNT_ESTIMATOR_RATIO:
    *estimate = ratio_tracking(tracker, &walk, origin, direction, rng);
    break;
  case PNT_ESTIMATOR_TRACK_LENGTH:
    *estimate = track_length(tracker, &walk, origin, direction, rng);
    break;
  case PNT_ESTIMATOR_RESIDUAL_RATIO:
    *estimate = residual_ratio(tracker, &walk, origin, direction, rng);
    break;
  case PNT_ESTIMATOR_ADAPTIVE_RATIO:
    *estimate = adaptive_ratio(tracker, &walk, origin, direction, rng);
    break;
  }
  if (walk.over_budget) {
    *estimate = 0.0f;
    return pnt_tr_over_budget();
  }
  if (!isfinite(*estimate)) { /* FIXED mode, densities far above m */
    *estimate = 0.0f;
    return pnt_fail(PNT_ERROR_OUT_OF_RANGE,
                       "transmittance weight overflowed (densities far above the fixed "
                       "majorant): estimate set to 0");
  }
  return PNT_OK;
}
