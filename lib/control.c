/* SPDX-License-Identifier: Apache-2.0 */
/* control.c — the learned control of pnt_grid.h ("Learned control"): the
 * per-cell evidence (lowest density, count, sum), the rule that turns it
 * into a floor and a control, the recorders' control pages and their merge,
 * and the control part of the learning state. */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "pnt_internal.h"

/* The sums' fixed point: a clamped density d in a cell of majorant m adds
 * d / m * 2^32 (at most 2^32, so 2^32 - 1 evaluations cannot overflow;
 * pnt_recorder_control_note). */
#define FIXED_INV (1.0 / 4294967296.0)

static uint32_t page_count(uint32_t cells) {
  return (cells + PNT_CTL_PAGE_CELLS - 1) >> PNT_CTL_PAGE_SHIFT;
}

/* Cells of page p (the last page may be short). */
static uint32_t page_cells(uint32_t cells, uint32_t p) {
  const uint32_t base = p << PNT_CTL_PAGE_SHIFT;
  return cells - base < PNT_CTL_PAGE_CELLS ? cells - base : PNT_CTL_PAGE_CELLS;
}

void pnt_grid_update_hot_flags(pnt_grid *grid) {
  grid->hot_flags = (grid->learn.flags & PNT_LEARN_OBSERVE) |
                    (grid->ctl_control ? PNT_HOT_CONTROL : 0u);
}

void pnt_grid_free_control(pnt_grid *grid) {
  free(grid->ctl_lowest);
  free(grid->ctl_count);
  free(grid->ctl_sum);
  free(grid->ctl_floor);
  free(grid->ctl_control);
  grid->ctl_lowest = NULL;
  grid->ctl_count = NULL;
  grid->ctl_sum = NULL;
  grid->ctl_floor = NULL;
  grid->ctl_control = NULL;
  pnt_grid_update_hot_flags(grid);
}

pnt_status pnt_grid_enable_control(pnt_grid *grid) {
  if (!grid) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "grid is NULL");
  if (grid->ctl_control) return PNT_OK;
  /* A grid with passes behind it (a checkpoint's deserialized grid, a
   * loaded file) may get one too: without evidence its control and floor
   * are 0 (ratio tracking) until passes record some or
   * pnt_grid_load_learning_state restores a checkpoint's. */
  const uint32_t bound = atomic_load(&grid->recorder_count);
  if (bound)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "enable_control: %u recorders are bound to the grid (enable the "
                    "control before creating recorders)",
                    bound);
  const size_t cells = grid->cell_count;
  float *lowest = (float *)malloc(cells * sizeof(float));
  uint64_t *count = (uint64_t *)calloc(cells, sizeof(uint64_t));
  double *sum = (double *)calloc(cells, sizeof(double));
  float *floors = (float *)calloc(cells, sizeof(float));
  float *control = (float *)calloc(cells, sizeof(float));
  if (!lowest || !count || !sum || !floors || !control) {
    free(lowest);
    free(count);
    free(sum);
    free(floors);
    free(control);
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate the control of %u cells",
                    grid->cell_count);
  }
  for (size_t c = 0; c < cells; ++c) lowest[c] = INFINITY;
  grid->ctl_lowest = lowest;
  grid->ctl_count = count;
  grid->ctl_sum = sum;
  grid->ctl_floor = floors;
  grid->ctl_control = control;
  pnt_grid_update_hot_flags(grid);
  return PNT_OK;
}

int pnt_grid_has_control(const pnt_grid *grid) {
  return grid && grid->ctl_control ? 1 : 0;
}

const float *pnt_grid_controls(const pnt_grid *grid) {
  return grid ? grid->ctl_control : NULL;
}

const float *pnt_grid_floors(const pnt_grid *grid) {
  return grid ? grid->ctl_floor : NULL;
}

float pnt_grid_residual_majorant(const pnt_grid *grid, uint32_t cell) {
  if (!grid || cell >= grid->cell_count) return 0.0f;
  const float m = grid->majorants[cell];
  if (!grid->ctl_control) return m;
  const float c = grid->ctl_control[cell], f = grid->ctl_floor[cell];
  return fmaxf(m - c, c - f);
}

/* The raise's deltas downwards: lower(x) = max(0, x - da - dr x). */
static float lowered(const pnt_grid_desc *desc, float x) {
  const double v = (double)x - desc->delta_absolute - (double)desc->delta_relative * x;
  return v > 0.0 ? (float)v : 0.0f;
}

