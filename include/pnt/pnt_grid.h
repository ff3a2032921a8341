/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_grid.h — the majorant grid.
 *
 * A pnt_grid is a piecewise-constant majorant mu_bar(x) over an axis-aligned
 * box, one float per cell of a res[0] x res[1] x res[2] lattice. Cells are
 * numbered x fastest: cell = x + res[0] * (y + res[1] * z).
 *
 * Life cycle and threading (like a zstd dictionary, committed like an Embree
 * scene):
 *   - create it once from a pnt_grid_desc;
 *   - during a pass it is READ-ONLY: any number of threads may call the const
 *     functions here, traverse it (pnt_traversal.h) and clamp against it
 *     through their own recorders (pnt_recorder.h) at the same time;
 *   - between passes, and only then, one thread changes it: the pass-boundary
 *     merge (pnt_pass.h), pnt_grid_set_majorants(), pnt_grid_load_majorants().
 *     No other call may run on the grid or its recorders meanwhile.
 *
 * Invariant: every majorant is finite and > 0 (a zero majorant would hide the
 * cell from a tracker, so excess there could never be seen).
 */
#ifndef PNT_GRID_H
#define PNT_GRID_H

#include "pnt_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest resolution per axis and largest total number of cells. 1024^3
 * cells take 4 GiB of floats; anything larger is PNT_ERROR_TOO_LARGE. */
#define PNT_MAX_RESOLUTION 4096u
#define PNT_MAX_CELLS (1u << 30)

/* Opaque handle. */
typedef struct pnt_grid pnt_grid;

/* Everything that defines a grid. Fill it with pnt_grid_desc_init() first,
 * then change what you need. The update policy: at a pass boundary a cell
 * whose largest seen density d exceeded its majorant becomes
 *     min(max_majorant, d + delta_absolute + delta_relative * d).
 * delta_absolute + delta_relative * d > 0 is what guarantees that a bounding
 * majorant is reached after finitely many passes (the supremum of a
 * continuous density is almost never sampled exactly, so raising to the
 * largest density seen alone could approach it forever), so a descriptor with both
 * deltas 0 is rejected (INVALID_ARGUMENT); either one > 0 is enough (every
 * recorded density is > 0).
 *
 * Outlier densities: one finite but absurd value (a shader returning 1e30)
 * raises its cell to that value for good, and every later ray through the
 * cell takes ~majorant x length tentative steps. The core cannot know the
 * scene's scale, so max_majorant defaults to FLT_MAX here; renderers should
 * set a cap (pnt-render: --max-majorant, default 1e6 per unit length) and
 * report raises that hit it (pnt_pass_stats). A cap below the true maximum
 * density makes the cell's majorant non-bounding: the clamp then biases the
 * result there, which the clamp counts show. */
typedef struct pnt_grid_desc {
  float box_min[3];       /* world-space box; box_min < box_max on every axis */
  float box_max[3];
  uint32_t resolution[3]; /* cells per axis, 1..PNT_MAX_RESOLUTION            */
  float initial_majorant; /* every cell's starting majorant, finite, > 0     */
  float delta_absolute;   /* added on a raise, >= 0                          */
  float delta_relative;   /* fraction of the seen density added, >= 0        */
  float max_majorant;     /* a raise never goes above this; finite,
                             >= initial_majorant                             */
} pnt_grid_desc;

/* The defaults, in one place: the values of the paper's code. Adapters and
 * renderers take their defaults from here (or from pnt_grid_desc_init). */
#define PNT_DEFAULT_RESOLUTION 64u
#define PNT_DEFAULT_INITIAL_MAJORANT 0.01f
#define PNT_DEFAULT_DELTA_ABSOLUTE 0.2f
#define PNT_DEFAULT_DELTA_RELATIVE 0.0f

/* Defaults: unit box [0,1]^3, PNT_DEFAULT_RESOLUTION^3 cells, the
 * PNT_DEFAULT_* majorant and deltas above, max_majorant FLT_MAX. */
PNT_API void pnt_grid_desc_init(pnt_grid_desc *desc);

/* pnt_grid_desc_init, then the box [box_min, box_max] and `resolution`
 * cells on every axis: the set-up most callers need, in one call. Nothing
 * is checked here (pnt_grid_create validates). NULL desc is a no-op; NULL
 * box pointers keep the unit box. */
