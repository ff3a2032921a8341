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
 *     merge (pnt_pass.h), pnt_grid_set_majorants(), pnt_grid_load_majorants(),
 *     pnt_grid_set_learning(), pnt_grid_set_prior() (see "Learning" below).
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
 * hidden by the clamp. On a grid without cell flags trackers compare segment
 * majorants with it for the bias indicator; with flags (learning or priors,
 * below) they ask pnt_grid_cell_unobserved instead. */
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

/* ---- Learning: coarse-to-fine, tightening, priors ------------------------
 *
 * A grid made by pnt_grid_create learns by the paper's rule: a cell moves
 * only when a density above its majorant was seen in it, and then to that
 * density + delta. On a fine grid most cells are never evaluated in the
 * first passes (a cell at the tiny initial majorant gets almost no tentative
 * points), so they keep hiding density for many passes: a 128^3 grid renders
 * more biased than a 16^3 one. pnt_grid_set_learning switches a grid to the
 * learning rule below; the paper's rule stays available (flags 0).
 *
 * A cell is OBSERVED once at least one valid density was evaluated in it
 * (pnt_clamp, pnt_clamp_n, pnt_recorder_observe; an exceeded record or a
 * positive entry of pnt_grid_end_pass_dense counts too), or it has an exact
 * prior. The grid keeps, per cell, the largest valid density evaluated and
 * the number of evaluations over all passes. What a cell's majorant is:
 *   - during a pass: a fixed value (the grid never changes inside a pass);
 *   - at a pass boundary, in this order:
 *     1. the paper's raise: a cell whose largest density d this pass exceeded
 *        its majorant takes min(max_majorant, d + delta) (its own evidence);
 *     2. TIGHTENING (PNT_LEARN_TIGHTEN): an observed cell whose value was
 *        inherited (step 3) and that has at least tighten_evaluations
 *        evaluations takes its own value: max(initial, prior,
 *        raise(largest density seen in it)) -- never above what it had;
 *     3. COARSE-TO-FINE (PNT_LEARN_COARSE_TO_FINE): an unobserved cell takes
 *        max(its value, inherit_scale x B), where B is the largest value of
 *        the observed cells in the smallest block of 2^k x 2^k x 2^k cells
 *        (k = 1, 2, ..., aligned to multiples of 2^k) around it that holds
 *        any observed cell (an observed cell whose value is itself inherited
 *        contributes its own value of step 2 instead). Such a cell is marked
 *        INHERITED. Unobserved cells only ever go up, except with
 *        PNT_LEARN_REINFER: then every INHERITED cell (not exact) takes the
 *        value of the current pyramid at each boundary, up or down (an
 *        observed one never below its own value), so values inferred early
 *        from few observations (large blocks, near the global maximum)
 *        come down as smaller blocks get observed, instead of waiting for
 *        tighten_evaluations evaluations of their own;
 *     4. no cell is below its prior floor (pnt_grid_set_prior).
 *
 * Why every pass stays exact: the grid is fixed during the pass, and the
 * clamp min(mu, majorant) makes each estimator exact for the clamped medium
 * of that grid, whatever values steps 1-4 chose. Why learning stays
 * consistent: inference and priors only raise; tightening lowers a cell to
 * no less than raise(largest density seen in it) >= what step 1 would give,
 * so a tightened cell that is exceeded again is raised again by step 1, and
 * its value after any raise is its own evidence (never tightened again). A
 * cell whose density exceeds its majorant on a set of positive measure that
 * rays cross is evaluated there with positive probability every pass, so it
 * keeps being raised (by delta > 0 at least) until it bounds the density:
 * the paper's argument, unchanged. What inference risks is cost (too high
 * inherited bounds), which tightening takes back. REINFER may lower an
 * inherited cell below its density; it is then a cell like any other that
 * rays evaluate with positive probability (its majorant is > 0), raised by
 * step 1 with its own evidence, which REINFER never undercuts. The tightening confidence:
 * if the n evaluation points of a cell were independent uniform draws over
 * it, the chance that a fraction p of the cell lies above their maximum is
 * at most (1 - p)^n; the default n = 64 gives p = 4.6% at 95%. Points along
 * rays are not independent, so this is a guide, not a guarantee: exactness
 * does not depend on it, only how soon a low cell is found again.
 *
 * Memory: learning adds 9 bytes per cell to the grid (flags, largest density,
 * count), 4 more with a prior, and ~cell_count/7 floats of pyramid; each
 * recorder adds 8 bytes per cell it evaluated, in pages of 4096 cells.
 */

