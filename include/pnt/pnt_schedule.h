/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_schedule.h — which passes enter the image: discovery before the first
 * image pass, and the warm-up rule that keeps the learning phase out.
 *
 * Progressive null tracking is consistent, not unbiased: a pass rendered on a
 * grid that is still far too low is biased, and the running average keeps
 * that bias for thousands of passes (its share falls like 1/N, the standard
 * error like 1/sqrt(N)). The schedule is a small policy object that every
 * renderer (pnt-render, the pbrt-v4 adapter, ...) feeds with the statistics
 * of each pass; it answers three questions:
 *
 * 1. DISCOVERY: "run another discovery round?" A discovery round traces the
 *    renderer's own first rays with probes only (pnt_tracker_discover in the
 *    trackers adapter: one recorded-only density evaluation per majorant
 *    segment) and ends with pnt_grid_end_pass, before any pass enters the
 *    image. Round r (0, 1, ...) probes every segment at 2^r stratified
 *    points (pnt_schedule_discovery_points), so its cost doubles and thin
 *    features along the rays are found for sure once the strata are shorter
 *    than them. Rule: the first round always runs (when discovery_rounds >
 *    0); another runs while rounds < discovery_rounds, the last round still
 *    found excess (clamps > 0) and was not settled (below), and the
 *    evaluations spent so far plus twice the last round's stay within
 *    discovery_budget (the renderer's bound; pnt-render uses 16 probes per
 *    grid cell: 16 x cell count, or on a grid that learns coarse-to-fine one
 *    evaluation per camera sample of a pass, with points per ray,
 *    pnt_tracker_discover_points). Round 1's cost is one evaluation per
 *    majorant segment of every first ray, whatever the budget. Discovery
 *    changes only the grid the first image pass starts
 *    from, never an estimator: every image pass stays exact for its grid.
 * 2. WARM-UP: "does the next pass enter the image?" Passes are warm-up (weight
 *    0) until the grid has settled; after the first settled pass every pass
 *    enters (warm-up is a prefix). A pass, or discovery round, is SETTLED when
 *      clamps <= settle_clamp_rate x evaluations (1%), and
 *      its initial_path_fraction f fell by at most
 *        settle_fraction_change x f_prev + 0.001 from the previous one's
 *        f_prev (the first record has no previous one: not settled),
 *      and f <= PNT_SCHEDULE_MAX_UNOBSERVED_FRACTION (1/2): most of the path
 *        must cross cells that something has observed.
 *    The indicator is judged mainly by its CHANGE: on a paper-rule grid
 *    (pnt_grid.h) cells in truly empty space stay at the initial majorant
 *    forever, so f settles at their share of the path, not at 0; on a
 *    learning grid f counts unobserved cells only and falls towards 0. The
 *    bound on f keeps a grid whose cells nothing has observed (a fine grid:
 *    they get almost no tentative points, so f barely changes) from being
 *    called settled. The decision for pass k uses only passes
 *    before k (never the pass's own outcome), so it selects no pass by its
 *    noise. Bound: at most floor(warmup_max_share x image_passes) warm-up
 *    passes (image_passes 0, open-ended: at most 8); then every pass enters.
 * 3. WEIGHT: a pass that enters weighs its number of samples (renderers with
 *    waves of different sizes, e.g. pbrt-v4's, average by samples).
 *
 * `image_passes` N means: N passes enter the image; the renderer renders
 * N + (warm-up passes) <= N (1 + warmup_max_share) passes in all, plus the
 * discovery rounds.
 *
 * An opaque object (ABI 2; it was a public struct before): one per render,
 * used by one thread (the one that ends passes); created from a descriptor
 * and the image-pass count, destroyed by the caller. Its state is read
 * through accessors and saved/restored for checkpoints with
 * pnt_schedule_save / pnt_schedule_load (a versioned byte format), so
 * the bookkeeping can change without breaking callers or checkpoints.
 * Calls after create allocate nothing and fail only on bad arguments.
 */
#ifndef PNT_SCHEDULE_H
#define PNT_SCHEDULE_H

#include "pnt_pass.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The most initial_path_fraction a settled record may have (see above). */
#define PNT_SCHEDULE_MAX_UNOBSERVED_FRACTION 0.5

typedef struct pnt_schedule_desc {
  uint32_t discovery_rounds;   /* most discovery rounds; 0: none (the
                                  paper's method). Default 4              */
  double discovery_budget;     /* most evaluations of all rounds (> 0);
                                  default 0 = unlimited: set it            */
  int warmup;                  /* 1 (default): the warm-up rule; 0: every
                                  pass enters (the paper's method)         */
  double warmup_max_share;     /* in [0, 1]; default 0.125                 */
  double settle_clamp_rate;    /* >= 0; default 1e-2                       */
  double settle_fraction_change; /* >= 0, relative; default 0.1            */
} pnt_schedule_desc;

/* Opaque (pnt_schedule_create). */
typedef struct pnt_schedule pnt_schedule;

/* Defaults as documented above. */
PNT_API void pnt_schedule_desc_init(pnt_schedule_desc *desc);

/* A schedule for a render of image_passes passes (0: open-ended), the
 * descriptor copied. *out is set on success only; free it with
 * pnt_schedule_destroy. Errors: INVALID_ARGUMENT (NULL, a value out of
 * range), OUT_OF_MEMORY; message set. */
PNT_API pnt_status pnt_schedule_create(const pnt_schedule_desc *desc,
                                       uint64_t image_passes,
                                       pnt_schedule **out);

/* Frees a schedule (NULL: nothing). */
PNT_API void pnt_schedule_destroy(pnt_schedule *schedule);

/* 1: run (another) discovery round now; 0: discovery is over. */
PNT_API int pnt_schedule_discovering(const pnt_schedule *schedule);

/* Stratified probe points per segment of the next discovery round: 2^rounds
 * (capped at 65536). */
PNT_API uint32_t pnt_schedule_discovery_points(const pnt_schedule *schedule);

/* Feeds the statistics of the discovery round just ended. */
PNT_API void pnt_schedule_end_round(pnt_schedule *schedule,
                                    const pnt_pass_stats *stats);

/* The weight of the next pass in the image: 0 (warm-up) or `samples`.
 * NaN, negative or infinite samples: 0, with the error message set. */
PNT_API double pnt_schedule_pass_weight(const pnt_schedule *schedule,
                                        double samples);

/* Feeds the statistics of the image-phase pass just ended (`samples`: its
 * samples, the weight it got if it entered). Errors: INVALID_ARGUMENT
 * (NULL schedule; samples NaN, negative or infinite), nothing changed. */
PNT_API pnt_status pnt_schedule_end_pass(pnt_schedule *schedule,
                                   const pnt_pass_stats *stats, double samples);

/* 1 when image_passes passes have entered the image (never if open-ended). */
PNT_API int pnt_schedule_done(const pnt_schedule *schedule);

/* Sets N, the passes meant to enter the image (0: open-ended). Before the
 * first image-phase pass, or without warm-up, any N is taken. After passes
 * (a render resumed with another N) it is taken only when the passes so far
 * are exactly those a schedule created with N would have decided: its
 * warm-up cap (floor(warmup_max_share x N)) would not have ended, or kept,
 * the warm-up differently. A warm-up that is still running and reaches the
 * new cap ends now. An N below the passes that entered already makes
 * pnt_schedule_done true. Errors: INVALID_ARGUMENT (NULL), MISMATCH (the
 * warm-up would have run differently; the message says how); nothing
 * changed. */
PNT_API pnt_status pnt_schedule_set_image_passes(pnt_schedule *schedule,
                                                 uint64_t image_passes);

/* What the schedule has done (NULL schedule: 0, desc zeroed). */
PNT_API void pnt_schedule_get_desc(const pnt_schedule *schedule,
                                   pnt_schedule_desc *desc);
PNT_API uint64_t pnt_schedule_image_passes(const pnt_schedule *schedule);
/* discovery rounds done, and their evaluations */
PNT_API uint32_t pnt_schedule_rounds(const pnt_schedule *schedule);
PNT_API double pnt_schedule_discovery_evaluations(const pnt_schedule *schedule);
/* image-phase passes done (warm-up included), of them warm-up, entered */
PNT_API uint64_t pnt_schedule_passes(const pnt_schedule *schedule);
PNT_API uint64_t pnt_schedule_warmup_passes(const pnt_schedule *schedule);
PNT_API uint64_t pnt_schedule_entered_passes(const pnt_schedule *schedule);
/* the image's total weight (samples of the entered passes) */
PNT_API double pnt_schedule_entered_samples(const pnt_schedule *schedule);
/* 1: the warm-up rule still runs (the next pass is warm-up unless the cap
 * is reached) */
PNT_API int pnt_schedule_warming(const pnt_schedule *schedule);

/* Save and restore (checkpoints). The state (descriptor, N, every counter
 * and the last record's settling) as bytes: "PNTSCHED", u32 format version
 * (PNT_SCHEDULE_STATE_VERSION), u32 payload length, the payload, u32 CRC-32
 * of everything before it; little-endian whatever the host. A restored
 * schedule decides exactly as the saved one would have. */
#define PNT_SCHEDULE_STATE_VERSION 1u

/* Bytes pnt_schedule_save writes (0 for NULL). */
PNT_API uint64_t pnt_schedule_state_size(const pnt_schedule *schedule);

/* Writes the state into buffer. Errors: INVALID_ARGUMENT (NULL),
 * TOO_LARGE (size < pnt_schedule_state_size; *written, when not NULL,
 * then holds the size needed); nothing written on error. */
PNT_API pnt_status pnt_schedule_save(const pnt_schedule *schedule, void *buffer,
                                     uint64_t size, uint64_t *written);

/* A new schedule from bytes written by pnt_schedule_save. Everything is
 * checked before anything is allocated: CORRUPT_DATA (truncated, longer,
 * bad magic, length or checksum, a descriptor out of range, a state the
 * schedule cannot reach), UNSUPPORTED_VERSION (a newer format),
 * INVALID_ARGUMENT (NULL), OUT_OF_MEMORY; message set, *out untouched. */
PNT_API pnt_status pnt_schedule_load(const void *buffer, uint64_t size,
                                     pnt_schedule **out);

#ifdef __cplusplus
}
#endif

#endif /* PNT_SCHEDULE_H */
