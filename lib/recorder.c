/* SPDX-License-Identifier: Apache-2.0 */
/* Recorders: the clamp query and the sparse per-thread max-density map. */
#include <float.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "pnt_internal.h"

/* ---- Sparse max map ----------------------------------------------------- */

static uint32_t hash_cell(uint32_t cell, uint32_t mask) {
  return (cell * 0x9E3779B1u) & mask; /* Fibonacci hashing: spreads runs */
}

static void map_insert_unchecked(pnt_excess_slot *slots, uint32_t mask,
                                 uint32_t cell, float density) {
  uint32_t i = hash_cell(cell, mask);
  while (slots[i].density != 0.0f) i = (i + 1) & mask;
  slots[i].cell = cell;
  slots[i].density = density;
}

static int map_grow(pnt_excess_map *map, uint32_t capacity) {
  pnt_excess_slot *slots = (pnt_excess_slot *)calloc(capacity, sizeof *slots);
  if (!slots) return 0;
  for (uint32_t i = 0; i < map->capacity; ++i)
    if (map->slots[i].density != 0.0f)
      map_insert_unchecked(slots, capacity - 1, map->slots[i].cell,
                           map->slots[i].density);
  free(map->slots);
  map->slots = slots;
  map->capacity = capacity;
  return 1;
}

int pnt_excess_map_reserve(pnt_excess_map *map, uint32_t n) {
  uint64_t want = 16;
  while (want < 2ull * n) want *= 2;
  if (want > (1ull << 31)) return 0;
  if (want <= map->capacity) return 1;
  return map_grow(map, (uint32_t)want);
}

int pnt_excess_map_update(pnt_excess_map *map, uint32_t cell, float density) {
  if (map->capacity) {
    const uint32_t mask = map->capacity - 1;
    for (uint32_t i = hash_cell(cell, mask);; i = (i + 1) & mask) {
      pnt_excess_slot *slot = &map->slots[i];
      if (slot->density == 0.0f) break;
      if (slot->cell == cell) {
        if (density > slot->density) slot->density = density;
        return 1;
      }
    }
  }
  /* New cell: keep the load at most 1/2 so probes stay short. */
  if (2ull * (map->size + 1) > map->capacity &&
      !pnt_excess_map_reserve(map, map->size + 1))
    return 0;
  map_insert_unchecked(map->slots, map->capacity - 1, cell, density);
  map->size++;
  return 1;
}

float pnt_excess_map_find(const pnt_excess_map *map, uint32_t cell) {
  if (!map->capacity) return 0.0f;
  const uint32_t mask = map->capacity - 1;
  for (uint32_t i = hash_cell(cell, mask);; i = (i + 1) & mask) {
    const pnt_excess_slot *slot = &map->slots[i];
    if (slot->density == 0.0f) return 0.0f;
    if (slot->cell == cell) return slot->density;
  }
}

void pnt_excess_map_clear(pnt_excess_map *map) {
  /* A map that grew for one unusual pass gives its memory back. */
  if (map->capacity > 4096 && map->size < map->capacity / 16) {
    free(map->slots);
    map->slots = NULL;
    map->capacity = 0;
  } else if (map->capacity) {
    memset(map->slots, 0, (size_t)map->capacity * sizeof *map->slots);
  }
  map->size = 0;
}

void pnt_excess_map_free(pnt_excess_map *map) {
  free(map->slots);
  memset(map, 0, sizeof *map);
}

/* ---- Recorder ----------------------------------------------------------- */

pnt_status pnt_recorder_create(const pnt_grid *grid, pnt_recorder **out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "output pointer is NULL");
  *out = NULL;
  if (!grid) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "grid is NULL");
  pnt_recorder *rec = (pnt_recorder *)calloc(1, sizeof *rec);
  if (!rec) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate recorder");
  rec->grid = grid;
  rec->majorants = grid->majorants;
  rec->cell_count = grid->cell_count;
  if (!pnt_recorder_control_init(rec)) {
    free(rec);
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate the recorder's control pages");
  }
  /* Counted so that pnt_grid_enable_control can refuse a bound grid; the
   * grid is otherwise only read. */
  atomic_fetch_add(&((pnt_grid *)grid)->recorder_count, 1u);
  *out = rec;
  return PNT_OK;
}

static void free_pages(pnt_recorder *rec) {
  for (uint32_t p = 0; p < rec->obs_page_count; ++p) free(rec->obs_pages[p]);
  free(rec->obs_pages);
  rec->obs_pages = NULL;
  rec->obs_page_count = 0;
}