static void update_range(pnt_grid *grid, uint32_t first, uint32_t end) {
  for (uint32_t c = first; c < end; ++c) {
    const float m = grid->majorants[c];
    if (!grid->ctl_count[c] && !(grid->ctl_lowest[c] < INFINITY)) {
      grid->ctl_floor[c] = 0.0f; /* never evaluated: plain ratio tracking */
      grid->ctl_control[c] = 0.0f;
      continue;
    }
    float f = lowered(&grid->desc, grid->ctl_lowest[c]);
    const float fm = lowered(&grid->desc, m);
    if (fm < f) f = fm;
    /* lower(m) rounds to m for a huge m and tiny deltas: keep floor < m so
     * the cell's residual majorant stays > 0 and undershoots can be seen. */
    if (!(f < m)) f = nextafterf(m, 0.0f);
    double mean = grid->ctl_count[c] ? grid->ctl_sum[c] / (double)grid->ctl_count[c] : 0.0;
    if (mean < f) mean = f;
    if (mean > m) mean = m;
    grid->ctl_floor[c] = f;
    grid->ctl_control[c] = (float)mean;
    if (grid->ctl_control[c] < f) grid->ctl_control[c] = f; /* rounding of the cast */
  }
}

void pnt_grid_update_control(pnt_grid *grid) {
  if (!grid->ctl_control) return;
  update_range(grid, 0, grid->cell_count);
}

void pnt_grid_update_control_learned(pnt_grid *grid) {
  /* learning or priors: their steps move majorants anywhere */
  if (grid->ctl_control && grid->cell_flags) pnt_grid_update_control(grid);
}

void pnt_grid_control_raised(pnt_grid *grid, uint32_t cell) {
  if (grid->ctl_control) update_range(grid, cell, cell + 1);
}

/* ---- Recorder pages ----------------------------------------------------- */

int pnt_recorder_control_init(pnt_recorder *rec) {
  if (!rec->grid->ctl_control) return 1;
  const uint32_t pages = page_count(rec->cell_count);
  rec->ctl_pages = (pnt_control_obs **)calloc(pages, sizeof *rec->ctl_pages);
  rec->ctl_lost = (uint8_t *)calloc(pages, 1);
  if (!rec->ctl_pages || !rec->ctl_lost) {
    free(rec->ctl_pages);
    free(rec->ctl_lost);
    rec->ctl_pages = NULL;
    rec->ctl_lost = NULL;
    return 0;
  }
  rec->floors = rec->grid->ctl_floor;
  return 1;
}

pnt_control_obs *pnt_recorder_control_page(pnt_recorder *rec, uint32_t p) {
  pnt_control_obs *page = (pnt_control_obs *)calloc(PNT_CTL_PAGE_CELLS, sizeof *page);
  if (!page) {
    rec->counts.dropped++;
    rec->ctl_lost[p] = 1; /* the merge sets these floors to 0: the safe side */
    return NULL;
  }
  rec->ctl_pages[p] = page;
  return page;
}

void pnt_recorder_control_slow(pnt_recorder *rec, uint32_t cell, float density) {
  if (rec->ctl_pages) pnt_recorder_control_note(rec, cell, density);
}

void pnt_recorder_record_control(pnt_recorder *recorder, uint32_t cell, float density) {
  if (!recorder) return;
  if (cell >= recorder->cell_count) {
    recorder->counts.invalid++;
    return;
  }
  pnt_recorder_control_slow(recorder, cell, density);
}

void pnt_recorder_control_clear(pnt_recorder *rec) {
  if (!rec->ctl_pages) return;
  const uint32_t pages = page_count(rec->cell_count);
  if (!rec->ctl_merged) /* the merge cleared every counted cell already */
    for (uint32_t p = 0; p < pages; ++p)
      if (rec->ctl_pages[p])
        memset(rec->ctl_pages[p], 0, PNT_CTL_PAGE_CELLS * sizeof(pnt_control_obs));
  rec->ctl_merged = 0;
  memset(rec->ctl_lost, 0, pages);
}

void pnt_recorder_control_free(pnt_recorder *rec) {
  if (rec->ctl_pages) {
    const uint32_t pages = page_count(rec->cell_count);
    for (uint32_t p = 0; p < pages; ++p) free(rec->ctl_pages[p]);
  }
  free(rec->ctl_pages);
  free(rec->ctl_lost);
  rec->ctl_pages = NULL;
  rec->ctl_lost = NULL;
}

pnt_status pnt_recorder_export_control(const pnt_recorder *recorder, float *seen_min,
                                       double *seen_sum, uint64_t *seen_count,
                                       uint64_t n_cells) {
  if (!recorder || !seen_min || !seen_sum || !seen_count)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to export_control");
  if (n_cells != recorder->cell_count)
    return pnt_fail(PNT_ERROR_MISMATCH, "dense arrays have %llu cells, grid has %u",
                    (unsigned long long)n_cells, recorder->cell_count);
  if (!recorder->ctl_pages) return PNT_OK;
  const uint32_t pages = page_count(recorder->cell_count);
  for (uint32_t p = 0; p < pages; ++p) {
    const uint32_t base = p << PNT_CTL_PAGE_SHIFT, n = page_cells(recorder->cell_count, p);
    if (recorder->ctl_lost[p])
      for (uint32_t i = 0; i < n; ++i) seen_min[base + i] = 0.0f;
    const pnt_control_obs *page = recorder->ctl_pages[p];
    if (!page) continue;
    for (uint32_t i = 0; i < n; ++i) {
      const pnt_control_obs *o = &page[i];
      if (!o->n) continue;
      const uint32_t c = base + i;
      if (o->min < seen_min[c]) seen_min[c] = o->min;
      seen_sum[c] += (double)o->q * FIXED_INV * recorder->majorants[c];
      seen_count[c] += o->n;
    }
  }
  return PNT_OK;
}

