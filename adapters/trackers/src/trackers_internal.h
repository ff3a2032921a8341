/* SPDX-License-Identifier: Apache-2.0 */
/* trackers_internal.h — what the estimators and free-flight samplers share:
 * tracker checks, exponential steps and the mode-dependent density lookup. */
#ifndef PNT_TRACKERS_INTERNAL_H
#define PNT_TRACKERS_INTERNAL_H

#include <pnt/pnt_trackers.h>

#include <math.h>

#include "pnt_fail.h" /* errors: pnt_fail, the core's one channel */

/* One call's walk along its ray: the segment iterator, the ray, and the
 * discovery-probe state (pnt_tracker.probe_rate). */
typedef struct pnt_tr_walk {
  pnt_segment_iterator it;
  const float *origin;
  const float *direction;
  float probe_probability; /* per initial-majorant segment; 0: no probes */
  float initial_majorant;  /* the grid's initial majorant                */
  const uint8_t *cell_flags; /* pnt_grid_cell_flags, NULL: paper's view   */
  pnt_rng probe_rng;       /* derived from the ray's stream              */
  /* The bias indicator's path (pnt_tracker_counts.path_length): finished
   * segments are summed here, the current one is added by pnt_tr_finish. */
  double length_scale;     /* |direction|: ray parameter -> length       */
  double path;             /* majorant path of the finished segments     */
  double initial_path;     /* of it: in cells not yet observed           */
  pnt_segment current;     /* the segment being walked                   */
  int have_current;
  float work;              /* sum of m * (t1 - t0) over segments so far   */
  int over_budget;         /* work passed PNT_TRACKER_MAX_EXPECTED_STEPS  */
} pnt_tr_walk;

/* The grid's initial majorant (cells still at it count as "initial" in the
 * bias indicator and get discovery probes). */
static inline float pnt_tr_initial_majorant(const pnt_grid *grid) {
  return pnt_grid_initial_majorant(grid);
}

/* The bias indicator's and the probes' test: nothing has observed the
 * segment's cell yet (pnt_grid_cell_unobserved, without the call). */
static inline int pnt_tr_unobserved(const pnt_tr_walk *walk, const pnt_segment *seg) {
  return walk->cell_flags ? !(walk->cell_flags[seg->cell] & PNT_CELL_OBSERVED)
                          : seg->majorant == walk->initial_majorant;
}

/* Validates the tracker and starts the segment walk; PNT_OK or an error. */
pnt_status pnt_tr_begin(pnt_tracker *tracker, pnt_tr_walk *walk,
                        const float origin[3], const float direction[3],
                        float t_min, float t_max, const pnt_rng *rng);

/* The error of a walk stopped by the work bound. */
pnt_status pnt_tr_over_budget(void);

/* The discovery probe of one segment (see pnt_tracker.probe_rate): maybe
 * one recorded-only density evaluation; never touches the ray's stream. */
void pnt_tr_probe(pnt_tracker *tracker, pnt_tr_walk *walk, const pnt_segment *seg);

/* Next majorant segment of the walk (0 when done, or when the walk would
 * pass the work bound: then walk->over_budget is set); counts it and runs
 * its discovery probe. */
static inline int pnt_tr_next_segment(pnt_tracker *tracker, pnt_tr_walk *walk,
                                      pnt_segment *seg) {
  if (walk->have_current) { /* the previous segment was walked to its end */
    const double len = (double)(walk->current.t1 - walk->current.t0);
    walk->path += len;
    if (pnt_tr_unobserved(walk, &walk->current)) walk->initial_path += len;
    walk->have_current = 0;
  }
  if (!pnt_segment_iterator_next(&walk->it, seg)) return 0;
  walk->work += seg->majorant * (seg->t1 - seg->t0); /* a bound: float will do */
  if (!(walk->work <= (float)PNT_TRACKER_MAX_EXPECTED_STEPS)) {
    walk->over_budget = 1;
    return 0;
  }
  walk->current = *seg;
  walk->have_current = 1;
  tracker->counts.segments += 1;
  if (walk->probe_probability > 0.0f) pnt_tr_probe(tracker, walk, seg);
  return 1;
}

/* Ends a call's walk at ray parameter t_end (INFINITY: the walk reached
 * t_max): adds the walked majorant path to tracker->counts and, in
 * PROGRESSIVE mode, to the recorder (pnt_recorder_add_path, once per call). */
void pnt_tr_finish(pnt_tracker *tracker, pnt_tr_walk *walk, float t_end);

