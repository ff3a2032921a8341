/* SPDX-License-Identifier: Apache-2.0 */
/* learn.c — the learning rule of pnt_grid.h: per-cell observations,
 * tightening of inherited values, priors and coarse-to-fine inference over a
 * max-pyramid of the observed cells. Everything here runs at pass boundaries
 * (or in set-up calls), on one thread. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pnt_internal.h"

void pnt_learn_desc_init(pnt_learn_desc *desc) {
  if (!desc) return;
  memset(desc, 0, sizeof *desc);
  desc->flags = PNT_LEARN_DEFAULT;
  desc->tighten_evaluations = 64u;
  desc->inherit_scale = 1.0f;
}

static int learning(const pnt_grid *grid) {
  return (grid->learn.flags & PNT_LEARN_OBSERVE) != 0;
}

/* Levels k = 1..K of the pyramid: block 2^k per axis, K the first level
 * with one block per axis. Returns the number of floats. */
static uint64_t pyramid_floats(const pnt_grid *grid) {
  uint64_t total = 0;
  for (uint32_t k = 1; k < 32; ++k) {
    uint64_t n = 1;
    int single = 1;
    for (int a = 0; a < 3; ++a) {
      const uint64_t d = ((uint64_t)grid->desc.resolution[a] + (1ull << k) - 1) >> k;
      n *= d;
      single &= d == 1;
    }
    total += n;
    if (single) break;
  }
  return total;
}

void pnt_grid_free_learning(pnt_grid *grid) {
  free(grid->cell_flags);
  free(grid->seen_max);
  free(grid->seen_count);
  free(grid->prior);
  free(grid->pyramid);
  grid->cell_flags = NULL;
  grid->seen_max = NULL;
  grid->seen_count = NULL;
  grid->prior = NULL;
  grid->pyramid = NULL;
  grid->pyramid_size = 0;
  grid->learn.flags = 0;
  pnt_grid_update_hot_flags(grid);
}

/* Flags from the values alone: observed iff != initial, or exact. */
static void flags_from_values(pnt_grid *grid) {
  if (!grid->cell_flags) return;
  const float initial = grid->desc.initial_majorant;
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    const uint8_t exact = grid->cell_flags[c] & PNT_CELL_EXACT;
    grid->cell_flags[c] =
        (uint8_t)(exact | (exact || grid->majorants[c] != initial ? PNT_CELL_OBSERVED : 0u));
  }
}

void pnt_grid_values_changed(pnt_grid *grid) {
  pnt_grid_update_control(grid); /* keeps its evidence, follows the values */
  if (!grid->cell_flags) return;
  flags_from_values(grid);
  if (grid->seen_max) memset(grid->seen_max, 0, (size_t)grid->cell_count * sizeof(float));
  if (grid->seen_count)
    memset(grid->seen_count, 0, (size_t)grid->cell_count * sizeof(uint32_t));
}