PNT_API void pnt_grid_desc_init_box(pnt_grid_desc *desc, const float box_min[3],
                                    const float box_max[3], uint32_t resolution);

/* Checks a descriptor without allocating: PNT_OK or the status create would
 * return (with the message set). */
PNT_API pnt_status pnt_grid_desc_validate(const pnt_grid_desc *desc);

/* Creates a grid with every cell at desc->initial_majorant. On success *out
 * owns a new grid (free it with pnt_grid_destroy); on failure *out is NULL.
 * Errors: INVALID_ARGUMENT (NULL, NaN/Inf, empty box, zero resolution,
 * non-positive initial majorant, negative or NaN deltas), TOO_LARGE,
 * OUT_OF_MEMORY. */
PNT_API pnt_status pnt_grid_create(const pnt_grid_desc *desc, pnt_grid **out);

/* Frees a grid; NULL is a no-op. Its recorders must be destroyed first. */
PNT_API void pnt_grid_destroy(pnt_grid *grid);

/* Copies the grid's descriptor into *desc. */
PNT_API void pnt_grid_get_desc(const pnt_grid *grid, pnt_grid_desc *desc);

/* Number of cells (res[0]*res[1]*res[2]). */
PNT_API uint32_t pnt_grid_cell_count(const pnt_grid *grid);

/* The descriptor's initial_majorant: a cell whose majorant still equals it
 * was never raised (nor set to another value), so density there may still be
 * hidden by the clamp. Trackers compare segment majorants with it for the
 * bias indicator (pnt_recorder_add_path). */
PNT_API float pnt_grid_initial_majorant(const pnt_grid *grid);

/* Number of passes ended on this grid so far (merges, loads carry it). */
PNT_API uint64_t pnt_grid_pass_count(const pnt_grid *grid);

/* Majorant of one cell; 0 for a cell index out of range (never a valid
 * majorant, so a caller can tell). */
PNT_API float pnt_grid_majorant(const pnt_grid *grid, uint32_t cell);

/* The whole majorant array, cell_count floats, x fastest. Read-only; valid
 * until the grid is destroyed; its contents change only at pass boundaries,
 * so a device tracker may upload it once per pass. */
PNT_API const float *pnt_grid_majorants(const pnt_grid *grid);

/* Maps a world-space point to its cell. A point on the box's max face
 * belongs to the last cell. Errors: INVALID_ARGUMENT (NULL or NaN),
 * OUT_OF_RANGE (outside the closed box). */
PNT_API pnt_status pnt_grid_cell_of_point(const pnt_grid *grid,
                                          const float point[3],
                                          uint32_t *cell);

/* Cell index -> lattice coordinates; OUT_OF_RANGE for a bad index. */
PNT_API pnt_status pnt_grid_cell_coords(const pnt_grid *grid, uint32_t cell,
                                        uint32_t coords[3]);

/* World-space bounds of one cell; OUT_OF_RANGE for a bad index. */
PNT_API pnt_status pnt_grid_cell_bounds(const pnt_grid *grid, uint32_t cell,
                                        float cell_min[3], float cell_max[3]);

/* Sets every majorant from the caller's array (count must equal the cell
 * count), e.g. voxel maxima for an oracle/baked baseline. Every value must be
 * finite and > 0; otherwise nothing changes (INVALID_ARGUMENT, the message
 * names the first bad cell). Not during a pass. */
PNT_API pnt_status pnt_grid_set_majorants(pnt_grid *grid, const float *values,
                                          uint64_t count);

/* Sets every cell to one value (finite, > 0). Not during a pass. */
PNT_API pnt_status pnt_grid_fill(pnt_grid *grid, float value);

/* Summary of the current majorants. majorant_integral = sum over cells of
 * majorant * cell volume: the expected number of tentative collisions is
 * proportional to it, so it predicts a tracker's cost. */
typedef struct pnt_grid_summary {
  float min_majorant;
  float max_majorant;
  double mean_majorant;
  double majorant_integral;
} pnt_grid_summary;

PNT_API void pnt_grid_summarize(const pnt_grid *grid,
                                pnt_grid_summary *summary);

#ifdef __cplusplus
}
#endif

#endif /* PNT_GRID_H */