/* Learning flags (pnt_learn_desc.flags). */
#define PNT_LEARN_OBSERVE 1u          /* keep per-cell observations       */
#define PNT_LEARN_COARSE_TO_FINE 2u   /* step 3 (needs OBSERVE)           */
#define PNT_LEARN_TIGHTEN 4u          /* step 2 (needs OBSERVE)           */
#define PNT_LEARN_REINFER 8u          /* step 3 each boundary, up or down
                                         (needs COARSE_TO_FINE)           */
#define PNT_LEARN_PAPER 0u            /* the paper's rule only            */
#define PNT_LEARN_DEFAULT \
  (PNT_LEARN_OBSERVE | PNT_LEARN_COARSE_TO_FINE | PNT_LEARN_TIGHTEN)

typedef struct pnt_learn_desc {
  uint32_t flags;               /* PNT_LEARN_* bits                        */
  uint32_t tighten_evaluations; /* >= 1; default 64                         */
  float inherit_scale;          /* safety factor of step 3, finite, >= 1;
                                   default 1                                */
} pnt_learn_desc;

/* Defaults: PNT_LEARN_DEFAULT, 64, 1. NULL is a no-op. */
PNT_API void pnt_learn_desc_init(pnt_learn_desc *desc);

/* Switches the grid's learning rule (not during a pass: like
 * pnt_grid_end_pass, no other call may run on the grid or its recorders).
 * Switching on starts the observations from the current values (a cell is
 * observed iff its majorant differs from the initial one, or it has an exact
 * prior); recorders pick the rule up at their next evaluation. flags 0 frees
 * the learning state and returns to the paper's rule. Errors:
 * INVALID_ARGUMENT (NULL grid, unknown flag bits, COARSE_TO_FINE or TIGHTEN
 * without OBSERVE, tighten_evaluations 0, inherit_scale < 1 or not finite),
 * OUT_OF_MEMORY; nothing changes on error. */
PNT_API pnt_status pnt_grid_set_learning(pnt_grid *grid, const pnt_learn_desc *desc);

/* The grid's learning rule (flags 0 for the paper's rule). */
PNT_API void pnt_grid_get_learning(const pnt_grid *grid, pnt_learn_desc *desc);

/* Bits of pnt_grid_cell_flags(). */
#define PNT_CELL_OBSERVED 1u  /* evaluated at least once (or exact prior) */
#define PNT_CELL_INHERITED 2u /* value from coarse-to-fine, not its own   */
#define PNT_CELL_EXACT 4u     /* exact prior: its bound is known          */

/* Per-cell PNT_CELL_* bits, cell_count bytes, or NULL when the grid neither
 * learns nor has a prior (then "observed" means "majorant != initial
 * majorant", the paper's view). Read-only, changes only at pass boundaries
 * (like the majorants): trackers read it for the bias indicator
 * (pnt_grid_cell_unobserved) and device trackers may upload it per pass. */
PNT_API const uint8_t *pnt_grid_cell_flags(const pnt_grid *grid);

/* 1 when nothing has observed the cell yet: its PNT_CELL_OBSERVED bit is
 * clear, or, without flags, its majorant equals the initial majorant.
 * 0 for a bad cell or NULL grid. The bias indicator counts path in such
 * cells (pnt_recorder_add_path). */
PNT_API int pnt_grid_cell_unobserved(const pnt_grid *grid, uint32_t cell);

