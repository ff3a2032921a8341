/* SPDX-License-Identifier: Apache-2.0 */
/* Private to libpnt: the layouts behind the opaque handles. */
#ifndef PNT_INTERNAL_H
#define PNT_INTERNAL_H

#include "pnt/pnt.h"

#include <math.h>
#include <stdio.h>

struct pnt_grid {
  pnt_grid_desc desc;
  uint32_t cell_count;
  uint64_t pass_count;
  float cell_size[3];     /* world size of one cell per axis          */
  float inv_cell_size[3]; /* cells per world unit per axis            */
  float *majorants;       /* cell_count values, x fastest             */
  /* Learning state (learn.c; pnt_grid.h "Learning"). cell_flags exists while
   * learning is on or a prior is set; seen_* and pyramid while learning is
   * on; prior while a prior is set. All NULL for a paper-rule grid. */
  pnt_learn_desc learn;   /* learn.flags 0: the paper's rule          */
  uint8_t *cell_flags;    /* PNT_CELL_* bits per cell                 */
  float *seen_max;        /* largest valid density evaluated, all passes */
  uint32_t *seen_count;   /* evaluations in the cell (saturating)     */
  float *prior;           /* NULL or cell_count floors (0: none)      */
  float *pyramid;         /* scratch: the block maxima above the grid */
  uint64_t pyramid_size;  /* floats in pyramid                        */
  /* Learned control (control.c; pnt_grid.h "Learned control"), all NULL
   * without one. Evidence over all passes, and the rule's result. */
  float *ctl_lowest;      /* smallest valid density evaluated (+Inf: none) */
  uint64_t *ctl_count;    /* evaluations in the control statistics    */
  double *ctl_sum;        /* their densities, clamped to the pass's majorant */
  float *ctl_floor;       /* the learned lower bound                  */
  float *ctl_control;     /* the control density                      */
  /* What pnt_clamp must note besides clamping: PNT_LEARN_OBSERVE from
   * learn.flags, PNT_HOT_CONTROL with a control. One load on the hot path. */
  uint32_t hot_flags;
  _Atomic uint32_t recorder_count; /* live recorders bound to the grid */
};
#define PNT_HOT_CONTROL 0x80000000u

/* One cell's observations in one recorder's pass (a page of them). */
typedef struct pnt_observation {
  float max;  /* largest valid density, 0 if none */
  uint32_t n; /* valid evaluations (saturating)   */
} pnt_observation;
#define PNT_OBS_PAGE_SHIFT 12u
#define PNT_OBS_PAGE_CELLS (1u << PNT_OBS_PAGE_SHIFT)

/* Sparse max-density map: open addressing, linear probing, power-of-two
 * capacity. A slot is empty when its density is 0 (records are > 0). */
typedef struct pnt_excess_slot {
  uint32_t cell;
  float density;
} pnt_excess_slot;

typedef struct pnt_excess_map {
  pnt_excess_slot *slots;
  uint32_t capacity; /* 0 or a power of two */
  uint32_t size;
} pnt_excess_map;

struct pnt_recorder {
  const pnt_grid *grid;
  const float *majorants; /* grid->majorants, cached for the hot path */
  uint32_t cell_count;
  pnt_recorder_counts counts;
  pnt_excess_map map;
  /* Observations of a learning grid (PNT_LEARN_OBSERVE): lazily allocated
   * pages of PNT_OBS_PAGE_CELLS cells, so memory follows the cells this
   * recorder evaluated, not the grid size. */
  pnt_observation **obs_pages;
  uint32_t obs_page_count;
  /* Control statistics of a grid with a control: pages allocated on first
   * use; the page table and ctl_lost exist from creation. */
  const float *floors;    /* grid->ctl_floor, NULL without a control  */
  struct pnt_control_obs **ctl_pages;
  uint8_t *ctl_lost;      /* per page: a record was dropped (floor -> 0) */
  int ctl_merged;         /* the boundary's merge has cleared the pages  */
};