/* Exponential step of rate `rate` (> 0): -ln(1 - u) / rate, u in [0,1). */
static inline float pnt_tr_step(pnt_rng *rng, float rate) {
  return pnt_k_exp_step(pnt_rng_next_float(rng), rate);
}

/* t + dt, always strictly greater than t (so a walk ends even when dt is
 * below the float spacing at t). */
static inline float pnt_tr_advance(float t, float dt) { return pnt_k_advance(t, dt); }

/* Result of one density lookup. */
typedef struct pnt_tr_sample {
  float mu;     /* the density the estimator uses (clamped unless FIXED) */
  int exceeded; /* the density was above the segment majorant            */
} pnt_tr_sample;

/* One density evaluation at origin + t * direction with the counts every
 * estimator keeps: the raw value, sanitised (pnt_k_sanitize: NaN/negative
 * -> 0, +Inf -> majorant, counted invalid) and whether it exceeded the
 * segment majorant (counted). */
typedef struct pnt_tr_eval {
  float raw, value;
  int exceeded;
} pnt_tr_eval;

static inline pnt_tr_eval pnt_tr_evaluate(pnt_tracker *tr, const pnt_segment *seg,
                                          const float origin[3], const float direction[3],
                                          float t) {
  const float p[3] = {origin[0] + t * direction[0], origin[1] + t * direction[1],
                      origin[2] + t * direction[2]};
  pnt_tr_eval e;
  e.raw = tr->density(tr->density_user, p);
  const pnt_k_density k = pnt_k_sanitize(e.raw, seg->majorant);
  e.value = k.value;
  e.exceeded = k.value > seg->majorant;
  tr->counts.evaluations += 1;
  tr->counts.invalid += (uint64_t)k.invalid;
  tr->counts.exceeded += (uint64_t)e.exceeded;
  return e;
}

/* Evaluates the density at origin + t * direction in the tracker's mode
 * (pnt_tr_evaluate), then clamps (CLAMPED), or clamps + records through
 * pnt_clamp (PROGRESSIVE). */
static inline pnt_tr_sample pnt_tr_density(pnt_tracker *tr,
                                           const pnt_segment *seg,
                                           const float origin[3],
                                           const float direction[3],
                                           float t) {
  const pnt_tr_eval e = pnt_tr_evaluate(tr, seg, origin, direction, t);
  const float value = e.value, raw = e.raw;
  pnt_tr_sample s;
  s.exceeded = e.exceeded;
  switch (tr->mode) {
  case PNT_MAJORANT_CLAMPED:
    s.mu = pnt_k_clamp_to(value, seg->majorant);
    break;
  case PNT_MAJORANT_PROGRESSIVE:
    /* pnt_clamp applies the same invalid-value rules and records. */
    s.mu = pnt_clamp(tr->recorder, seg->cell, raw);
    break;
  default:
    s.mu = value;
    break;
  }
  return s;
}

/* A walk's tentative points at the segment majorant (ratio tracking, track
 * length, delta free flights): exponential steps of rate m restarting at
 * every segment boundary (memorylessness), the density evaluated at each.
 * Zero-initialise it; pnt_tr_next_point fills seg, t and s. */
typedef struct pnt_tr_point {
  pnt_segment seg;  /* the segment the point lies in             */
  float t;          /* its ray parameter                         */
  pnt_tr_sample s;  /* the density there (pnt_tr_density)        */
  int in_segment;   /* private: 1 while seg has points left      */
} pnt_tr_point;

/* Next tentative point of the walk; 0 when the walk is done (or over its
 * work bound). Draws and evaluations happen in the same order as a loop
 * over segments with an inner stepping loop. */
static inline int pnt_tr_next_point(pnt_tracker *tr, pnt_tr_walk *walk, const float o[3],
                                    const float d[3], pnt_rng *rng, pnt_tr_point *p) {
  for (;;) {
    if (!p->in_segment) {
      if (!pnt_tr_next_segment(tr, walk, &p->seg)) return 0;
      p->t = p->seg.t0;
      p->in_segment = 1;
    }
    p->t = pnt_tr_advance(p->t, pnt_tr_step(rng, p->seg.majorant));
    if (p->t < p->seg.t1) {
      p->s = pnt_tr_density(tr, &p->seg, o, d, p->t);
      return 1;
    }
    p->in_segment = 0;
  }
}

#endif /* PNT_TRACKERS_INTERNAL_H */
