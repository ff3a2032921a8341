/* SPDX-License-Identifier: Apache-2.0 */
/* The majorant grid: descriptor validation, creation, cell queries. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pnt_internal.h"

void pnt_grid_desc_init(pnt_grid_desc *desc) {
  if (!desc) return;
  memset(desc, 0, sizeof *desc);
  for (int a = 0; a < 3; ++a) {
    desc->box_min[a] = 0.0f;
    desc->box_max[a] = 1.0f;
    desc->resolution[a] = PNT_DEFAULT_RESOLUTION;
  }
  desc->initial_majorant = PNT_DEFAULT_INITIAL_MAJORANT;
  desc->delta_absolute = PNT_DEFAULT_DELTA_ABSOLUTE;
  desc->delta_relative = PNT_DEFAULT_DELTA_RELATIVE;
  desc->max_majorant = FLT_MAX;
}

void pnt_grid_desc_init_box(pnt_grid_desc *desc, const float box_min[3],
                            const float box_max[3], uint32_t resolution) {
  if (!desc) return;
  pnt_grid_desc_init(desc);
  for (int a = 0; a < 3; ++a) {
    if (box_min) desc->box_min[a] = box_min[a];
    if (box_max) desc->box_max[a] = box_max[a];
    desc->resolution[a] = resolution;
  }
}

pnt_status pnt_validate_desc(const pnt_grid_desc *desc) {
  if (!desc) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "grid descriptor is NULL");
  uint64_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    float lo = desc->box_min[a], hi = desc->box_max[a];
    if (!isfinite(lo) || !isfinite(hi))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "grid box axis %d is not finite (%g, %g)", a, lo, hi);
    /* The cell size must be representable and positive. */
    if (!(hi > lo) || !isfinite(hi - lo))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "grid box axis %d is empty or inverted (%g >= %g)", a, lo, hi);
    uint32_t r = desc->resolution[a];
    if (r == 0)
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "grid resolution axis %d is 0", a);
    if (r > PNT_MAX_RESOLUTION)
      return pnt_fail(PNT_ERROR_TOO_LARGE,
                      "grid resolution axis %d is %u (limit %u)", a, r,
                      PNT_MAX_RESOLUTION);
    /* A cell must be wider than the float spacing at the box's corners, or
     * points could not be told apart from their neighbours' cells. */
    const float size = (hi - lo) / (float)r;
    if (!(lo + size > lo) || !(hi - size < hi) || !((float)r / (hi - lo) < INFINITY))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "grid cells on axis %d are too small for float precision", a);
    cells *= r;
  }
  if (cells > PNT_MAX_CELLS)
    return pnt_fail(PNT_ERROR_TOO_LARGE, "grid has %llu cells (limit %u)",
                    (unsigned long long)cells, PNT_MAX_CELLS);
  if (!isfinite(desc->initial_majorant) || !(desc->initial_majorant > 0.0f))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "initial majorant must be finite and > 0 (got %g)",
                    desc->initial_majorant);
  if (!isfinite(desc->delta_absolute) || desc->delta_absolute < 0.0f)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "delta_absolute must be finite and >= 0 (got %g)",
                    desc->delta_absolute);
  if (!isfinite(desc->delta_relative) || desc->delta_relative < 0.0f)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "delta_relative must be finite and >= 0 (got %g)",
                    desc->delta_relative);
  if (!(desc->delta_absolute > 0.0f || desc->delta_relative > 0.0f))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "delta_absolute and delta_relative are both 0: a raise would stop "
                    "at the largest density seen so far and the majorants need not "
                    "converge (set either > 0)");
  if (!isfinite(desc->max_majorant) ||
      !(desc->max_majorant >= desc->initial_majorant))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "max_majorant must be finite and >= initial majorant (got %g)",
                    desc->max_majorant);
  return PNT_OK;
}

pnt_status pnt_grid_desc_validate(const pnt_grid_desc *desc) {
  return pnt_validate_desc(desc);
}

pnt_status pnt_grid_alloc(const pnt_grid_desc *desc, pnt_grid **out) {
  pnt_grid *grid = (pnt_grid *)calloc(1, sizeof *grid);
  if (!grid) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate grid");
  grid->desc = *desc;
  grid->cell_count = desc->resolution[0] * desc->resolution[1] * desc->resolution[2];
  for (int a = 0; a < 3; ++a) {
    float extent = desc->box_max[a] - desc->box_min[a];
    grid->cell_size[a] = extent / (float)desc->resolution[a];
    grid->inv_cell_size[a] = (float)desc->resolution[a] / extent;
  }
  grid->majorants = (float *)malloc((size_t)grid->cell_count * sizeof(float));
  if (!grid->majorants) {
    const uint32_t cells = grid->cell_count;
    free(grid);
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate %u majorants", cells);
  }
  *out = grid;
  return PNT_OK;
}

pnt_status pnt_grid_create(const pnt_grid_desc *desc, pnt_grid **out) {
  if (!out) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "output pointer is NULL");
  *out = NULL;
  pnt_status status = pnt_validate_desc(desc);
  if (status != PNT_OK) return status;
  pnt_grid *grid = NULL;
  status = pnt_grid_alloc(desc, &grid);
  if (status != PNT_OK) return status;
  for (uint32_t c = 0; c < grid->cell_count; ++c)
    grid->majorants[c] = desc->initial_majorant;
  *out = grid;
  return PNT_OK;
}