/* Renderer priors: per-cell bounds the renderer already knows. floors[c]
 * (finite, >= 0; 0 = no prior for the cell) is a value the cell's majorant
 * never goes below from now on; exact (may be NULL) marks cells whose floor
 * is a true bound of the density there: such a cell takes max(floor,
 * initial majorant), needs no learning and counts as observed (it is still
 * raised if a density above it is seen: a wrong "exact" prior costs bias for
 * one pass, not forever). A floor that is not a bound is simply learned past
 * by the raises. Replaces an earlier prior; count must equal the cell count
 * (MISMATCH). Floors above max_majorant are capped at it. Not during a pass.
 * Errors: INVALID_ARGUMENT (NULL, NaN/Inf/negative floor, the message names
 * the first bad cell), MISMATCH, OUT_OF_MEMORY; nothing changes on error. */
PNT_API pnt_status pnt_grid_set_prior(pnt_grid *grid, const float *floors,
                                      const uint8_t *exact, uint64_t count);

/* Number of cells observed, and of them inherited / exact; unobserved cells
 * of the grid are count - observed. All 0 without flags. */
typedef struct pnt_grid_learning_stats {
  uint32_t observed;
  uint32_t inherited;   /* any cell (observed or not) with an inherited value */
  uint32_t exact;
} pnt_grid_learning_stats;

PNT_API void pnt_grid_learning_summary(const pnt_grid *grid,
                                       pnt_grid_learning_stats *stats);

/* The learning state (per-cell flags, largest density seen, evaluation
 * counts; on a grid with a control also the control's evidence: lowest
 * density, count and sum), for checkpoints: a renderer that saves the majorants
 * (pnt_io.h) and wants a resumed render to be bit-identical saves this too,
 * and restores it after the majorants and pnt_grid_set_learning. Native
 * byte order, with a small header (cell count): for checkpoints read back on
 * the same kind of machine, not an exchange format. Priors are not part of
 * it (the renderer sets them again). Size 0 when the grid neither learns nor
 * has a control. Version 2 since the control; version-1 states (no control
 * part) still load on a learning grid and leave its control as it is. */
PNT_API uint64_t pnt_grid_learning_state_size(const pnt_grid *grid);

/* Writes the state into buffer (size >= pnt_grid_learning_state_size).
 * Errors: INVALID_ARGUMENT (NULL, grid does not learn), TOO_LARGE (buffer
 * too small; *written then holds the size needed). */
PNT_API pnt_status pnt_grid_save_learning_state(const pnt_grid *grid, void *buffer,
                                                uint64_t size, uint64_t *written);

/* Restores a state written by pnt_grid_save_learning_state on a grid of the
 * same cell count that learns (and has a control when the state has one;
 * the control and floor are then recomputed from it and the current
 * majorants, so restore the majorants first). Everything is checked before
 * anything changes: INVALID_ARGUMENT (NULL, grid neither learns nor has a
 * control, bad header, flag bits or densities), MISMATCH (size, cell count,
 * or the state's parts do not match the grid's learning / control). Not
 * during a pass. */
PNT_API pnt_status pnt_grid_load_learning_state(pnt_grid *grid, const void *buffer,
                                                uint64_t size);

