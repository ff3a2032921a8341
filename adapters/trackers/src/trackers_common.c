/* SPDX-License-Identifier: Apache-2.0 */
/* trackers_common.c — tracker set-up, checks, names and error messages. */
#include "trackers_internal.h"

#include <string.h>

void pnt_tracker_init(pnt_tracker *tracker, const pnt_grid *grid,
                      pnt_density_fn density, void *density_user) {
  if (!tracker) return;
  memset(tracker, 0, sizeof *tracker);
  tracker->grid = grid;
  tracker->density = density;
  tracker->density_user = density_user;
  tracker->mode = PNT_MAJORANT_FIXED;
  tracker->recorder = NULL;
  tracker->walk_on = 1;
  tracker->adaptive_floor = PNT_K_ADAPTIVE_FLOOR;
  tracker->control = NULL;
  tracker->control_user = NULL;
  tracker->probe_rate = 0.0f;
  tracker->probe_decay = 1.0f;
}

pnt_status pnt_tracker_validate(const pnt_tracker *tracker) {
  if (!tracker) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "tracker is NULL");
  if (!tracker->grid)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "tracker has no grid");
  if (!tracker->density)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "tracker has no density callback");
  if (tracker->mode != PNT_MAJORANT_FIXED && tracker->mode != PNT_MAJORANT_CLAMPED &&
      tracker->mode != PNT_MAJORANT_PROGRESSIVE)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown majorant mode");
  if (!(tracker->adaptive_floor > 0.0f && tracker->adaptive_floor <= 1.0f))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "adaptive_floor must be in (0, 1]");
  if (!(tracker->probe_rate >= 0.0f && tracker->probe_rate < INFINITY))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "probe_rate must be finite and >= 0");
  if (!(tracker->probe_decay >= 0.0f && tracker->probe_decay < INFINITY))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "probe_decay must be finite and >= 0");
  if (tracker->mode == PNT_MAJORANT_PROGRESSIVE) {
    if (!tracker->recorder)
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                         "progressive mode needs the thread's recorder");
    if (pnt_recorder_grid(tracker->recorder) != tracker->grid)
      return pnt_fail(PNT_ERROR_MISMATCH, "recorder is bound to another grid");
  }
  return PNT_OK;
}

void pnt_tracker_reset_counts(pnt_tracker *tracker) {
  if (tracker) memset(&tracker->counts, 0, sizeof tracker->counts);
}

pnt_status pnt_tr_begin(pnt_tracker *tracker, pnt_tr_walk *walk,
                        const float origin[3], const float direction[3],
                        float t_min, float t_max, const pnt_rng *rng) {
  pnt_status st = pnt_tracker_validate(tracker);
  if (st != PNT_OK) return st;
  if (!origin || !direction || !rng)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL ray or rng");
  st = pnt_segment_iterator_init(&walk->it, tracker->grid, origin, direction, t_min, t_max);
  if (st != PNT_OK)
    return pnt_fail(st, "invalid ray (NaN/Inf origin or direction, or bad t range)");
  walk->origin = origin;
  walk->direction = direction;
  walk->probe_probability = 0.0f;
  walk->initial_majorant = pnt_tr_initial_majorant(tracker->grid);
  walk->cell_flags = pnt_grid_cell_flags(tracker->grid);
  walk->length_scale = sqrt((double)direction[0] * direction[0] +
                            (double)direction[1] * direction[1] +
                            (double)direction[2] * direction[2]);
  walk->path = 0.0;
  walk->initial_path = 0.0;
  walk->have_current = 0;
  walk->work = 0.0f;
  walk->over_budget = 0;
  if (tracker->mode == PNT_MAJORANT_PROGRESSIVE && tracker->probe_rate > 0.0f) {
    const double n = (double)pnt_grid_pass_count(tracker->grid);
    const double p = (double)tracker->probe_rate / pow(1.0 + n, (double)tracker->probe_decay);
    walk->probe_probability = p < 1.0 ? (float)p : 1.0f;
    pnt_tracker_probe_rng(rng, &walk->probe_rng);
  }
  tracker->counts.calls += 1;
  return PNT_OK;
}

void pnt_tr_finish(pnt_tracker *tr, pnt_tr_walk *walk, float t_end) {
  if (walk->have_current) {
    const pnt_segment *c = &walk->current;
    const float end = t_end < c->t1 ? t_end : c->t1;
    const double len = end > c->t0 ? (double)(end - c->t0) : 0.0;
    walk->path += len;
    if (pnt_tr_unobserved(walk, c)) walk->initial_path += len;
    walk->have_current = 0;
  }
  const double path = walk->path * walk->length_scale;
  const double initial = walk->initial_path * walk->length_scale;
  tr->counts.path_length += path;
  tr->counts.initial_path_length += initial;
  if (tr->mode == PNT_MAJORANT_PROGRESSIVE && path > 0.0)
    pnt_recorder_add_path(tr->recorder, path, initial);
}

pnt_status pnt_tr_over_budget(void) {
  return pnt_fail(PNT_ERROR_TOO_LARGE,
                     "ray needs more than PNT_TRACKER_MAX_EXPECTED_STEPS expected "
                     "tentative steps (zero or tiny direction with an infinite or huge "
                     "t range, or an outlier majorant): stopped");
}

void pnt_tr_probe(pnt_tracker *tr, pnt_tr_walk *walk, const pnt_segment *seg) {
  if (!pnt_tr_unobserved(walk, seg)) return; /* already raised or observed */
  if (walk->probe_probability < 1.0f &&
      !(pnt_rng_next_float(&walk->probe_rng) < walk->probe_probability))
    return;
  float t = seg->t0 + pnt_rng_next_float(&walk->probe_rng) * (seg->t1 - seg->t0);
  if (!(t < seg->t1)) t = seg->t0; /* keep the point inside this cell */
  const float *o = walk->origin, *d = walk->direction;
  const float p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
  const float raw = tr->density(tr->density_user, p);
  tr->counts.evaluations += 1;
  tr->counts.probes += 1;
  if (!(raw >= 0.0f) || raw == INFINITY) tr->counts.invalid += 1;
  else if (raw > seg->majorant) tr->counts.probe_exceeded += 1;
  /* same invalid-value rules as pnt_clamp: NaN/Inf are never recorded */
  pnt_recorder_record(tr->recorder, seg->cell, raw);
  pnt_recorder_observe(tr->recorder, seg->cell, raw);
  pnt_recorder_record_control(tr->recorder, seg->cell, raw); /* lowers floors too */
}

const char *pnt_estimator_name(pnt_transmittance_estimator est) {
  switch (est) {
  case PNT_ESTIMATOR_RATIO: return "ratio";
  case PNT_ESTIMATOR_TRACK_LENGTH: return "track-length";
  case PNT_ESTIMATOR_RESIDUAL_RATIO: return "residual-ratio";
  case PNT_ESTIMATOR_ADAPTIVE_RATIO: return "adaptive-ratio";
  }
  return "unknown";
}

const char *pnt_majorant_mode_name(pnt_majorant_mode mode) {
  switch (mode) {
  case PNT_MAJORANT_FIXED: return "fixed";
  case PNT_MAJORANT_CLAMPED: return "clamped";
  case PNT_MAJORANT_PROGRESSIVE: return "progressive";
  }
  return "unknown";
}

const char *pnt_free_flight_name(pnt_free_flight_method method) {
  switch (method) {
  case PNT_FREE_FLIGHT_DELTA: return "delta";
  case PNT_FREE_FLIGHT_WEIGHTED_DELTA: return "weighted-delta";
  }
  return "unknown";
}