void pnt_grid_destroy(pnt_grid *grid) {
  if (!grid) return;
  pnt_grid_free_learning(grid);
  pnt_grid_free_control(grid);
  free(grid->majorants);
  free(grid);
}

void pnt_grid_get_desc(const pnt_grid *grid, pnt_grid_desc *desc) {
  if (grid && desc) *desc = grid->desc;
}

uint32_t pnt_grid_cell_count(const pnt_grid *grid) {
  return grid ? grid->cell_count : 0;
}

float pnt_grid_initial_majorant(const pnt_grid *grid) {
  return grid ? grid->desc.initial_majorant : 0.0f;
}

uint64_t pnt_grid_pass_count(const pnt_grid *grid) {
  return grid ? grid->pass_count : 0;
}

float pnt_grid_majorant(const pnt_grid *grid, uint32_t cell) {
  if (!grid || cell >= grid->cell_count) return 0.0f;
  return grid->majorants[cell];
}

const float *pnt_grid_majorants(const pnt_grid *grid) {
  return grid ? grid->majorants : NULL;
}

pnt_status pnt_grid_cell_of_point(const pnt_grid *grid, const float point[3],
                                  uint32_t *cell) {
  if (!grid || !point || !cell)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to cell_of_point");
  uint32_t c[3];
  for (int a = 0; a < 3; ++a) {
    float p = point[a];
    if (isnan(p)) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "point is NaN");
    if (p < grid->desc.box_min[a] || p > grid->desc.box_max[a])
      return pnt_fail(PNT_ERROR_OUT_OF_RANGE, "point (%g, %g, %g) is outside the grid",
                      point[0], point[1], point[2]);
    const float f = (p - grid->desc.box_min[a]) * grid->inv_cell_size[a];
    const uint32_t last = grid->desc.resolution[a] - 1;
    /* Compare before converting: a float outside uint32 range is UB. */
    c[a] = !(f > 0.0f) ? 0 : (f >= (float)last ? last : (uint32_t)f);
  }
  *cell = c[0] + grid->desc.resolution[0] * (c[1] + grid->desc.resolution[1] * c[2]);
  return PNT_OK;
}

pnt_status pnt_grid_cell_coords(const pnt_grid *grid, uint32_t cell,
                                uint32_t coords[3]) {
  if (!grid || !coords)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to cell_coords");
  if (cell >= grid->cell_count)
    return pnt_fail(PNT_ERROR_OUT_OF_RANGE, "cell %u out of range (%u cells)", cell,
                    grid->cell_count);
  coords[0] = cell % grid->desc.resolution[0];
  coords[1] = (cell / grid->desc.resolution[0]) % grid->desc.resolution[1];
  coords[2] = cell / (grid->desc.resolution[0] * grid->desc.resolution[1]);
  return PNT_OK;
}

pnt_status pnt_grid_cell_bounds(const pnt_grid *grid, uint32_t cell,
                                float cell_min[3], float cell_max[3]) {
  uint32_t c[3];
  if (!cell_min || !cell_max)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to cell_bounds");
  pnt_status status = pnt_grid_cell_coords(grid, cell, c);
  if (status != PNT_OK) return status;
  for (int a = 0; a < 3; ++a) {
    cell_min[a] = grid->desc.box_min[a] + (float)c[a] * grid->cell_size[a];
    cell_max[a] = c[a] + 1 == grid->desc.resolution[a]
                      ? grid->desc.box_max[a]
                      : grid->desc.box_min[a] + (float)(c[a] + 1) * grid->cell_size[a];
  }
  return PNT_OK;
}

pnt_status pnt_grid_set_majorants(pnt_grid *grid, const float *values,
                                  uint64_t count) {
  if (!grid || !values)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to set_majorants");
  if (count != grid->cell_count)
    return pnt_fail(PNT_ERROR_MISMATCH, "set_majorants got %llu values for %u cells",
                    (unsigned long long)count, grid->cell_count);
  for (uint32_t c = 0; c < grid->cell_count; ++c)
    if (!isfinite(values[c]) || !(values[c] > 0.0f))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "majorant of cell %u must be finite and > 0 (got %g)", c,
                      values[c]);
  memcpy(grid->majorants, values, (size_t)count * sizeof(float));
  pnt_grid_values_changed(grid);
  return PNT_OK;
}

pnt_status pnt_grid_fill(pnt_grid *grid, float value) {
  if (!grid) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "grid is NULL");
  if (!isfinite(value) || !(value > 0.0f))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "fill value must be finite and > 0 (got %g)", value);
  for (uint32_t c = 0; c < grid->cell_count; ++c) grid->majorants[c] = value;
  pnt_grid_values_changed(grid);
  return PNT_OK;
}

void pnt_grid_summarize(const pnt_grid *grid, pnt_grid_summary *summary) {
  if (!grid || !summary) return;
  float lo = grid->majorants[0], hi = grid->majorants[0];
  double sum = 0.0;
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    float m = grid->majorants[c];
    lo = m < lo ? m : lo;
    hi = m > hi ? m : hi;
    sum += m;
  }
  double volume = 1.0;
  for (int a = 0; a < 3; ++a)
    volume *= (double)grid->desc.box_max[a] - (double)grid->desc.box_min[a];
  summary->min_majorant = lo;
  summary->max_majorant = hi;
  summary->mean_majorant = sum / grid->cell_count;
  summary->majorant_integral = sum / grid->cell_count * volume;
}