void pnt_recorder_destroy(pnt_recorder *recorder) {
  if (!recorder) return;
  pnt_excess_map_free(&recorder->map);
  free_pages(recorder);
  pnt_recorder_control_free(recorder);
  atomic_fetch_sub(&((pnt_grid *)recorder->grid)->recorder_count, 1u);
  free(recorder);
}

/* ---- Observations (learning grids) -------------------------------------- */

void pnt_recorder_observe_slow(pnt_recorder *rec, uint32_t cell, float density) {
  if (!(density >= 0.0f && density < INFINITY)) return; /* invalid: not an observation */
  if (!rec->obs_pages) {
    const uint32_t pages = (rec->cell_count + PNT_OBS_PAGE_CELLS - 1) >> PNT_OBS_PAGE_SHIFT;
    rec->obs_pages = (pnt_observation **)calloc(pages, sizeof *rec->obs_pages);
    if (!rec->obs_pages) {
      rec->counts.dropped++; /* the cell stays unobserved: the safe side */
      return;
    }
    rec->obs_page_count = pages;
  }
  pnt_observation **slot = &rec->obs_pages[cell >> PNT_OBS_PAGE_SHIFT];
  if (!*slot) {
    *slot = (pnt_observation *)calloc(PNT_OBS_PAGE_CELLS, sizeof **slot);
    if (!*slot) {
      rec->counts.dropped++;
      return;
    }
  }
  pnt_observation *o = &(*slot)[cell & (PNT_OBS_PAGE_CELLS - 1)];
  o->n += o->n != UINT32_MAX;
  if (density > o->max) o->max = density;
}

/* Hot-path guard of the clamps: one load of the grid's flags (learning
 * observations, control statistics); nothing more on a plain grid. */
static void observe_slow(pnt_recorder *rec, uint32_t cell, float density, uint32_t f) {
  if (f & PNT_LEARN_OBSERVE) pnt_recorder_observe_slow(rec, cell, density);
  if (f & PNT_HOT_CONTROL) pnt_recorder_control_note(rec, cell, density);
}

/* Out of line, so that the plain grid's clamp stays as small as before. */
static inline void observe(pnt_recorder *rec, uint32_t cell, float density) {
  const uint32_t f = rec->grid->hot_flags;
  if (f) observe_slow(rec, cell, density, f);
}

void pnt_recorder_observe(pnt_recorder *recorder, uint32_t cell, float density) {
  if (!recorder) return;
  if (cell >= recorder->cell_count) {
    recorder->counts.invalid++;
    return;
  }
  if (recorder->grid->learn.flags & PNT_LEARN_OBSERVE)
    pnt_recorder_observe_slow(recorder, cell, density);
}

static void clear_pages(pnt_recorder *rec) {
  for (uint32_t p = 0; p < rec->obs_page_count; ++p)
    if (rec->obs_pages[p])
      memset(rec->obs_pages[p], 0, PNT_OBS_PAGE_CELLS * sizeof(pnt_observation));
}

static void record_exceeded(pnt_recorder *rec, uint32_t cell, float density) {
  if (!pnt_excess_map_update(&rec->map, cell, density)) rec->counts.dropped++;
}

/* Everything but the common case: invalid values, bad cells, excess. */
static float clamp_slow(pnt_recorder *rec, uint32_t cell, float density) {
  if (cell >= rec->cell_count || isnan(density) || density < 0.0f) {
    rec->counts.invalid++;
    return 0.0f;
  }
  const float majorant = rec->majorants[cell];
  if (isinf(density)) {
    rec->counts.invalid++;
    return majorant;
  }
  rec->counts.clamps++;
  record_exceeded(rec, cell, density);
  return majorant;
}

float pnt_clamp(pnt_recorder *recorder, uint32_t cell, float density) {
  if (!recorder) return 0.0f;
  recorder->counts.evaluations++;
  /* Hot path: a valid cell whose majorant bounds a valid density. NaN fails
   * both comparisons and takes the slow path. */
  if (cell < recorder->cell_count) {
    observe(recorder, cell, density);
    const float majorant = recorder->majorants[cell];
    if (density <= majorant && density >= 0.0f) return density;
  }
  return clamp_slow(recorder, cell, density);
}

float pnt_clamp_residual(pnt_recorder *recorder, uint32_t cell, float density) {
  if (!recorder) return 0.0f;
  if (!recorder->floors) return pnt_clamp(recorder, cell, density);
  recorder->counts.evaluations++;
  if (cell < recorder->cell_count) {
    observe(recorder, cell, density); /* an undershoot lowers the floor from here */
    const float majorant = recorder->majorants[cell], floor = recorder->floors[cell];
    if (density <= majorant && density >= floor) return density;
    if (density < floor && density >= 0.0f) return floor;
  }
  return clamp_slow(recorder, cell, density);
}