pnt_status pnt_grid_set_learning(pnt_grid *grid, const pnt_learn_desc *desc) {
  if (!grid || !desc) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to set_learning");
  const uint32_t known =
      PNT_LEARN_OBSERVE | PNT_LEARN_COARSE_TO_FINE | PNT_LEARN_TIGHTEN | PNT_LEARN_REINFER;
  if (desc->flags & ~known)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown learning flags 0x%x",
                    desc->flags & ~known);
  if (desc->flags && !(desc->flags & PNT_LEARN_OBSERVE))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "coarse-to-fine and tightening need PNT_LEARN_OBSERVE");
  if ((desc->flags & PNT_LEARN_REINFER) && !(desc->flags & PNT_LEARN_COARSE_TO_FINE))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "PNT_LEARN_REINFER needs PNT_LEARN_COARSE_TO_FINE");
  if (desc->tighten_evaluations < 1u)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "tighten_evaluations must be >= 1");
  if (!isfinite(desc->inherit_scale) || !(desc->inherit_scale >= 1.0f))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "inherit_scale must be finite and >= 1 (got %g)", desc->inherit_scale);
  const size_t cells = grid->cell_count;
  if (!desc->flags) { /* back to the paper's rule; a prior keeps its flags */
    free(grid->seen_max);
    free(grid->seen_count);
    free(grid->pyramid);
    grid->seen_max = NULL;
    grid->seen_count = NULL;
    grid->pyramid = NULL;
    grid->pyramid_size = 0;
    grid->learn = *desc;
    pnt_grid_update_hot_flags(grid);
    if (!grid->prior) {
      free(grid->cell_flags);
      grid->cell_flags = NULL;
    }
    flags_from_values(grid);
    return PNT_OK;
  }
  const int fresh = !learning(grid);
  if (fresh) {
    const uint64_t pyr = pyramid_floats(grid);
    uint8_t *flags = grid->cell_flags ? grid->cell_flags : (uint8_t *)calloc(cells, 1);
    float *seen = (float *)calloc(cells, sizeof(float));
    uint32_t *count = (uint32_t *)calloc(cells, sizeof(uint32_t));
    float *pyramid = (float *)malloc((size_t)(pyr ? pyr : 1) * sizeof(float));
    if (!flags || !seen || !count || !pyramid) {
      if (flags != grid->cell_flags) free(flags);
      free(seen);
      free(count);
      free(pyramid);
      return pnt_fail(PNT_ERROR_OUT_OF_MEMORY,
                      "cannot allocate the learning state of %u cells", grid->cell_count);
    }
    grid->cell_flags = flags;
    grid->seen_max = seen;
    grid->seen_count = count;
    grid->pyramid = pyramid;
    grid->pyramid_size = pyr;
    flags_from_values(grid);
  }
  grid->learn = *desc;
  pnt_grid_update_hot_flags(grid);
  return PNT_OK;
}

void pnt_grid_get_learning(const pnt_grid *grid, pnt_learn_desc *desc) {
  if (!desc) return;
  if (!grid) {
    memset(desc, 0, sizeof *desc);
    return;
  }
  *desc = grid->learn;
}

const uint8_t *pnt_grid_cell_flags(const pnt_grid *grid) {
  return grid ? grid->cell_flags : NULL;
}

int pnt_grid_cell_unobserved(const pnt_grid *grid, uint32_t cell) {
  if (!grid || cell >= grid->cell_count) return 0;
  if (grid->cell_flags) return !(grid->cell_flags[cell] & PNT_CELL_OBSERVED);
  return grid->majorants[cell] == grid->desc.initial_majorant;
}

pnt_status pnt_grid_set_prior(pnt_grid *grid, const float *floors, const uint8_t *exact,
                              uint64_t count) {
  if (!grid || !floors) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to set_prior");
  if (count != grid->cell_count)
    return pnt_fail(PNT_ERROR_MISMATCH, "set_prior got %llu floors for %u cells",
                    (unsigned long long)count, grid->cell_count);
  for (uint32_t c = 0; c < grid->cell_count; ++c)
    if (!isfinite(floors[c]) || !(floors[c] >= 0.0f))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "prior of cell %u must be finite and >= 0 (got %g)", c, floors[c]);
  const size_t cells = grid->cell_count;
  float *prior = grid->prior ? grid->prior : (float *)malloc(cells * sizeof(float));
  uint8_t *flags = grid->cell_flags ? grid->cell_flags : (uint8_t *)calloc(cells, 1);
  if (!prior || !flags) {
    if (prior != grid->prior) free(prior);
    if (flags != grid->cell_flags) free(flags);
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "cannot allocate a prior of %u cells",
                    grid->cell_count);
  }
  const int had_flags = grid->cell_flags != NULL;
  grid->prior = prior;
  grid->cell_flags = flags;
  if (!had_flags) flags_from_values(grid);
  const float cap = grid->desc.max_majorant, initial = grid->desc.initial_majorant;
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    const float f = floors[c] < cap ? floors[c] : cap;
    prior[c] = f;
    if (exact && exact[c]) {
      grid->majorants[c] = f > initial ? f : initial;
      grid->cell_flags[c] = PNT_CELL_OBSERVED | PNT_CELL_EXACT;
    } else {
      grid->cell_flags[c] &= (uint8_t)~PNT_CELL_EXACT;
      if (grid->majorants[c] < f) grid->majorants[c] = f;
    }
  }
  pnt_grid_update_control(grid);
  return PNT_OK;
}