/* pnt_fail: the one internal name for pnt_set_error (internal/pnt_fail.h). */
#include "internal/pnt_fail.h"
/* Control pages are smaller than observation pages (16 bytes a cell): a
 * sparse pass allocates, merges and clears less. */
#define PNT_CTL_PAGE_SHIFT 10u
#define PNT_CTL_PAGE_CELLS (1u << PNT_CTL_PAGE_SHIFT)

/* One cell's control statistics in one recorder's pass. The sum is fixed
 * point in units of majorant / 2^32, so recorders add up exactly (the merge
 * is independent of how evaluations were split). */
typedef struct pnt_control_obs {
  float min;  /* smallest valid density (meaningful when n > 0) */
  uint32_t n; /* valid evaluations (saturating)                 */
  uint64_t q; /* sum of min(density, majorant) / majorant * 2^32 */
} pnt_control_obs;


/* Excess map operations shared by recorders and the merge. */
/* Keeps max(density) for cell; returns 0 when it could not grow. */
int pnt_excess_map_update(pnt_excess_map *map, uint32_t cell, float density);
float pnt_excess_map_find(const pnt_excess_map *map, uint32_t cell);
void pnt_excess_map_clear(pnt_excess_map *map);
void pnt_excess_map_free(pnt_excess_map *map);
/* Makes room for at least n entries at load <= 1/2; 0 on failure. */
int pnt_excess_map_reserve(pnt_excess_map *map, uint32_t n);

/* The update policy: the raised majorant for a largest seen density d. */
float pnt_raised_majorant(const pnt_grid_desc *desc, float d);

/* File safety (file_guard.c; the policies are in pnt_io.h). */
/* Opens a regular file for reading without blocking on a FIFO or device. */
pnt_status pnt_open_regular(const char *path, FILE **out, uint64_t *size);
/* The file a save replaces: path itself, or a symlink's final target
 * (malloc'ed into *out). IO error for anything but a regular file. */
pnt_status pnt_resolve_save_target(const char *path, char **out);
/* Takes the writer's exclusive lock on a temporary file; 0 if unsupported. */
int pnt_lock_temp(int fd);
/* The template pnt_create_temp fills for a save of `target`
 * ("<target>.tmp.XXXXXX", the name cut to fit NAME_MAX); malloc'ed, NULL
 * when out of memory. */
char *pnt_temp_template(const char *target);
/* Creates the temporary named by `tmpl` (its last six characters replaced,
 * O_EXCL) with the mode of the regular file `target` when there is one, else
 * 0666 less the umask. Returns the descriptor, or -1 with errno set. */
int pnt_create_temp(char *tmpl, const char *target);
/* Removes the temporaries of earlier, killed saves of `target`. */
void pnt_remove_stale_temps(const char *target);

/* True for a usable descriptor; sets the message otherwise. */
pnt_status pnt_validate_desc(const pnt_grid_desc *desc);
/* Allocates a grid for a valid descriptor with every cell at value. */
pnt_status pnt_grid_alloc(const pnt_grid_desc *desc, pnt_grid **out);

/* Learning (learn.c). */
/* Frees the learning arrays of a grid (not the grid). */
void pnt_grid_free_learning(pnt_grid *grid);
/* Records one valid evaluation in the recorder's observation pages. */
void pnt_recorder_observe_slow(pnt_recorder *recorder, uint32_t cell, float density);
/* Folds a recorder's observation pages into the grid and clears them. */
void pnt_grid_merge_observations(pnt_grid *grid, pnt_recorder *recorder);
/* One dense-array observation (end_pass_dense): d > 0 was evaluated. */
/* Dense observations (pnt_recorder_export_observations' arrays, e.g. reduced
 * over processes) into the grid, as pnt_grid_merge_observations does. */
void pnt_grid_merge_dense_observations(pnt_grid *grid, const float *seen_max,
                                       const uint64_t *seen_count);