/* ---- Merge into the grid ------------------------------------------------ */

/* Folds one cell's pass statistics (count > 0) into the grid's evidence. */
static void fold_cell(pnt_grid *grid, uint32_t c, float lo, uint64_t count, uint64_t q) {
  if (lo < grid->ctl_lowest[c]) grid->ctl_lowest[c] = lo;
  grid->ctl_count[c] += count;
  grid->ctl_sum[c] += (double)q * FIXED_INV * grid->majorants[c];
  update_range(grid, c, c + 1); /* again in pnt_grid_control_raised if raised */
}

void pnt_grid_merge_control(pnt_grid *grid, pnt_recorder *const *recs, size_t n) {
  if (!grid->ctl_control || !n) return;
  const uint32_t pages = page_count(grid->cell_count);
  for (uint32_t p = 0; p < pages; ++p) {
    const uint32_t base = p << PNT_CTL_PAGE_SHIFT, cells = page_cells(grid->cell_count, p);
    size_t any = 0, last = 0;
    int lost = 0;
    for (size_t r = 0; r < n; ++r) {
      if (recs[r]->ctl_pages[p]) any++, last = r;
      lost |= recs[r]->ctl_lost[p];
    }
    if (lost) {
      for (uint32_t i = 0; i < cells; ++i) grid->ctl_lowest[base + i] = 0.0f;
      update_range(grid, base, base + cells);
    }
    if (any == 1) { /* the common case: one recorder has the page; cleared here */
      pnt_control_obs *page = recs[last]->ctl_pages[p];
      for (uint32_t i = 0; i < cells; ++i) {
        if (!page[i].n) continue;
        fold_cell(grid, base + i, page[i].min, page[i].n, page[i].q);
        page[i].n = 0;
        page[i].q = 0;
      }
      continue;
    }
    if (!any) continue;
    for (uint32_t i = 0; i < cells; ++i) {
      /* Integer sums over recorders first: exact, so the split does not
       * matter; one double addition per cell and pass. */
      uint64_t q = 0, count = 0;
      float lo = INFINITY;
      for (size_t r = 0; r < n; ++r) {
        pnt_control_obs *page = recs[r]->ctl_pages[p];
        if (!page || !page[i].n) continue;
        const uint64_t nq = q + page[i].q;
        q = nq < q ? UINT64_MAX : nq; /* > 2^32 evaluations of a cell in a pass */
        count += page[i].n;
        if (page[i].min < lo) lo = page[i].min;
        page[i].n = 0; /* cleared here: the reset skips merged pages */
        page[i].q = 0;
      }
      if (count) fold_cell(grid, base + i, lo, count, q);
    }
  }
  for (size_t r = 0; r < n; ++r) recs[r]->ctl_merged = 1;
}

void pnt_grid_merge_dense_control(pnt_grid *grid, const float *seen_min,
                                  const double *seen_sum, const uint64_t *seen_count) {
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    if (seen_min[c] < grid->ctl_lowest[c]) grid->ctl_lowest[c] = seen_min[c];
    if (!seen_count[c]) continue;
    grid->ctl_count[c] += seen_count[c];
    grid->ctl_sum[c] += seen_sum[c];
  }
}

/* ---- Learning state: the control part ----------------------------------- */

uint64_t pnt_control_state_size(const pnt_grid *grid) {
  if (!grid->ctl_control) return 0;
  return (uint64_t)grid->cell_count * (sizeof(float) + sizeof(uint64_t) + sizeof(double));
}

void pnt_control_state_write(const pnt_grid *grid, unsigned char *out) {
  const size_t cells = grid->cell_count;
  memcpy(out, grid->ctl_lowest, cells * sizeof(float));
  memcpy(out + cells * 4, grid->ctl_count, cells * sizeof(uint64_t));
  memcpy(out + cells * 12, grid->ctl_sum, cells * sizeof(double));
}

pnt_status pnt_control_state_check(const pnt_grid *grid, const unsigned char *in) {
  const size_t cells = grid->cell_count;
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    float lo;
    double sum;
    memcpy(&lo, in + 4 * (size_t)c, 4);
    memcpy(&sum, in + cells * 12 + 8 * (size_t)c, 8);
    if (!(lo >= 0.0f) || !isfinite(sum) || sum < 0.0)
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "learning state: bad control entry for cell %u",
                      c);
  }
  return PNT_OK;
}

void pnt_control_state_read(pnt_grid *grid, const unsigned char *in) {
  const size_t cells = grid->cell_count;
  memcpy(grid->ctl_lowest, in, cells * sizeof(float));
  memcpy(grid->ctl_count, in + cells * 4, cells * sizeof(uint64_t));
  memcpy(grid->ctl_sum, in + cells * 12, cells * sizeof(double));
  pnt_grid_update_control(grid);
}
