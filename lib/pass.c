/* SPDX-License-Identifier: Apache-2.0 */
/* The pass boundary: merge recorders' maxima and raise exceeded cells. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "pnt_internal.h"

float pnt_raised_majorant(const pnt_grid_desc *desc, float d) {
  double raised = (double)d + desc->delta_absolute + (double)desc->delta_relative * d;
  if (!(raised < desc->max_majorant)) return desc->max_majorant;
  return (float)raised;
}

/* Applies one cell's largest seen density to the grid and the statistics. */
static void apply_cell(pnt_grid *grid, uint32_t cell, float density,
                       pnt_pass_stats *stats) {
  const float majorant = grid->majorants[cell];
  if (!(density > majorant)) return;
  const float excess = density - majorant;
  if (excess > stats->max_excess ||
      (excess == stats->max_excess && cell < stats->max_excess_cell)) {
    stats->max_excess = excess;
    stats->max_excess_cell = cell;
  }
  stats->cells_exceeded++;
  pnt_grid_note_raised(grid, cell, density);
  const float raised = pnt_raised_majorant(&grid->desc, density);
  if (raised > majorant) {
    grid->majorants[cell] = raised;
    stats->cells_raised++;
    pnt_grid_control_raised(grid, cell);
  }
}

static void begin_stats(const pnt_grid *grid, pnt_pass_stats *stats) {
  memset(stats, 0, sizeof *stats);
  stats->pass_index = grid->pass_count;
}

/* Device counts may carry anything: non-finite or negative lengths are
 * dropped (counted invalid) rather than poisoning the indicator. */
static void finish_indicator(pnt_pass_stats *stats) {
  if (!(stats->path_length >= 0.0 && stats->path_length <= DBL_MAX) ||
      !(stats->initial_path_length >= 0.0 && stats->initial_path_length <= DBL_MAX)) {
    stats->path_length = stats->initial_path_length = 0.0;
    stats->invalid++;
  }
  if (stats->initial_path_length > stats->path_length)
    stats->initial_path_length = stats->path_length;
  stats->initial_path_fraction =
      stats->path_length > 0.0 ? stats->initial_path_length / stats->path_length : 0.0;
}

static pnt_status check_recorders(const pnt_grid *grid, pnt_recorder *const *recorders,
                                  size_t n) {
  if (n > 0 && !recorders)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "recorder array is NULL");
  for (size_t i = 0; i < n; ++i) {
    if (!recorders[i])
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "recorder %zu is NULL", i);
    if (recorders[i]->grid != grid)
      return pnt_fail(PNT_ERROR_MISMATCH, "recorder %zu belongs to another grid", i);
    for (size_t j = 0; j < i; ++j)
      if (recorders[j] == recorders[i])
        return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                        "recorder %zu is given twice (also at %zu)", i, j);
  }
  return PNT_OK;
}

static void apply_map(pnt_grid *grid, const pnt_excess_map *map, pnt_pass_stats *stats) {
  for (uint32_t i = 0; i < map->capacity; ++i)
    if (map->slots[i].density != 0.0f)
      apply_cell(grid, map->slots[i].cell, map->slots[i].density, stats);
}

pnt_status pnt_grid_end_pass(pnt_grid *grid, pnt_recorder *const *recorders,
                             size_t n_recorders, pnt_pass_stats *stats) {
  if (!grid) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "grid is NULL");
  pnt_status status = check_recorders(grid, recorders, n_recorders);
  if (status != PNT_OK) return status;

  pnt_pass_stats local;
  pnt_pass_stats *s = stats ? stats : &local;
  begin_stats(grid, s);

  /* Max over recorders first (one map), then raise: the raise is applied to
   * the overall maximum, independent of how records were split. A single
   * recorder is applied directly, without a copy. */
  pnt_excess_map merged = {0};
  const pnt_excess_map *source = n_recorders == 1 ? &recorders[0]->map : &merged;
  if (n_recorders > 1) {
    uint64_t total = 0;
    for (size_t i = 0; i < n_recorders; ++i) total += recorders[i]->map.size;
    if (total > grid->cell_count) total = grid->cell_count;
    if (!pnt_excess_map_reserve(&merged, (uint32_t)total))
      return pnt_fail(PNT_ERROR_OUT_OF_MEMORY,
                      "cannot allocate the merge of %llu exceeded cells",
                      (unsigned long long)total);
    for (size_t i = 0; i < n_recorders; ++i) {
      const pnt_excess_map *m = &recorders[i]->map;
      for (uint32_t k = 0; k < m->capacity; ++k)
        if (m->slots[k].density != 0.0f)
          (void)pnt_excess_map_update(&merged, m->slots[k].cell, m->slots[k].density);
    }
  }
  for (size_t i = 0; i < n_recorders; ++i) {
    const pnt_recorder_counts *c = &recorders[i]->counts;
    s->evaluations += c->evaluations;
    s->clamps += c->clamps;
    s->invalid += c->invalid;
    s->dropped += c->dropped;
    s->path_length += c->path_length;
    s->initial_path_length += c->initial_path_length;
  }
  finish_indicator(s);
  for (size_t i = 0; i < n_recorders; ++i) pnt_grid_merge_observations(grid, recorders[i]);
  pnt_grid_merge_control(grid, recorders, n_recorders); /* before the raises */
  if (n_recorders > 0) apply_map(grid, source, s);
  pnt_grid_learn(grid);
  pnt_grid_update_control_learned(grid); /* the others were updated in the merge */
  pnt_excess_map_free(&merged);
  for (size_t i = 0; i < n_recorders; ++i) pnt_recorder_reset(recorders[i]);
  grid->pass_count++;
  return PNT_OK;
}

