/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_recorder.h — clamp queries and per-thread max-excess recording.
 *
 * Inside a pass a tracker passes every density evaluation mu(x) through
 * pnt_clamp(recorder, cell(x), mu(x)). It returns min(mu, majorant(cell)),
 * so every estimator sees a medium bounded by the grid (unbiased for that
 * clamped medium, low variance). When mu exceeds the majorant the recorder
 * keeps the largest density seen in that cell; the pass-boundary merge
 * (pnt_pass.h) raises those cells for the next pass.
 *
 * Threading: a recorder belongs to ONE thread at a time (like a zstd
 * context); give each worker thread (or work-group) its own. Recorders only
 * read the shared grid, so all of them can clamp concurrently. Never clamp
 * while the grid is being changed (pass boundary).
 *
 * Memory: a recorder is a sparse hash map from exceeded cell to largest
 * density, so it grows with the number of cells actually exceeded in the
 * pass, not with the grid size. If it cannot grow (out of memory), the value
 * still clamps, the record is dropped and counted in `dropped`; the merge
 * reports it and the cell is found again in a later pass.
 *
 * Densities that are not valid extinctions — NaN, negative, -Inf — clamp to
 * 0 (the point behaves as empty space) and count as `invalid`. +Inf clamps
 * to the majorant and counts as `invalid` too: it is never recorded, so NaN
 * and Inf never enter a majorant. A cell index out of range also returns 0
 * and counts as invalid. Invalid evaluations are a renderer's bug to fix:
 * the pass statistics report them.
 */
#ifndef PNT_RECORDER_H
#define PNT_RECORDER_H

#include "pnt_grid.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Opaque handle. */
typedef struct pnt_recorder pnt_recorder;

/* Counters of one recorder since the last pass boundary. The core fills
 * every field when it writes one (pnt_recorder_get_counts). A caller that
 * fills one itself (device counts for pnt_grid_end_pass_dense) must start
 * from pnt_recorder_counts_init (or `= {0}`) and then set the fields it has:
 * a field left at 0 means "none" and adds nothing, so code written against
 * an older ABI stays right when fields are added. A field the caller never
 * wrote holds whatever its memory held, and the core reads it as a count:
 * such a struct gives wrong statistics (a garbage path length is dropped and
 * counted as invalid), never a crash. */
typedef struct pnt_recorder_counts {
  uint64_t evaluations; /* clamp queries (each density evaluation)       */
  uint64_t clamps;      /* evaluations whose density exceeded the cell    */
  uint64_t invalid;     /* NaN / negative / infinite densities, bad cells */
  uint64_t dropped;     /* exceeded records lost to a failed allocation   */
  /* The bias indicator's inputs, reported by trackers (pnt_recorder_add_path):
   * majorant-segment length traversed, and the part of it that lay in cells
   * not yet observed (pnt_grid_cell_unobserved; on a paper-rule grid: cells
   * whose majorant still equals the grid's initial majorant). */
  double path_length;
  double initial_path_length;
} pnt_recorder_counts;

/* Sets every field of *counts to 0 ("nothing counted"); NULL is a no-op.
 * Start here before filling counts by hand. */
PNT_API void pnt_recorder_counts_init(pnt_recorder_counts *counts);

/* Creates a recorder bound to one grid (it reads the grid's majorants; the
 * grid must outlive it: destroy every recorder before its grid, since
 * pnt_recorder_destroy also unbinds it from the grid, which counts its bound
 * recorders for pnt_grid_enable_control). *out owns it; free with
 * pnt_recorder_destroy.
 * Errors: INVALID_ARGUMENT, OUT_OF_MEMORY. */
PNT_API pnt_status pnt_recorder_create(const pnt_grid *grid,
                                       pnt_recorder **out);

/* Frees a recorder; NULL is a no-op. Unmerged records are lost. */
PNT_API void pnt_recorder_destroy(pnt_recorder *recorder);

/* The clamp query (hot path): returns min(density, majorant(cell)), records
 * an excess, counts the evaluation. See the header comment for invalid
 * densities. Not thread-safe on one recorder. */
