/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_trackers.h — reference (scalar C) null-scattering trackers on pnt.
 *
 * The trackers walk a ray through pnt's majorant segments
 * (pnt_traversal.h), sample tentative points with each segment's majorant,
 * evaluate a BLACK-BOX density callback and, depending on the majorant mode,
 * pass the value through pnt's clamp query (pnt_recorder.h). They never
 * assume the density is bounded by the grid.
 *
 *   transmittance estimators   ratio, track-length (delta, binary),
 *                              residual ratio, adaptive ratio
 *   free-flight sampling       delta tracking, weighted delta tracking
 *   majorant modes             FIXED (grid as given, no clamp),
 *                              CLAMPED (clamp, never raise),
 *                              PROGRESSIVE (clamp + record; the caller ends
 *                              the pass with pnt_grid_end_pass)
 *
 * Every call counts its density evaluations (the paper's cost unit) in
 * tracker->counts. The density is taken to be 0 outside the grid's box.
 *
 * How a renderer calls it (one pnt_tracker per thread; see docs/trackers.md):
 *
 *   pnt_tracker tr;
 *   pnt_tracker_init(&tr, grid, my_density, my_user);
 *   tr.mode = PNT_MAJORANT_PROGRESSIVE;
 *   tr.recorder = recorder_of_this_thread;
 *   pnt_rng rng;
 *   pnt_rng_init(&rng, seed, pixel, pass, 0);
 *   pnt_collision c;
 *   pnt_sample_free_flight(&tr, PNT_FREE_FLIGHT_DELTA, o, d, 0, INFINITY,
 *                          &rng, &c);
 *   if (c.collided) ... scatter at c.point with throughput *= c.weight;
 *   float T;
 *   pnt_estimate_transmittance(&tr, PNT_ESTIMATOR_RATIO, p, wi, 0, t_light,
 *                              &rng, &T);                    // shadow ray
 *   ... after all threads finished the pass:
 *   pnt_grid_end_pass(grid, recorders, n_threads, &stats);
 *
 * Exact formulas (the SIMD and OpenCL trackers reimplement them):
 * see the comment blocks below and docs/trackers.md.
 */
#ifndef PNT_TRACKERS_H
#define PNT_TRACKERS_H

#include <pnt/pnt.h>
#include <pnt/pnt_kernel.h>

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================== */
/* Random numbers: a counter-based generator, 32-bit integer operations only */
/* ======================================================================== */
/*
 * A stream is identified by (seed, a, b, c), e.g. (render seed, pixel, pass,
 * bounce). Its i-th output is
 *     u_i = H(H(i ^ key0) ^ key1)
 * with H = pnt_rng_hash32 (Wellons' "triple32" integer mixer) and keys
 *     h = H(c ^ 0x9e3779b9); h = H(h ^ b); h = H(h ^ a);
 *     h = H(h ^ (uint32)(seed >> 32)); key0 = H(h ^ (uint32)seed);
 *     key1 = H(key0 ^ 0x85ebca6b);
 * Only 32-bit xor/shift/multiply: ports verbatim to OpenCL C and to SIMD
 * lanes. A stream has 2^32 outputs; streams with different ids are
 * independent for all practical purposes. Floats: (u >> 8) * 2^-24 in [0,1).
 */
typedef struct pnt_rng {
  uint32_t key0;
  uint32_t key1;
  uint32_t counter;
} pnt_rng;

/* Wellons' triple32 mixer: a bijection on 32-bit integers. */
static inline uint32_t pnt_rng_hash32(uint32_t x) { return pnt_k_hash32(x); }

/* Starts stream (seed, a, b, c) at counter 0. */
static inline void pnt_rng_init(pnt_rng *rng, uint64_t seed, uint32_t a,
                                uint32_t b, uint32_t c) {
  uint32_t h = pnt_rng_hash32(c ^ 0x9e3779b9u);
  h = pnt_rng_hash32(h ^ b);
  h = pnt_rng_hash32(h ^ a);
  h = pnt_rng_hash32(h ^ (uint32_t)(seed >> 32));
  rng->key0 = pnt_rng_hash32(h ^ (uint32_t)seed);
  rng->key1 = pnt_rng_hash32(rng->key0 ^ 0x85ebca6bu);
  rng->counter = 0;
}

/* Next 32 random bits. */
static inline uint32_t pnt_rng_next_u32(pnt_rng *rng) {
  const uint32_t bits = pnt_k_rng_bits(rng->key0, rng->key1, rng->counter);
  rng->counter += 1u;
  return bits;
}

/* Next float, uniform in [0, 1) on a 2^-24 lattice. */
static inline float pnt_rng_next_float(pnt_rng *rng) {
  return pnt_k_unit_float(pnt_rng_next_u32(rng));
}

/* ======================================================================== */
/* The tracker context                                                      */
/* ======================================================================== */

/* The medium's extinction at a world-space point (>= 0). A black box: the
 * trackers assume nothing about its maximum. NaN, negative and infinite
 * values are treated as in pnt_recorder.h (NaN/negative -> 0, +Inf -> the
 * segment's majorant) and counted in counts.invalid, in every mode. */
typedef float (*pnt_density_fn)(void *user, const float point[3]);

/* Residual ratio tracking's control density for one segment (any finite
 * value >= 0; it must depend only on the segment, never on random numbers).
 * NULL in the tracker means: half the segment's majorant. */
typedef float (*pnt_control_fn)(void *user, const pnt_segment *segment);

typedef enum pnt_majorant_mode {
  /* The grid's majorants are used as they are and the density is not
   * clamped: what renderers do today. With a non-bounding grid ratio
   * tracking stays unbiased with exploding variance, delta tracking is
   * biased: it accepts with probability min(1, mu/m), an implicit clamp. */
  PNT_MAJORANT_FIXED = 0,
  /* Every density becomes min(density, majorant of its segment): every
   * estimator is exact for that clamped medium. Nothing is recorded. */
  PNT_MAJORANT_CLAMPED = 1,
  /* Clamped through pnt_clamp(tracker->recorder, ...), which records the
   * excess; the caller raises the grid with pnt_grid_end_pass. */
  PNT_MAJORANT_PROGRESSIVE = 2
} pnt_majorant_mode;

/* What the tracker calls cost, since the last pnt_tracker_reset_counts. */
typedef struct pnt_tracker_counts {
  uint64_t evaluations; /* density callback calls (the paper's cost unit),
                           discovery probes included                       */
  uint64_t exceeded;    /* estimator evaluations with density > segment
                           majorant: clamped in CLAMPED/PROGRESSIVE, only
                           counted in FIXED (probes not included)          */
  uint64_t invalid;     /* NaN / negative / infinite densities (probes too)*/
  uint64_t segments;    /* majorant segments visited                       */
  uint64_t calls;       /* estimator / free-flight calls                   */
  uint64_t probes;      /* of `evaluations`: discovery probes (see
                           pnt_tracker.probe_rate); never in an estimate   */
  uint64_t probe_exceeded; /* probes above their segment majorant: each one
                           recorded, so its cell is raised at the pass end */
  /* The bias indicator (every mode; docs/trackers.md). The majorant path a
   * call walked: the length (in the grid's space, |direction| x parameter)
   * of the majorant segments it visited, the last one up to where the walk
   * stopped (collision, settled weight). initial_path_length is the part
   * lying in cells that nothing has observed yet (pnt_grid_cell_unobserved:
   * on a learning grid, pnt_grid_set_learning, cells without any density
   * evaluation, so observed empty cells do not count and the fraction falls
   * towards 0; on a paper-rule grid, cells whose majorant still equals the
   * grid's initial majorant, as described next). Their ratio is the share of the walked path that the grid has not
   * learned yet: a cell still at the initial value gets only
   * initial x length tentative points, so its excess is rarely even
   * evaluated and the clamp rate cannot show it. In PROGRESSIVE mode every
   * call also adds its path once to the recorder (pnt_recorder_add_path),
   * so the pass statistics carry it. Cells whose density never exceeds the
   * initial value (empty space) stay initial forever: the fraction settles
   * at their share of the path, not at 0. */
  double path_length;
  double initial_path_length;
} pnt_tracker_counts;

/* One tracker per thread: it holds the thread's recorder and counters.
 * Fill it with pnt_tracker_init, then change the fields you need. Any
 * number of trackers may share one grid during a pass. */
typedef struct pnt_tracker {
  const pnt_grid *grid;        /* majorant segments come from here          */
  pnt_density_fn density;      /* the black-box extinction                  */
  void *density_user;          /* passed to density                         */
  pnt_majorant_mode mode;      /* default PNT_MAJORANT_FIXED                */
  pnt_recorder *recorder;      /* PROGRESSIVE only: this thread's recorder,
                                  bound to grid                             */
  /* Ratio, residual-ratio and adaptive-ratio tracking: once the weight is
   * exactly 0 (a point at or above the majorant) the estimate is settled.
   * 1 (default, like the authors' code) walks on to t_max anyway, so that
   * PROGRESSIVE records excess further along the ray; 0 stops there. */
  int walk_on;
  float adaptive_floor;        /* f in lambda = max(mu_bar - mu, f mu_bar);
                                  in (0, 1], default 0.1                    */
  pnt_control_fn control;      /* residual ratio tracking; NULL: the grid's
                                  learned control if it has one, else
                                  mu_bar/2                                  */
  void *control_user;
  /* Discovery probes (PROGRESSIVE only). NOT part of the paper's method; off
   * by default (probe_rate 0). Problem they address: a cell still at the
   * grid's initial majorant m0 (0.01) gets only m0 x chord tentative points
   * per crossing ray, so with few rays per pass its excess is found many
   * passes late and those passes are heavily biased. With probes, every
   * majorant segment a call visits whose cell is unobserved
   * (pnt_grid_cell_unobserved: on a paper-rule grid, its majorant still
   * equals pnt_grid_get_desc(grid).initial_majorant) gets, with probability
   *     p = min(1, probe_rate / (1 + n)^probe_decay),  n = pnt_grid_pass_count,
   * one density evaluation at a uniform point of the segment that is only
   * RECORDED (pnt_recorder_record), never used by the estimate. Its random
   * numbers come from a stream derived from rng's keys and counter at the
   * call's start (pnt_tracker_probe_rng), so rng and the estimate are
   * bit-identical with probes on or off. The pass stays an exact estimator
   * of the clamped medium of its grid; probes only change later passes'
   * grids, which depend on earlier passes alone (as with recorded
   * tentative points). Cost: at most one evaluation per visited initial
   * segment; none once a cell is raised; with probe_decay > 0 it also
   * vanishes in cells whose density never exceeds m0 (probe_decay 1: about
   * probe_rate x ln N probes per crossing over N passes). Counted in
   * counts.evaluations and counts.probes. */
  float probe_rate;            /* >= 0, finite; 0 (default): no probes       */
  float probe_decay;           /* >= 0, finite; default 1                    */
  pnt_tracker_counts counts;   /* accumulated by every call                 */
} pnt_tracker;

/* The probe stream of a call that starts with `rng` (the ray's stream):
 *     key0' = H(key0 ^ H(counter ^ 0x2545f491)), key1' = H(key1 ^ key0' ^
 *     0x68e31da4), counter' = 0   (H = pnt_rng_hash32).
 * Per probed segment: if p < 1, one float u (probe iff u < p); then one
 * float v, the probe at t0 + v (t1 - t0) (t0 if that rounds to t1). */
static inline void pnt_tracker_probe_rng(const pnt_rng *rng, pnt_rng *probe) {
  probe->key0 = pnt_rng_hash32(rng->key0 ^ pnt_rng_hash32(rng->counter ^ 0x2545f491u));
  probe->key1 = pnt_rng_hash32(rng->key1 ^ probe->key0 ^ 0x68e31da4u);
  probe->counter = 0;
}

/* Defaults as documented above; counts zeroed. */
PNT_API void pnt_tracker_init(pnt_tracker *tracker, const pnt_grid *grid,
                              pnt_density_fn density, void *density_user);

/* PNT_OK, or INVALID_ARGUMENT (NULL grid/density, bad mode, floor outside
 * (0,1], negative/NaN/Inf probe_rate or probe_decay, PROGRESSIVE without
 * recorder) or MISMATCH (recorder of another
 * grid), with the message set. Every entry point below checks this. */
PNT_API pnt_status pnt_tracker_validate(const pnt_tracker *tracker);


/* Zeroes tracker->counts. */
PNT_API void pnt_tracker_reset_counts(pnt_tracker *tracker);

/* ======================================================================== */
/* Transmittance estimators                                                 */
/* ======================================================================== */
/*
 * All estimate T = exp(-int_{t_min}^{t_max} mu(r(t)) dt) along
 * r(t) = origin + t * direction (mu as seen in the tracker's mode). Per
 * majorant segment [t0, t1) with majorant m, tentative points come from
 * exponential steps (memoryless, so each segment restarts its draw):
 *
 * RATIO          rate m; weight *= 1 - mu(x)/m at each point.
 * TRACK_LENGTH   rate m; at each point a real collision with probability
 *                min(1, mu/m) returns 0; reaching t_max returns 1.
 * RESIDUAL_RATIO control c = control(segment) (>= 0), rate
 *                r = max(m - c, c); weight *= exp(-c (t1 - t0)) per segment
 *                and *= 1 - (mu(x) - c)/r per point. (mu <= m gives factors
 *                in [0, 2].) With tracker->control NULL on a grid with a
 *                learned control (pnt_grid_enable_control): c =
 *                pnt_grid_controls()[cell], floor f = pnt_grid_floors()[cell],
 *                r = max(m - c, c - f), and mu is clamped into [f, m]
 *                (CLAMPED; PROGRESSIVE through pnt_clamp_residual, which
 *                records excess and undershoot); r = 0 (f = c = m) makes the
 *                segment exactly exp(-c (t1 - t0)). With control NULL on a
 *                grid without a control: c = m/2, as before.
 * ADAPTIVE_RATIO the paper's estimator. Rate lambda(t) is piecewise
 *                constant and predictable: at the ray start lambda = m;
 *                after a point x with density mu, lambda =
 *                max(m - mu, f m); entering a segment with majorant m'
 *                after the last evaluated density mu_last, lambda =
 *                max(m' - mu_last, f m') (m' if nothing evaluated yet).
 *                Weight: exp(-(m - lambda) dt) for every piece dt of the
 *                ray walked at rate lambda inside a segment of majorant m,
 *                times (m - mu(x))/lambda at each point x.
 *                Unbiased for ANY positive predictable lambda and any mu
 *                (Y(t) = W(t) exp(int mu) is a martingale), so changing
 *                m and lambda at segment boundaries keeps it exact.
 *
 * *estimate gets the estimate (0 on error). rng advances.
 * Errors: INVALID_ARGUMENT (tracker, NULL pointers, bad estimator, ray
 * input as for pnt_segment_iterator_init), MISMATCH, TOO_LARGE (the work
 * bound below).
 *
 * Work bound: every estimator and free-flight sampler takes tentative steps
 * at a rate <= m, so a call's expected step count is at most the sum over
 * its segments of m * (t1 - t0). A call whose sum passes
 * PNT_TRACKER_MAX_EXPECTED_STEPS stops at the segment that passes it and
 * returns TOO_LARGE (estimate 0, or "escaped, weight 0"): an all-zero or
 * tiny direction with t_max = +inf, a huge t range, or an outlier majorant
 * (see max_majorant in pnt_grid.h) then costs bounded time instead of
 * hours. The actual count is Poisson-like around the expectation.
 */
#define PNT_TRACKER_MAX_EXPECTED_STEPS 16777216.0 /* 2^24 per call */
typedef enum pnt_transmittance_estimator {
  PNT_ESTIMATOR_RATIO = 0,
  PNT_ESTIMATOR_TRACK_LENGTH = 1,
  PNT_ESTIMATOR_RESIDUAL_RATIO = 2,
  PNT_ESTIMATOR_ADAPTIVE_RATIO = 3
} pnt_transmittance_estimator;
#define PNT_ESTIMATOR_COUNT 4

/* Short constant name ("ratio", "track-length", ...), "unknown" else. */
PNT_API const char *pnt_estimator_name(pnt_transmittance_estimator est);
/* "fixed", "clamped", "progressive", "unknown". */
PNT_API const char *pnt_majorant_mode_name(pnt_majorant_mode mode);

PNT_API pnt_status pnt_estimate_transmittance(
    pnt_tracker *tracker, pnt_transmittance_estimator estimator,
    const float origin[3], const float direction[3], float t_min, float t_max,
    pnt_rng *rng, float *estimate);

/* ======================================================================== */
/* Free-flight (distance) sampling                                          */
/* ======================================================================== */
/*
 * DELTA           rate m; at each tentative point a real collision with
 *                 probability min(1, mu/m), weight 1. A clamped point
 *                 (mu > m in CLAMPED/PROGRESSIVE: its density becomes m)
 *                 is always a real collision. In FIXED mode with mu > m: biased (implicit
 *                 clamp) and silently so.
 * WEIGHTED_DELTA  rate m; real with probability q = mu / (mu + |m - mu|),
 *                 weight *= mu / (m q) if real, (m - mu) / (m (1 - q)) if
 *                 null. Identical to DELTA when mu <= m (all weights 1);
 *                 unbiased with signed weights when mu > m (FIXED mode).
 *
 * Unbiasedness means: E[weight * 1{collided, t in A}] = int_A mu T dt and
 * E[weight * 1{escaped}] = T(t_min, t_max). The renderer scatters or absorbs
 * at a real collision with its albedo (pnt keeps the albedo; the clamped
 * extinction scales both).
 */
typedef enum pnt_free_flight_method {
  PNT_FREE_FLIGHT_DELTA = 0,
  PNT_FREE_FLIGHT_WEIGHTED_DELTA = 1
} pnt_free_flight_method;

typedef struct pnt_collision {
  int collided;     /* 1: real collision at t; 0: escaped to t_max         */
  int clamped;      /* 1: the density exceeded the segment majorant (it was
                       clamped in CLAMPED/PROGRESSIVE)                    */
  float t;          /* collision parameter, or t_max when escaped          */
  float point[3];   /* origin + t * direction (collisions only)            */
  float weight;     /* throughput factor (1 for DELTA)                     */
  float density;    /* extinction used at the collision (clamped value in
                       CLAMPED/PROGRESSIVE)                                */
  float majorant;   /* the segment majorant at the collision               */
  uint32_t cell;    /* its cell                                            */
} pnt_collision;

/* Short constant name ("delta", "weighted-delta"), "unknown" else. */
PNT_API const char *pnt_free_flight_name(pnt_free_flight_method method);

/* Samples the first real collision in [t_min, t_max]. Errors as for
 * pnt_estimate_transmittance; on error *out says "escaped, weight 0". */
PNT_API pnt_status pnt_sample_free_flight(pnt_tracker *tracker,
                                          pnt_free_flight_method method,
                                          const float origin[3],
                                          const float direction[3],
                                          float t_min, float t_max,
                                          pnt_rng *rng, pnt_collision *out);

/* ======================================================================== */
/* Discovery (before the first image pass; see pnt/pnt_schedule.h)          */
/* ======================================================================== */
/*
 * A probe-only walk of one ray: EVERY majorant segment [t0, t1) of the ray
 * is cut into `points` equal strata (1..65536) and the density is evaluated
 * once in each, at t0 + (k + u)/points (t1 - t0) with u a float of rng (t0 if
 * that rounds to t1), stratified so that a thin feature along the ray is
 * found for sure once the strata are shorter than it, and only RECORDED (pnt_recorder_record),
 * never used in an estimate; each evaluation is also added to the
 * recorder's counts (pnt_recorder_add_counts: an evaluation, and a clamp
 * when it exceeded the segment), so a discovery round's pnt_pass_stats
 * count its probes. Trace the renderer's own first rays (camera rays) with
 * it, end the round with pnt_grid_end_pass, and repeat while the schedule
 * says so: the image passes that follow start from a grid learned where the
 * image looks. The image passes stay exact for their grids (discovery only
 * changes which grid a pass has, never a pass's estimator).
 * Cost: `points` evaluations per visited segment (counts.evaluations and
 * counts.probes; *evaluations, may be NULL, gets this call's). PROGRESSIVE
 * mode only (INVALID_ARGUMENT otherwise); other errors as for
 * pnt_estimate_transmittance. The walked path enters the indicator
 * (path_length) like any call.
 */
PNT_API pnt_status pnt_tracker_discover(pnt_tracker *tracker, const float origin[3],
                                        const float direction[3], float t_min,
                                        float t_max, uint32_t points, pnt_rng *rng,
                                        uint64_t *evaluations);

/*
 * Discovery at a cost that does not grow with the cell count, for grids
 * that learn coarse-to-fine (pnt_grid_set_learning): `points` (1..65536)
 * recorded-only density evaluations per RAY, stratified over the part of
 * [t_min, t_max] inside the grid (point k uniform in stratum k), each
 * recorded and observed in the cell it lies in; the cells between them are
 * inferred at the pass end from the smallest block with observed cells.
 * Counting, modes and errors as pnt_tracker_discover. *t_pick (may be
 * NULL) gets the parameter of one of the probe points, chosen with
 * probability proportional to its density (where a free flight along the
 * ray tends to collide: a start for the discovery of the shadow and bounce
 * rays the renderer will trace from there), INFINITY when every density was
 * 0 or the ray misses the grid. The walk may stop before the grid's exit
 * once the last point is evaluated (its path enters the indicator).
 */
PNT_API pnt_status pnt_tracker_discover_points(pnt_tracker *tracker, const float origin[3],
                                               const float direction[3], float t_min,
                                               float t_max, uint32_t points, pnt_rng *rng,
                                               float *t_pick, uint64_t *evaluations);

#ifdef __cplusplus
}
#endif

#endif /* PNT_TRACKERS_H */
