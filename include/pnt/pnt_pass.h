/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_pass.h — the pass boundary: merge what recorders saw, raise majorants.
 *
 * A pass is a unit of rendering work during which the grid is fixed (e.g. one
 * sample per pixel over the image). When it ends, ONE thread calls
 * pnt_grid_end_pass() with every recorder used in the pass, after all worker
 * threads have stopped clamping. For every cell whose largest seen density d
 * exceeded its majorant m, the new majorant is
 *     min(max_majorant, d + delta_absolute + delta_relative * d)   (> m).
 * On a paper-rule grid (the default of pnt_grid_create) cells never
 * exceeded keep their value: majorants never decrease. On a learning grid
 * (pnt_grid_set_learning, pnt_grid.h "Learning") the merge also folds the
 * recorders' observations into the grid and then runs the learning step:
 * tightening of inherited values, coarse-to-fine inference for unobserved
 * cells, prior floors. Either way the grid changes only here, so every pass
 * is an exact estimator of the medium clamped to the grid it ran on.
 *
 * The result depends only on the set of densities seen, not on how they are
 * split between recorders or in which order recorders are given (max is
 * commutative and associative), so a render is deterministic for any thread
 * count. Like Embree's commit, this is the one point where shared state
 * changes.
 *
 * Failure loses nothing: on any error neither the grid nor the recorders are
 * changed, and the call can be retried.
 */
#ifndef PNT_PASS_H
#define PNT_PASS_H

#include "pnt_recorder.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What happened in the pass that just ended. */
typedef struct pnt_pass_stats {
  uint64_t pass_index;   /* 0 for the first pass ended on the grid          */
  uint64_t evaluations;  /* density evaluations (clamp queries)             */
  uint64_t clamps;       /* evaluations above their cell's majorant         */
  uint64_t invalid;      /* NaN/negative/Inf densities, bad cells or entries*/
  uint64_t dropped;      /* records lost to out-of-memory in recorders      */
  uint32_t cells_exceeded; /* distinct cells exceeded in the pass           */
  uint32_t cells_raised; /* cells whose majorant went up (<= exceeded; a cell
                            already at max_majorant cannot go up)           */
  float max_excess;      /* largest (density - majorant) seen, 0 if none    */
  uint32_t max_excess_cell; /* its cell (smallest index on ties), 0 if none */
  /* The bias indicator (see pnt_recorder_add_path). The clamp rate alone
   * cannot show a grid that is far from bounding: a cell still at its tiny
   * initial majorant receives almost no tentative points, so it is rarely
   * evaluated and rarely clamps. The share of traversed path in unobserved
   * cells can (pnt_grid_cell_unobserved). On a paper-rule grid that means
   * cells still at the initial value, and cells in truly empty space stay
   * there for good, so the fraction falls to a floor, not to zero: judge it
   * by its settling. On a learning grid observed empty cells do not count,
   * so the fraction falls towards 0 as the grid gets observed. */
  double path_length;            /* summed over recorders / from counts   */
  double initial_path_length;    /* of which in unobserved cells          */
  double initial_path_fraction;  /* initial / path, 0 when no path        */
} pnt_pass_stats;

/* Ends a pass: merges the recorders (all bound to `grid`; n may be 0), raises
 * the exceeded cells, resets the recorders and, if stats is not NULL, fills
 * it. On a grid with a learned control (pnt_grid_enable_control) it also
 * folds the recorders' control statistics into the grid and applies the
 * control rule of pnt_grid.h after the majorant steps.
 * Not thread-safe: no other thread may use the grid or these recorders
 * during the call. Errors: INVALID_ARGUMENT (NULL grid, NULL array with n>0,
 * a NULL or repeated recorder), MISMATCH (a recorder of another grid),
 * OUT_OF_MEMORY (nothing changed). */
PNT_API pnt_status pnt_grid_end_pass(pnt_grid *grid,
                                     pnt_recorder *const *recorders,
                                     size_t n_recorders,
                                     pnt_pass_stats *stats);