PNT_API float pnt_clamp(pnt_recorder *recorder, uint32_t cell, float density);

/* The same for n evaluations at once, in place: densities[i] becomes
 * pnt_clamp(recorder, cells[i], densities[i]). For packet and SIMD trackers.*/
PNT_API void pnt_clamp_n(pnt_recorder *recorder, const uint32_t *cells,
                         float *densities, size_t n);

/* For vectorised trackers that compute min(density, majorant) themselves:
 * records one density that exceeded its cell (no-op when it does not, same
 * invalid-value rules) WITHOUT counting an evaluation. Pair it with
 * pnt_recorder_add_counts so the statistics stay right. */
PNT_API void pnt_recorder_record(pnt_recorder *recorder, uint32_t cell,
                                 float density);

/* For vectorised trackers on a learning grid (pnt_grid_set_learning): notes
 * one valid density evaluated in `cell` (observed, its largest density and
 * count; pnt_clamp does this itself) WITHOUT counting an evaluation or
 * recording an excess. A no-op for an invalid density or a grid that does
 * not learn; a bad cell counts as invalid. Cheap when the grid does not
 * learn (one load), so trackers may call it unconditionally, or skip it
 * when pnt_grid_cell_flags() is NULL. Memory: 8 bytes per cell evaluated,
 * in pages of 4096 cells allocated on first use; a failed allocation leaves
 * the cell unobserved (the safe side) and counts as `dropped`. */
PNT_API void pnt_recorder_observe(pnt_recorder *recorder, uint32_t cell, float density);

/* Adds evaluation and clamp counts done outside pnt_clamp. */
PNT_API void pnt_recorder_add_counts(pnt_recorder *recorder,
                                     uint64_t evaluations, uint64_t clamps);

/* Reports traversed path for the bias indicator: `length` of majorant
 * segments walked (ray-parameter units, summed over segments) and the part
 * `initial_length` (<= length) in cells that nothing has observed yet
 * (pnt_grid_cell_unobserved: on a learning grid, cells with no evaluation so
 * far; on a paper-rule grid, cells whose majorant still equals
 * pnt_grid_initial_majorant()), where the clamp may still hide density that
 * no tentative point has found. Observed empty cells are not counted. Call it once per ray
 * (or per batch) with locally summed values; it costs two additions.
 * Negative or non-finite values are ignored and counted as invalid;
 * initial_length is capped at length. Not thread-safe on one recorder. */
PNT_API void pnt_recorder_add_path(pnt_recorder *recorder, double length,
                                   double initial_length);

/* Reads the counters since the last pass boundary (all fields; all 0 for a
 * NULL recorder). */
PNT_API void pnt_recorder_get_counts(const pnt_recorder *recorder,
                                     pnt_recorder_counts *counts);

/* Number of distinct cells recorded as exceeded since the last boundary. */
PNT_API uint32_t pnt_recorder_exceeded_cells(const pnt_recorder *recorder);

/* Largest density recorded for a cell this pass, or 0 if none. */
PNT_API float pnt_recorder_max_density(const pnt_recorder *recorder,
                                       uint32_t cell);

/* Writes the recorder's records into a dense per-cell array, keeping the
 * larger value: max_density[c] = max(max_density[c], largest density
 * recorded in cell c this pass). Start from an array of zeros; call it for
 * every recorder of a pass to get their union, the input of
 * pnt_grid_end_pass_dense. This is how records leave the process: the
 * per-cell maximum of several processes is an element-wise max reduction
 * (an MPI_Allreduce with MPI_MAX, see adapters/mpi), and ending the pass on
 * it gives the grid pnt_grid_end_pass would give from all the recorders.
 * The recorder is not changed. Errors: INVALID_ARGUMENT (NULL), MISMATCH
 * (n_cells is not the grid's cell count); the array is then unchanged. */
PNT_API pnt_status pnt_recorder_export_dense(const pnt_recorder *recorder,
                                             float *max_density,
                                             uint64_t n_cells);

