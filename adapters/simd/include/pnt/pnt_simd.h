/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_simd.h — the SIMD CPU tracker: pnt's scalar trackers (pnt_trackers.h)
 * over packets of rays, vectorised with Google Highway and dispatched at run
 * time to the best of AVX-512 / AVX2 / SSE4 / SSSE3 / scalar.
 *
 * Drop-in semantics: the same grid, the same majorant modes, the same
 * formulas and the same random streams as the scalar tracker. Each lane of a
 * packet follows one ray through pnt's majorant segments (a vectorised
 * 3D-DDA), draws exponential steps restarting at every segment boundary, and
 * evaluates the density at its tentative points through ONE interface, a
 * packet density (pnt_packet_density.h): the renderer's own function, or
 * one of pnt's: a pnt_medium (pnt_media.h: constant, ramp, gaussians, sine,
 * voxels = the dense trilinear grid, cloud = the procedural cloud; see
 * pnt_simd_medium_density) or a NanoVDB float grid (nanovdb_grid below).
 * Lanes diverge (different numbers of
 * segments and collisions): they are handled with masks, and a lane whose
 * ray ends takes the next ray of the batch at once, so the vector stays
 * full. In PROGRESSIVE mode the vector code clamps min(density, majorant)
 * itself and hands only the (rare) exceeded or invalid lanes to
 * pnt_recorder_record(), plus the counts to pnt_recorder_add_counts(): the
 * recorder ends up exactly as if every evaluation had gone through
 * pnt_clamp().
 *
 * Results agree with the scalar tracker statistically and, since both draw
 * the same random numbers from the same streams, nearly ray by ray (they
 * differ where float rounding of a segment end or of log/exp flips a
 * decision; the DDA and the transcendental functions are not bit-identical).
 *
 * Threading: one pnt_simd_tracker per thread (it holds the thread's
 * recorder), any number of them on one grid during a pass.
 */
#ifndef PNT_SIMD_H
#define PNT_SIMD_H

#include <pnt/pnt.h>

#include <pnt/pnt_media.h>
#include <pnt/pnt_packet_density.h>
#include <pnt/pnt_trackers.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A batch of rays, r_i(t) = origins[3i..3i+2] + t directions[3i..3i+2],
 * t in [t_min[i], t_max[i]] (t_min NULL: 0; t_max NULL: +INFINITY).
 * Zero-initialise it (`= {0}` in C, `{}` in C++) before setting fields, so
 * a field you leave out means its documented default (NULL / 0).
 */
typedef struct pnt_ray_batch {
  const float *origins;
  const float *directions;
  const float *t_min;
  const float *t_max;
  size_t count;
} pnt_ray_batch;

/* The SIMD tracker of one thread. Fill with pnt_simd_tracker_init. */
typedef struct pnt_simd_tracker {
  const pnt_grid *grid;
  const pnt_medium *medium;  /* checked with pnt_medium_validate; the
                                last valid medium of each thread is not
                                re-scanned while its struct is unchanged
                                (voxel values edited in place: NaN/<0/Inf
                                are sanitised and counted invalid)     */
  pnt_majorant_mode mode;    /* default FIXED                            */
  pnt_recorder *recorder;    /* PROGRESSIVE: this thread's recorder      */
  int walk_on;               /* as pnt_tracker.walk_on, default 1        */
  float adaptive_floor;      /* as pnt_tracker.adaptive_floor, 0.1       */
  pnt_tracker_counts counts; /* accumulated by every call                */
  /* NULL (default): the density is `medium`. Else a NanoVDB float grid (a
   * fog volume) is the density and `medium` is ignored: the bytes of one
   * grid as NanoVDB holds it in memory (GridHandle::data(); 32-byte
   * aligned, read-only while tracking), sampled exactly like
   * pnt_vdb_density() of adapters/vdb: world -> index with the grid's float
   * map (fmaf), trilinear over the 8 voxels around it (background outside
   * the tree), then max(0, value). Lanes look voxels up through one NanoVDB
   * ReadAccessor each (per-lane gathers), the interpolation is vectorised. */
  const void *nanovdb_grid;
  /* The renderer's own packet density (pnt_packet_density.h). When
   * density.evaluate is set it is the density and medium / nanovdb_grid are
   * ignored. Default: all zero (unset). */
  pnt_packet_density density;
  /* Discovery probes, exactly as pnt_tracker.probe_rate / probe_decay
   * (PROGRESSIVE only; same probe streams, same points, recorded only,
   * counted in counts.evaluations and counts.probes). Default 0 / 1. */
  float probe_rate;
  float probe_decay;
  /* Every density (any source) is multiplied by this before use; default
   * 1. For a renderer's extinction scale over a unit-density grid, e.g.
   * sigma_t x a NanoVDB fog volume: the result equals scale x density as
   * the scalar tracker's callback would compute it. */
  float density_scale;
  /* The bias indicator per ray (optional outputs; default NULL). counts
   * gets the batch's sums like the scalar tracker's path_length /
   * initial_path_length (the majorant path walked up to the collision or
   * the settled weight, world length, and its part in cells still at the
   * grid's initial majorant); PROGRESSIVE also hands them to the recorder
   * once per call (pnt_recorder_add_path). When these point at `count`
   * doubles, every call also writes ray i's two lengths there (0 for a
   * ray without a segment or an invalid one). Caller-owned. */
  double *ray_path_lengths;
  double *ray_initial_path_lengths;
} pnt_simd_tracker;