void pnt_grid_learning_summary(const pnt_grid *grid, pnt_grid_learning_stats *stats) {
  if (!stats) return;
  memset(stats, 0, sizeof *stats);
  if (!grid || !grid->cell_flags) return;
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    const uint8_t f = grid->cell_flags[c];
    stats->observed += (f & PNT_CELL_OBSERVED) != 0;
    stats->inherited += (f & PNT_CELL_INHERITED) != 0;
    stats->exact += (f & PNT_CELL_EXACT) != 0;
  }
}

/* ---- Pass boundary ------------------------------------------------------ */

void pnt_grid_merge_observations(pnt_grid *grid, pnt_recorder *rec) {
  if (!rec->obs_pages || !learning(grid)) return;
  for (uint32_t p = 0; p < rec->obs_page_count; ++p) {
    const pnt_observation *page = rec->obs_pages[p];
    if (!page) continue;
    const uint32_t base = p << PNT_OBS_PAGE_SHIFT;
    const uint32_t n = grid->cell_count - base < PNT_OBS_PAGE_CELLS
                           ? grid->cell_count - base : PNT_OBS_PAGE_CELLS;
    for (uint32_t i = 0; i < n; ++i) {
      if (!page[i].n) continue;
      const uint32_t c = base + i;
      grid->cell_flags[c] |= PNT_CELL_OBSERVED;
      if (page[i].max > grid->seen_max[c]) grid->seen_max[c] = page[i].max;
      const uint32_t sum = grid->seen_count[c] + page[i].n;
      grid->seen_count[c] = sum < page[i].n ? UINT32_MAX : sum;
    }
  }
}

void pnt_grid_merge_dense_observations(pnt_grid *grid, const float *seen_max,
                                       const uint64_t *seen_count) {
  if (!learning(grid)) return;
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    if (!seen_count[c]) continue;
    grid->cell_flags[c] |= PNT_CELL_OBSERVED;
    if (seen_max[c] > grid->seen_max[c]) grid->seen_max[c] = seen_max[c];
    const uint64_t sum = (uint64_t)grid->seen_count[c] + seen_count[c];
    grid->seen_count[c] = sum > UINT32_MAX ? UINT32_MAX : (uint32_t)sum;
  }
}

void pnt_grid_note_observed(pnt_grid *grid, uint32_t cell, float density) {
  if (!learning(grid)) return;
  grid->cell_flags[cell] |= PNT_CELL_OBSERVED;
  if (density > grid->seen_max[cell]) grid->seen_max[cell] = density;
  if (grid->seen_count[cell] < UINT32_MAX) grid->seen_count[cell]++;
}

void pnt_grid_note_raised(pnt_grid *grid, uint32_t cell, float density) {
  if (!learning(grid)) return;
  uint8_t *f = &grid->cell_flags[cell];
  *f = (uint8_t)((*f | PNT_CELL_OBSERVED) & ~PNT_CELL_INHERITED);
  if (density > grid->seen_max[cell]) grid->seen_max[cell] = density;
  if (grid->seen_count[cell] < UINT32_MAX) grid->seen_count[cell]++;
}

/* A cell's value from its own evidence: the paper's rule applied to the
 * largest density seen in it, and its prior floor. */
static float own_value(const pnt_grid *grid, uint32_t c) {
  const float initial = grid->desc.initial_majorant, d = grid->seen_max[c];
  float v = d > initial ? pnt_raised_majorant(&grid->desc, d) : initial;
  if (grid->prior && grid->prior[c] > v) v = grid->prior[c];
  return v;
}