void pnt_grid_note_observed(pnt_grid *grid, uint32_t cell, float density);
/* A cell raised on its own evidence (pass.c apply_cell). */
void pnt_grid_note_raised(pnt_grid *grid, uint32_t cell, float density);
/* The pass-boundary learning step after the raises: tightening, priors,
 * coarse-to-fine inference (no allocation, cannot fail). */
void pnt_grid_learn(pnt_grid *grid);
/* After set_majorants / fill / load: the learning state restarts from the
 * values (observed iff != initial majorant, or exact prior). */
void pnt_grid_values_changed(pnt_grid *grid);

/* Learned control (control.c). */
/* Frees the control arrays of a grid. */
void pnt_grid_free_control(pnt_grid *grid);
/* learn.flags or the control changed: recompute hot_flags. */
void pnt_grid_update_hot_flags(pnt_grid *grid);
/* The rule of pnt_grid.h: floor and control from the evidence and the
 * current majorants (no allocation, cannot fail; no-op without control). */
void pnt_grid_update_control(pnt_grid *grid);
/* A recorder boundary reruns the rule only where something changed: for
 * each cell with new evidence in the merge, for a raised cell after its
 * raise, and everywhere after the learning steps when the grid learns or has
 * a prior (they move majorants anywhere). */
void pnt_grid_update_control_learned(pnt_grid *grid);
void pnt_grid_control_raised(pnt_grid *grid, uint32_t cell);
/* Recorder side: page table at creation; one valid evaluation; reset; free. */
int pnt_recorder_control_init(pnt_recorder *recorder);
void pnt_recorder_control_slow(pnt_recorder *recorder, uint32_t cell, float density);
/* Allocates control page p (NULL and the page marked lost on failure). */
pnt_control_obs *pnt_recorder_control_page(pnt_recorder *recorder, uint32_t p);

/* The clamps' inline body of pnt_recorder_control_slow (grid with a control,
 * cell in range): the smallest density, the count, the fixed-point sum. */
static inline void pnt_recorder_control_note(pnt_recorder *rec, uint32_t cell, float density) {
  if (!(density >= 0.0f && density < INFINITY)) return; /* invalid: not evidence */
  const uint32_t p = cell >> PNT_CTL_PAGE_SHIFT;
  pnt_control_obs *page = rec->ctl_pages[p];
  if (!page && !(page = pnt_recorder_control_page(rec, p))) return;
  pnt_control_obs *o = &page[cell & (PNT_CTL_PAGE_CELLS - 1)];
  if (!o->n || density < o->min) o->min = density;
  if (o->n == UINT32_MAX) return; /* saturated: only the minimum still counts */
  o->n++;
  const float m = rec->majorants[cell];
  const float d = density < m ? density : m;
  /* d / m * 2^32 <= 2^32: the signed conversion is exact and one instruction */
  o->q += (uint64_t)(int64_t)(d / m * 4294967296.0f);
}
void pnt_recorder_control_clear(pnt_recorder *recorder);
void pnt_recorder_control_free(pnt_recorder *recorder);
/* Folds the recorders' control pages into the grid's evidence (before the
 * raises: the sums are in units of the pass's majorants). */
void pnt_grid_merge_control(pnt_grid *grid, pnt_recorder *const *recorders, size_t n);
/* Dense control statistics (checked) into the evidence. */
void pnt_grid_merge_dense_control(pnt_grid *grid, const float *seen_min,
                                  const double *seen_sum, const uint64_t *seen_count);
/* The control part of the learning state (learn.c's save/load). */
uint64_t pnt_control_state_size(const pnt_grid *grid);
void pnt_control_state_write(const pnt_grid *grid, unsigned char *out);
pnt_status pnt_control_state_check(const pnt_grid *grid, const unsigned char *in);
void pnt_control_state_read(pnt_grid *grid, const unsigned char *in);

uint32_t pnt_crc32(uint32_t crc, const void *data, size_t size);

#endif