/* ---- Learned control (residual ratio tracking) ---------------------------
 *
 * Residual ratio tracking (Novak et al. 2014) splits the density into a
 * control mu_c, whose transmittance exp(-mu_c L) is exact, and a residual
 * mu - mu_c, tracked at a rate that bounds |mu - mu_c|. A black-box density
 * gives no control and no bound on the residual from below, so a grid can
 * LEARN both per cell, as it learns majorants. Opt-in: a grid without it
 * has no control arrays and pnt_clamp does no extra work on it.
 *
 * Per cell the grid keeps, over all passes: lowest[c], the smallest valid
 * density evaluated in the cell (pnt_clamp, pnt_clamp_residual,
 * pnt_recorder_record_control; undershoots included), and the number and
 * sum of the evaluated densities, each first clamped to the majorant of its
 * pass. THE RULE, applied at every pass boundary after the majorant steps
 * (raise, tightening, inference, priors) and after set_majorants / fill /
 * load, with m the cell's new majorant and lower(x) = max(0, x -
 * delta_absolute - delta_relative * x) (the raise's deltas, downwards):
 *     floor[c]   = min(lower(lowest[c]), lower(m))       (0 if never evaluated)
 *     control[c] = min(max(mean[c], floor[c]), m)         (0 if never evaluated)
 * so 0 <= floor < m (strictly: m > 0 and a delta > 0) and floor <= control
 * <= m in every cell; an unobserved cell has floor 0 and control 0, where
 * residual ratio tracking is plain ratio tracking. Both are pure functions
 * of the evidence and the current majorant, fixed for a whole pass and
 * computed from earlier passes only. A majorant tightened or set below the
 * control pulls the control (and the floor) down with it.
 *
 * Why every pass is exact: during a pass the grid is fixed and a residual
 * tracker clamps each density into [floor, majorant] of its cell
 * (pnt_clamp_residual), so for the clamped medium |mu - control| <=
 * pnt_grid_residual_majorant, which is all residual ratio tracking needs to
 * be unbiased for any fixed control. Why the method is consistent: a
 * density below its floor is clamped UP (bias), recorded as an undershoot
 * and lowers lowest[c]; a cell whose density lies below its floor on a set
 * of positive measure that rays cross is evaluated there with positive
 * probability every pass (its residual majorant is > 0 because floor < m),
 * and the margin (the deltas) makes a floor below the infimum reached after
 * finitely many passes, exactly as the raise's delta does for the majorant.
 * The control itself never affects exactness, only variance.
 *
 * Memory: 28 bytes per cell on the grid (lowest, count, sum, floor,
 * control); each recorder adds 16 bytes per cell it evaluated, in pages of
 * 1024 cells allocated on first use. Cost: a pass boundary merges the pages
 * that were evaluated and reruns the rule on the cells evaluated or raised
 * (on every cell when the grid learns or has a prior, like the learning).
 * Grid files (pnt_io.h) hold majorants only; the control's evidence is part
 * of the learning state below (pnt_grid_save_learning_state).
 */

/* Gives the grid a learned control. Choose it right after pnt_grid_create
 * (or pnt_grid_deserialize / pnt_grid_load when restoring a checkpoint,
 * before pnt_grid_load_learning_state): allowed while no recorder is bound
 * to the grid (recorders cache what the control needs). On a grid whose
 * passes already ended the control starts without evidence (control and
 * floor 0 in every cell: ratio tracking) until passes record some or the
 * learning state restores it. Calling it again on a grid that has a
 * control is a no-op (PNT_OK). Errors: INVALID_ARGUMENT (NULL grid; a
 * recorder exists), OUT_OF_MEMORY; nothing changes on error. Not during a
 * pass. */
PNT_API pnt_status pnt_grid_enable_control(pnt_grid *grid);

/* 1 when the grid has a learned control, 0 otherwise (and for NULL). */
PNT_API int pnt_grid_has_control(const pnt_grid *grid);

/* Per-cell control density mu_c, cell_count floats, or NULL without a
 * control. Read-only; changes only at pass boundaries (like the majorants),
 * so a device tracker may upload it once per pass. */
PNT_API const float *pnt_grid_controls(const pnt_grid *grid);

/* Per-cell learned LOWER bound of the density (the floor a residual clamp
 * uses), cell_count floats, or NULL without a control. Invariant per cell:
 * 0 <= floor <= control <= majorant, and floor < majorant. Same lifetime as
 * pnt_grid_controls. */
PNT_API const float *pnt_grid_floors(const pnt_grid *grid);

/* max(majorant - control, control - floor) of one cell: the bound on
 * |mu - control| for the density clamped into [floor, majorant], i.e. the
 * tentative-point rate of residual ratio tracking. Without a control it is
 * the majorant (control 0, floor 0); 0 for NULL or a cell out of range. */
PNT_API float pnt_grid_residual_majorant(const pnt_grid *grid, uint32_t cell);

#ifdef __cplusplus
}
#endif

#endif /* PNT_GRID_H */