static void tighten(pnt_grid *grid) {
  const uint32_t need = grid->learn.tighten_evaluations;
  for (uint32_t c = 0; c < grid->cell_count; ++c) {
    const uint8_t f = grid->cell_flags[c];
    if ((f & (PNT_CELL_OBSERVED | PNT_CELL_INHERITED | PNT_CELL_EXACT)) !=
            (PNT_CELL_OBSERVED | PNT_CELL_INHERITED) ||
        grid->seen_count[c] < need)
      continue;
    const float v = own_value(grid, c);
    if (v < grid->majorants[c]) grid->majorants[c] = v;
    grid->cell_flags[c] = (uint8_t)(f & ~PNT_CELL_INHERITED);
  }
}

/* Lattice size of pyramid level k (k >= 1) on axis a. */
static uint32_t level_dim(const pnt_grid *grid, uint32_t k, int a) {
  return (uint32_t)(((uint64_t)grid->desc.resolution[a] + (1ull << k) - 1) >> k);
}

static void coarse_to_fine(pnt_grid *grid) {
  const uint32_t *res = grid->desc.resolution;
  float *pyr = grid->pyramid;
  if (!grid->pyramid_size) return;
  for (uint64_t i = 0; i < grid->pyramid_size; ++i) pyr[i] = -1.0f; /* no observed cell */
  /* Level 1 from the observed cells' evidence. */
  const uint32_t d1x = level_dim(grid, 1, 0), d1y = level_dim(grid, 1, 1);
  int any = 0;
  for (uint32_t z = 0, c = 0; z < res[2]; ++z)
    for (uint32_t y = 0; y < res[1]; ++y)
      for (uint32_t x = 0; x < res[0]; ++x, ++c) {
        const uint8_t f = grid->cell_flags[c];
        if (!(f & PNT_CELL_OBSERVED)) continue;
        const float v = (f & PNT_CELL_INHERITED) ? own_value(grid, c) : grid->majorants[c];
        float *b = &pyr[(x >> 1) + d1x * ((y >> 1) + (uint64_t)d1y * (z >> 1))];
        if (v > *b) *b = v;
        any = 1;
      }
  if (!any) return; /* nothing observed: nothing to infer from */
  /* Levels 2..K: each block is the max of its 8 children. */
  uint64_t off = 0, levels = 1;
  for (uint32_t k = 1;; ++k) {
    const uint32_t dx = level_dim(grid, k, 0), dy = level_dim(grid, k, 1),
                   dz = level_dim(grid, k, 2);
    const uint64_t size = (uint64_t)dx * dy * dz;
    if (dx == 1 && dy == 1 && dz == 1) break;
    const uint32_t px = level_dim(grid, k + 1, 0), py = level_dim(grid, k + 1, 1);
    float *up = pyr + off + size;
    for (uint32_t z = 0, i = 0; z < dz; ++z)
      for (uint32_t y = 0; y < dy; ++y)
        for (uint32_t x = 0; x < dx; ++x, ++i) {
          const float v = pyr[off + i];
          float *b = &up[(x >> 1) + px * ((y >> 1) + (uint64_t)py * (z >> 1))];
          if (v > *b) *b = v;
        }
    off += size;
    levels++;
  }
  /* Unobserved cells: the smallest block above them with an observed cell. */
  const float scale = grid->learn.inherit_scale, cap = grid->desc.max_majorant;
  const int reinfer = (grid->learn.flags & PNT_LEARN_REINFER) != 0;
  for (uint32_t z = 0, c = 0; z < res[2]; ++z)
    for (uint32_t y = 0; y < res[1]; ++y)
      for (uint32_t x = 0; x < res[0]; ++x, ++c) {
        const uint8_t f = grid->cell_flags[c];
        /* REINFER: inherited cells follow the current pyramid (header) */
        const int follow = reinfer && (f & PNT_CELL_INHERITED) && !(f & PNT_CELL_EXACT);
        if ((f & PNT_CELL_OBSERVED) && !follow) continue;
        uint64_t o = 0;
        for (uint32_t k = 1; k <= levels; ++k) {
          const uint32_t dx = level_dim(grid, k, 0), dy = level_dim(grid, k, 1);
          const float v = pyr[o + (x >> k) + dx * ((y >> k) + (uint64_t)dy * (z >> k))];
          if (v >= 0.0f) {
            double s = (double)v * scale;
            const float inferred = s < cap ? (float)s : cap;
            if (reinfer) { /* may go down; never below the cell's own evidence */
              float nv = inferred;
              if (f & PNT_CELL_OBSERVED) {
                const float ov = own_value(grid, c);
                if (ov > nv) nv = ov;
              }
              if (nv < grid->desc.initial_majorant) nv = grid->desc.initial_majorant;
              grid->majorants[c] = nv;
              grid->cell_flags[c] |= PNT_CELL_INHERITED;
            } else if (inferred > grid->majorants[c]) {
              grid->majorants[c] = inferred;
              grid->cell_flags[c] |= PNT_CELL_INHERITED;
            }
            break;
          }
          o += (uint64_t)dx * dy * level_dim(grid, k, 2);
        }
      }
}