void pnt_simd_tracker_init(pnt_simd_tracker *tracker, const pnt_grid *grid,
                           const pnt_medium *medium);

/* 1 if this build can track NanoVDB grids (NanoVDB headers were found). */
int pnt_simd_has_nanovdb(void);

/* Estimates the transmittance of every ray of the batch with one estimator
 * (RATIO, TRACK_LENGTH = delta tracking, RESIDUAL_RATIO, ADAPTIVE_RATIO),
 * like pnt_estimate_transmittance. RESIDUAL_RATIO follows the scalar
 * tracker with tracker->control NULL: on a grid with a learned control
 * (pnt_grid_enable_control) each segment's control and floor come from
 * pnt_grid_controls / pnt_grid_floors, the rate is max(m - control,
 * control - floor) (a segment of rate 0 draws nothing) and the density is
 * clamped into [floor, m] (CLAMPED, PROGRESSIVE); on a grid without one the
 * control is m/2. In PROGRESSIVE mode on a grid with a control every
 * estimator and free flight also hands each evaluated density to
 * pnt_recorder_record_control, so the recorder's control statistics are
 * those pnt_clamp / pnt_clamp_residual would have kept. rngs[i] is
 * ray i's stream and advances exactly as the scalar tracker's would.
 * Errors: INVALID_ARGUMENT (NULL, no density source, bad
 * estimator/mode/floor, a ray with
 * NaN/Inf; that ray's estimate is 0 and the others are computed; a
 * nanovdb_grid that is not a NanoVDB float grid or misaligned),
 * UNSUPPORTED_VERSION (nanovdb_grid set in a build without NanoVDB),
 * TOO_LARGE (a ray passed the scalar trackers' work bound,
 * PNT_TRACKER_MAX_EXPECTED_STEPS: its estimate is 0, or for free flights
 * "escaped with weight 0"; the other rays are computed),
 * OUT_OF_RANGE (the scalar tracker's rule: a ray's weight overflowed to
 * +-Inf or NaN, FIXED mode with densities far above the majorant; its
 * estimate is 0, the other rays are computed; never OK with a non-finite
 * estimate), MISMATCH (recorder of another grid). With several, the first
 * of INVALID_ARGUMENT (a bad ray), TOO_LARGE, OUT_OF_RANGE is returned. */
pnt_status pnt_simd_estimate_transmittance(pnt_simd_tracker *tracker,
                                           pnt_transmittance_estimator est,
                                           const pnt_ray_batch *rays,
                                           pnt_rng *rngs, float *estimates);

/* Delta-tracking free flights for the batch, like pnt_sample_free_flight
 * with PNT_FREE_FLIGHT_DELTA: out[i] gets ray i's first real collision. */
pnt_status pnt_simd_sample_free_flight(pnt_simd_tracker *tracker,
                                       const pnt_ray_batch *rays,
                                       pnt_rng *rngs, pnt_collision *out);

/* ---- pnt's own densities as packet densities -----------------------------*/

/* The packet density of a pnt_medium: packet->user is a `const pnt_medium *`
 * (validated by the caller: pnt_medium_validate). Evaluates like
 * pnt_medium_density, vectorised for the dispatched target; any width >= 1.
 * The tracker uses it for `medium`; a renderer may call it directly. A NULL
 * packet, user or array, or width 0: nothing is written. */
void pnt_simd_medium_density(const pnt_density_packet *packet);

/* {pnt_simd_medium_density, medium, cost hint of its kind}. */
pnt_packet_density pnt_simd_medium_packet(const pnt_medium *medium);

/* A scalar pnt_density_fn (pnt_trackers.h) as a packet density, one call
 * per valid lane: lets a renderer with only a scalar density use the SIMD
 * tracker (the traversal and estimators are vectorised, its density is
 * not). packet->user is a `const pnt_scalar_density *`. A NULL packet,
 * user, array or `density` function, or width 0: nothing is written. As a
 * tracker's density, a NULL user or function (for either of these two) is
 * INVALID_ARGUMENT before any ray is walked. Zero-initialise it (`= {0}`
 * in C, `{}` in C++) before setting fields. */
typedef struct pnt_scalar_density {
  pnt_density_fn density;
  void *user;
} pnt_scalar_density;
void pnt_simd_scalar_density(const pnt_density_packet *packet);

/* ---- Run-time dispatch ---------------------------------------------------*/

/* Names of the targets compiled into the library, best first, separated by
 * spaces ("AVX3 AVX2 SSE4 SSSE3 SCALAR"). Static storage; any thread, any
 * time (built once, thread-safely). */
const char *pnt_simd_compiled_targets(void);
/* Name of the target the next call will use ("AVX3", ...). */
const char *pnt_simd_chosen_target(void);
/* Lanes per packet of the chosen target (16 for AVX3, 8 AVX2, 4 SSE4...). */
unsigned pnt_simd_lanes(void);
/* Restricts dispatch to the compiled target named `name` (for benchmarks
 * and tests; NULL or "" restores the automatic choice). Returns 0 when that
 * target is not compiled or not supported by this CPU. Process-wide: call it
 * while no tracker runs. */
int pnt_simd_force_target(const char *name);


#ifdef __cplusplus
}
#endif

#endif /* PNT_SIMD_H */