/* This pass's observations (every valid density evaluated, on a grid that
 * learns; pnt_grid_set_learning) into dense arrays, merged: seen_max[c] =
 * max(seen_max[c], largest density evaluated in cell c), seen_count[c] +=
 * their number. Start from zeros; call it for every recorder of a pass; the
 * arrays go with the export_dense maxima to
 * pnt_grid_end_pass_dense_observed. Nothing is added on a paper-rule grid.
 * Errors: INVALID_ARGUMENT (NULL), MISMATCH (n_cells); arrays unchanged. */
PNT_API pnt_status pnt_recorder_export_observations(const pnt_recorder *recorder,
                                                    float *seen_max,
                                                    uint64_t *seen_count,
                                                    uint64_t n_cells);

/* The clamp query of residual ratio tracking over a learned control
 * (pnt_grid_enable_control): returns density clamped into [floor,
 * majorant] of its cell (pnt_grid_floors), records an excess above exactly
 * as pnt_clamp does, records an undershoot below the floor (it lowers the
 * floor at the pass boundary), accumulates the cell's control statistics,
 * observes for a learning grid, and counts the evaluation (an undershoot is
 * not counted in `clamps`, which counts excess only). Invalid densities and
 * cells as pnt_clamp (NaN/negative -> 0 is then below the floor but NOT
 * raised to it: it counts as invalid and returns 0). On a grid without a
 * control it is pnt_clamp. Not thread-safe on one recorder. */
PNT_API float pnt_clamp_residual(pnt_recorder *recorder, uint32_t cell, float density);

/* For vectorised trackers that clamp into [floor, majorant] themselves:
 * notes one valid density evaluated in `cell` in the control statistics
 * (lowest density, hence an undershoot; count; sum) WITHOUT counting an
 * evaluation, recording an excess or observing. Pair it with
 * pnt_recorder_record (the excess), pnt_recorder_observe (learning grids)
 * and pnt_recorder_add_counts. A no-op for an invalid density or a grid
 * without a control; a bad cell counts as invalid. pnt_clamp and
 * pnt_clamp_residual do this themselves on a grid with a control.
 * Memory: 16 bytes per cell, in pages of 1024 cells allocated on first use.
 * A failed allocation counts as `dropped` and sets the floor of that page's
 * cells to 0 for good at the next boundary: the safe side, because a floor
 * can only bias by being too HIGH (a lost undershoot would keep it there),
 * and 0 is below every density; the cells then cost like ratio tracking. */
PNT_API void pnt_recorder_record_control(pnt_recorder *recorder, uint32_t cell,
                                         float density);

/* This pass's control statistics into dense arrays, merged: seen_min[c] =
 * min(seen_min[c], smallest valid density evaluated in c), seen_sum[c] +=
 * the sum of the evaluated densities each clamped to the cell's majorant,
 * seen_count[c] += their number. Start from +Inf / 0 / 0 (a reduction over
 * processes is an element-wise min, sum, sum); the arrays go to
 * pnt_grid_end_pass_dense_control. A page lost to a failed allocation
 * exports seen_min 0 for its cells (see pnt_recorder_record_control).
 * Nothing is added on a grid without a control. The sum is kept in fixed
 * point per recorder, so pnt_grid_end_pass is independent of how the
 * evaluations were split between recorders; summing exported doubles may
 * differ from it in the last bits of the control, never in exactness.
 * Errors: INVALID_ARGUMENT (NULL), MISMATCH (n_cells); arrays unchanged. */
PNT_API pnt_status pnt_recorder_export_control(const pnt_recorder *recorder,
                                               float *seen_min, double *seen_sum,
                                               uint64_t *seen_count, uint64_t n_cells);

/* Forgets all records and counters (the merge does this itself). */
PNT_API void pnt_recorder_reset(pnt_recorder *recorder);

/* The grid this recorder is bound to. */
PNT_API const pnt_grid *pnt_recorder_grid(const pnt_recorder *recorder);

#ifdef __cplusplus
}
#endif

#endif /* PNT_RECORDER_H */