static void apply_floors(pnt_grid *grid) {
  if (!grid->prior) return;
  for (uint32_t c = 0; c < grid->cell_count; ++c)
    if (grid->majorants[c] < grid->prior[c]) grid->majorants[c] = grid->prior[c];
}

void pnt_grid_learn(pnt_grid *grid) {
  if (!grid->cell_flags) return;
  if (!learning(grid)) { /* the paper's rule with a prior */
    apply_floors(grid);
    flags_from_values(grid);
    return;
  }
  if (grid->learn.flags & PNT_LEARN_TIGHTEN) tighten(grid);
  if (grid->learn.flags & PNT_LEARN_COARSE_TO_FINE) coarse_to_fine(grid);
  apply_floors(grid);
}

/* ---- State for checkpoints ---------------------------------------------- */

/* Version 1: the learning part only. Version 2: header word 12..15 says
 * which parts follow (STATE_LEARN, STATE_CONTROL), learning part first. */
static const char kStateMagic1[8] = {'P', 'N', 'T', 'L', 'R', 'N', '1', '\0'};
static const char kStateMagic2[8] = {'P', 'N', 'T', 'L', 'R', 'N', '2', '\0'};
#define STATE_HEADER 16u
#define STATE_LEARN 1u
#define STATE_CONTROL 2u

static uint64_t learn_part_size(const pnt_grid *grid) {
  return (uint64_t)grid->cell_count * (1u + sizeof(float) + sizeof(uint32_t));
}

static uint32_t state_parts(const pnt_grid *grid) {
  return (learning(grid) ? STATE_LEARN : 0u) | (grid->ctl_control ? STATE_CONTROL : 0u);
}

uint64_t pnt_grid_learning_state_size(const pnt_grid *grid) {
  if (!grid || !state_parts(grid)) return 0;
  return STATE_HEADER + (learning(grid) ? learn_part_size(grid) : 0u) +
         pnt_control_state_size(grid);
}