/* The dense boundary shared by both entry points (arguments checked):
 * device counts into the statistics, then the observations (when given;
 * pnt_grid_end_pass's order), the raises, the learning rule. Without dense
 * observations an exceeded cell counts as observed by its maximum. */
static void end_pass_dense(pnt_grid *grid, const float *max_density, const float *seen_max,
                           const uint64_t *seen_count, const float *seen_min,
                           const double *seen_sum, const uint64_t *seen_count_control,
                           const pnt_recorder_counts *counts, pnt_pass_stats *stats) {
  pnt_pass_stats local;
  pnt_pass_stats *s = stats ? stats : &local;
  begin_stats(grid, s);
  if (counts) {
    s->evaluations = counts->evaluations;
    s->clamps = counts->clamps;
    s->invalid = counts->invalid;
    s->dropped = counts->dropped;
    s->path_length = counts->path_length;
    s->initial_path_length = counts->initial_path_length;
  }
  finish_indicator(s);
  if (seen_max) pnt_grid_merge_dense_observations(grid, seen_max, seen_count);
  if (seen_min) pnt_grid_merge_dense_control(grid, seen_min, seen_sum, seen_count_control);
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    const float d = max_density[c];
    if (!isfinite(d) || d < 0.0f) {
      s->invalid++;
      continue;
    }
    if (!seen_max && d > 0.0f) pnt_grid_note_observed(grid, c, d);
    apply_cell(grid, c, d, s);
  }
  pnt_grid_learn(grid);
  pnt_grid_update_control(grid);
  grid->pass_count++;
}

/* The plain dense boundaries would drop the undershoots of a control grid
 * (its floors could never come down): refuse instead. */
static pnt_status refuse_control(const char *fn) {
  return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                  "%s: the grid has a learned control, whose undershoots this call would "
                  "drop; use pnt_grid_end_pass_dense_control",
                  fn);
}

static pnt_status check_observed(const pnt_grid *grid, const float *seen_max,
                                 const uint64_t *seen_count) {
  for (uint32_t c = 0; c < grid->cell_count; ++c)
    if (seen_count[c] && !(isfinite(seen_max[c]) && seen_max[c] >= 0.0f))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "observed maximum of cell %u is negative or not finite", c);
  return PNT_OK;
}

pnt_status pnt_grid_end_pass_dense(pnt_grid *grid, const float *max_density,
                                   uint64_t n_cells, const pnt_recorder_counts *counts,
                                   pnt_pass_stats *stats) {
  if (!grid || !max_density)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to end_pass_dense");
  if (n_cells != grid->cell_count)
    return pnt_fail(PNT_ERROR_MISMATCH, "dense array has %llu cells, grid has %u",
                    (unsigned long long)n_cells, grid->cell_count);
  if (grid->ctl_control) return refuse_control("end_pass_dense");
  end_pass_dense(grid, max_density, NULL, NULL, NULL, NULL, NULL, counts, stats);
  return PNT_OK;
}

pnt_status pnt_grid_end_pass_dense_observed(pnt_grid *grid, const float *max_density,
                                            const float *seen_max, const uint64_t *seen_count,
                                            uint64_t n_cells, const pnt_recorder_counts *counts,
                                            pnt_pass_stats *stats) {
  if (!grid || !max_density || !seen_max || !seen_count)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to end_pass_dense_observed");
  if (n_cells != grid->cell_count)
    return pnt_fail(PNT_ERROR_MISMATCH, "dense arrays have %llu cells, grid has %u",
                    (unsigned long long)n_cells, grid->cell_count);
  if (grid->ctl_control) return refuse_control("end_pass_dense_observed");
  pnt_status st = check_observed(grid, seen_max, seen_count);
  if (st != PNT_OK) return st;
  end_pass_dense(grid, max_density, seen_max, seen_count, NULL, NULL, NULL, counts, stats);
  return PNT_OK;
}

pnt_status pnt_grid_end_pass_dense_control(pnt_grid *grid, const float *max_density,
                                           const float *seen_max, const uint64_t *seen_count,
                                           const float *seen_min, const double *seen_sum,
                                           const uint64_t *seen_count_control,
                                           uint64_t n_cells, const pnt_recorder_counts *counts,
                                           pnt_pass_stats *stats) {
  if (!grid || !max_density || !seen_min || !seen_sum || !seen_count_control)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to end_pass_dense_control");
  if (!grid->ctl_control)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "end_pass_dense_control: the grid has no control (pnt_grid_enable_control)");
  if (!seen_max != !seen_count)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "end_pass_dense_control: give both seen_max and seen_count, or neither");
  if (n_cells != grid->cell_count)
    return pnt_fail(PNT_ERROR_MISMATCH, "dense arrays have %llu cells, grid has %u",
                    (unsigned long long)n_cells, grid->cell_count);
  if (seen_max) {
    pnt_status st = check_observed(grid, seen_max, seen_count);
    if (st != PNT_OK) return st;
  }
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    if (!(seen_min[c] >= 0.0f)) /* NaN or negative; +Inf is "none" */
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "seen minimum of cell %u is negative or NaN (%g)", c, seen_min[c]);
    if (!(isfinite(seen_sum[c]) && seen_sum[c] >= 0.0))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "seen sum of cell %u is negative or not finite (%g)", c, seen_sum[c]);
  }
  end_pass_dense(grid, max_density, seen_max, seen_count, seen_min, seen_sum,
                 seen_count_control, counts, stats);
  return PNT_OK;
}