void pnt_clamp_n(pnt_recorder *recorder, const uint32_t *cells, float *densities,
                 size_t n) {
  if (!recorder || !cells || !densities) return;
  for (size_t i = 0; i < n; ++i)
    densities[i] = pnt_clamp(recorder, cells[i], densities[i]);
}

void pnt_recorder_record(pnt_recorder *recorder, uint32_t cell, float density) {
  if (!recorder) return;
  if (cell >= recorder->cell_count || !isfinite(density) || density < 0.0f) {
    recorder->counts.invalid++;
    return;
  }
  if (density > recorder->majorants[cell]) record_exceeded(recorder, cell, density);
}

void pnt_recorder_add_counts(pnt_recorder *recorder, uint64_t evaluations,
                             uint64_t clamps) {
  if (!recorder) return;
  recorder->counts.evaluations += evaluations;
  recorder->counts.clamps += clamps;
}

void pnt_recorder_add_path(pnt_recorder *recorder, double length,
                           double initial_length) {
  if (!recorder) return;
  if (!(length >= 0.0 && length <= DBL_MAX) ||
      !(initial_length >= 0.0 && initial_length <= DBL_MAX)) {
    recorder->counts.invalid++;
    return;
  }
  recorder->counts.path_length += length;
  recorder->counts.initial_path_length +=
      initial_length < length ? initial_length : length;
}

void pnt_recorder_counts_init(pnt_recorder_counts *counts) {
  if (counts) memset(counts, 0, sizeof *counts);
}

void pnt_recorder_get_counts(const pnt_recorder *recorder,
                             pnt_recorder_counts *counts) {
  if (!counts) return;
  if (!recorder) { /* every field defined, even for a NULL recorder */
    pnt_recorder_counts_init(counts);
    return;
  }
  *counts = recorder->counts;
}

uint32_t pnt_recorder_exceeded_cells(const pnt_recorder *recorder) {
  return recorder ? recorder->map.size : 0;
}

float pnt_recorder_max_density(const pnt_recorder *recorder, uint32_t cell) {
  return recorder ? pnt_excess_map_find(&recorder->map, cell) : 0.0f;
}

pnt_status pnt_recorder_export_dense(const pnt_recorder *recorder, float *max_density,
                                     uint64_t n_cells) {
  if (!recorder || !max_density)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to export_dense");
  if (n_cells != recorder->cell_count)
    return pnt_fail(PNT_ERROR_MISMATCH, "dense array has %llu cells, grid has %u",
                    (unsigned long long)n_cells, recorder->cell_count);
  const pnt_excess_map *map = &recorder->map;
  for (uint32_t i = 0; i < map->capacity; ++i) {
    const pnt_excess_slot *slot = &map->slots[i];
    if (slot->density != 0.0f && slot->density > max_density[slot->cell])
      max_density[slot->cell] = slot->density;
  }
  return PNT_OK;
}

pnt_status pnt_recorder_export_observations(const pnt_recorder *recorder, float *seen_max,
                                           uint64_t *seen_count, uint64_t n_cells) {
  if (!recorder || !seen_max || !seen_count)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to export_observations");
  if (n_cells != recorder->cell_count)
    return pnt_fail(PNT_ERROR_MISMATCH, "dense arrays have %llu cells, grid has %u",
                    (unsigned long long)n_cells, recorder->cell_count);
  for (uint32_t p = 0; recorder->obs_pages && p < recorder->obs_page_count; ++p) {
    const pnt_observation *page = recorder->obs_pages[p];
    if (!page) continue;
    const uint32_t base = p << PNT_OBS_PAGE_SHIFT;
    const uint32_t n = recorder->cell_count - base < PNT_OBS_PAGE_CELLS
                           ? recorder->cell_count - base : PNT_OBS_PAGE_CELLS;
    for (uint32_t i = 0; i < n; ++i) {
      if (!page[i].n) continue;
      if (page[i].max > seen_max[base + i]) seen_max[base + i] = page[i].max;
      seen_count[base + i] += page[i].n;
    }
  }
  return PNT_OK;
}

void pnt_recorder_reset(pnt_recorder *recorder) {
  if (!recorder) return;
  pnt_excess_map_clear(&recorder->map);
  clear_pages(recorder);
  pnt_recorder_control_clear(recorder);
  memset(&recorder->counts, 0, sizeof recorder->counts);
}

const pnt_grid *pnt_recorder_grid(const pnt_recorder *recorder) {
  return recorder ? recorder->grid : NULL;
}