pnt_status pnt_grid_save_learning_state(const pnt_grid *grid, void *buffer, uint64_t size,
                                        uint64_t *written) {
  if (written) *written = 0;
  if (!grid || !buffer) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to save_learning_state");
  if (!state_parts(grid))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "the grid neither learns nor has a control");
  const uint64_t need = pnt_grid_learning_state_size(grid);
  if (size < need) {
    if (written) *written = need;
    return pnt_fail(PNT_ERROR_TOO_LARGE, "learning state needs %llu bytes (got %llu)",
                    (unsigned long long)need, (unsigned long long)size);
  }
  unsigned char *b = (unsigned char *)buffer;
  const size_t cells = grid->cell_count;
  const uint32_t parts = state_parts(grid);
  memcpy(b, kStateMagic2, 8);
  memcpy(b + 8, &grid->cell_count, 4);
  memcpy(b + 12, &parts, 4);
  unsigned char *p = b + STATE_HEADER;
  if (parts & STATE_LEARN) {
    memcpy(p, grid->cell_flags, cells);
    memcpy(p + cells, grid->seen_max, cells * sizeof(float));
    memcpy(p + cells * 5, grid->seen_count, cells * sizeof(uint32_t));
    p += learn_part_size(grid);
  }
  if (parts & STATE_CONTROL) pnt_control_state_write(grid, p);
  if (written) *written = need;
  return PNT_OK;
}

pnt_status pnt_grid_load_learning_state(pnt_grid *grid, const void *buffer, uint64_t size) {
  if (!grid || !buffer) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL argument to load_learning_state");
  if (!state_parts(grid))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "the grid neither learns nor has a control");
  const unsigned char *b = (const unsigned char *)buffer;
  if (size < STATE_HEADER ||
      (memcmp(b, kStateMagic1, 8) != 0 && memcmp(b, kStateMagic2, 8) != 0))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "not a pnt learning state");
  const int v1 = memcmp(b, kStateMagic1, 8) == 0;
  uint32_t cells, parts = STATE_LEARN;
  memcpy(&cells, b + 8, 4);
  if (!v1) memcpy(&parts, b + 12, 4);
  if (parts & ~(STATE_LEARN | STATE_CONTROL))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "learning state: unknown parts 0x%x", parts);
  /* A version-1 state has no control part: it leaves the control as it is. */
  const uint32_t want = v1 ? (state_parts(grid) & STATE_LEARN) : state_parts(grid);
  if (parts != want || !parts)
    return pnt_fail(PNT_ERROR_MISMATCH,
                    "learning state holds %s%s%s, the grid %s%s%s",
                    parts & STATE_LEARN ? "learning" : "", parts == 3u ? " and " : "",
                    parts & STATE_CONTROL ? "a control" : "",
                    want & STATE_LEARN ? "learns" : "", want == 3u ? " and " : "",
                    want & STATE_CONTROL ? "has a control" : (want ? "" : "does not learn"));
  const uint64_t expect = STATE_HEADER + ((parts & STATE_LEARN) ? learn_part_size(grid) : 0u) +
                          ((parts & STATE_CONTROL) ? pnt_control_state_size(grid) : 0u);
  if (cells != grid->cell_count || size != expect)
    return pnt_fail(PNT_ERROR_MISMATCH, "learning state of %u cells (%llu bytes) for a grid of %u",
                    cells, (unsigned long long)size, grid->cell_count);
  const unsigned char *flags = b + STATE_HEADER;
  if (parts & STATE_LEARN)
    for (uint32_t c = 0; c < cells; ++c) {
      float m;
      memcpy(&m, flags + (size_t)cells + 4 * (size_t)c, 4);
      if (flags[c] & ~(PNT_CELL_OBSERVED | PNT_CELL_INHERITED | PNT_CELL_EXACT) ||
          !isfinite(m) || m < 0.0f)
        return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "learning state: bad entry for cell %u", c);
    }
  const unsigned char *control =
      flags + ((parts & STATE_LEARN) ? learn_part_size(grid) : 0u);
  if (parts & STATE_CONTROL) {
    pnt_status st = pnt_control_state_check(grid, control);
    if (st != PNT_OK) return st;
  }
  if (parts & STATE_LEARN) {
    memcpy(grid->cell_flags, flags, cells);
    memcpy(grid->seen_max, flags + cells, (size_t)cells * sizeof(float));
    memcpy(grid->seen_count, flags + (size_t)cells * 5, (size_t)cells * sizeof(uint32_t));
  }
  if (parts & STATE_CONTROL) pnt_control_state_read(grid, control);
  return PNT_OK;
}