/* Ends a pass from a dense per-cell array instead of recorders: for device
 * trackers (an atomic-max buffer, see below) and excess gathered by other
 * processes. max_density[c] is the largest density seen in cell c during the
 * pass, or 0 (or anything <= the cell's majorant) for "not exceeded".
 * Entries that are NaN, negative or infinite are skipped and counted as
 * invalid. `counts` (may be NULL) adds evaluation/clamp/invalid counts made
 * on the device (and the indicator's path lengths) to the statistics: fill
 * it from pnt_recorder_counts_init (every field 0) so that fields you do not
 * count are 0, not stack garbage. Non-finite or negative path lengths are
 * dropped and counted as one invalid record. n_cells must equal the cell
 * count (MISMATCH otherwise). The array is not modified. A grid with a
 * learned control is refused (INVALID_ARGUMENT): use
 * pnt_grid_end_pass_dense_control.
 *
 * Device note: for non-negative IEEE floats, a < b exactly when their bit
 * patterns compare so as unsigned 32-bit integers, so a kernel can keep the
 * per-cell maximum with atomic_max on the bits. */
PNT_API pnt_status pnt_grid_end_pass_dense(pnt_grid *grid,
                                           const float *max_density,
                                           uint64_t n_cells,
                                           const pnt_recorder_counts *counts,
                                           pnt_pass_stats *stats);

/* pnt_grid_end_pass_dense for a grid that learns (pnt_grid_set_learning):
 * also merges the pass's observations, dense: seen_max[c] the largest valid
 * density evaluated in cell c and seen_count[c] how many (0: none), as
 * pnt_recorder_export_observations gives them (an element-wise max and sum
 * over processes reduce them). Given the union of the recorders' maxima,
 * observations and counts, the grid afterwards equals the one
 * pnt_grid_end_pass gives from those recorders, bit for bit. On a grid
 * with the paper's rule the observations are ignored. Errors:
 * INVALID_ARGUMENT (NULL; an observed maximum negative or not finite; a grid
 * with a control: use pnt_grid_end_pass_dense_control),
 * MISMATCH (n_cells); nothing changes then. */
PNT_API pnt_status pnt_grid_end_pass_dense_observed(pnt_grid *grid,
                                                    const float *max_density,
                                                    const float *seen_max,
                                                    const uint64_t *seen_count,
                                                    uint64_t n_cells,
                                                    const pnt_recorder_counts *counts,
                                                    pnt_pass_stats *stats);

/* The dense boundary of a grid with a learned control
 * (pnt_grid_enable_control): pnt_grid_end_pass_dense_observed plus the
 * pass's control statistics, dense, as pnt_recorder_export_control gives
 * them (seen_min +Inf or anything for a cell with seen_count_control 0).
 * seen_max and seen_count may both be NULL (then exceeded cells count as
 * observed by their maximum, as in pnt_grid_end_pass_dense); they are
 * ignored on a grid that does not learn. Given the union of the recorders'
 * arrays the grid afterwards equals the one pnt_grid_end_pass gives, up to
 * the rounding of the summed densities (pnt_recorder_export_control).
 * pnt_grid_end_pass_dense and pnt_grid_end_pass_dense_observed refuse a
 * grid with a control (INVALID_ARGUMENT: they would drop the undershoots,
 * and a floor that never lowers keeps its bias). Errors: INVALID_ARGUMENT
 * (NULL; grid without a control; only one of seen_max / seen_count; an
 * observed maximum, seen minimum (for a counted cell) or sum negative or
 * not finite), MISMATCH (n_cells); nothing changes then. */
PNT_API pnt_status pnt_grid_end_pass_dense_control(pnt_grid *grid,
                                                   const float *max_density,
                                                   const float *seen_max,
                                                   const uint64_t *seen_count,
                                                   const float *seen_min,
                                                   const double *seen_sum,
                                                   const uint64_t *seen_count_control,
                                                   uint64_t n_cells,
                                                   const pnt_recorder_counts *counts,
                                                   pnt_pass_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* PNT_PASS_H */
