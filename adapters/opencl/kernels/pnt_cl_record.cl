/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_cl_record.cl: the clamp query and max-density recording on a device,
 * with exactly pnt_clamp()'s semantics (include/pnt/pnt_recorder.h):
 *   NaN, negative, -Inf -> 0, counted invalid;  +Inf -> majorant, invalid,
 *   never recorded;  bad cell -> 0, invalid;  density > majorant -> majorant,
 *   counted as a clamp, and the largest density of the cell is kept.
 *
 * Recording is two-level so the hot path touches no shared global memory:
 * each work-group keeps a small open-addressing table in local memory
 * (cell -> largest density bits); at the end of the work-group the table is
 * merged into the global per-cell buffer with atomic_max on the float bits
 * (for non-negative floats, a < b exactly when their bits compare so as
 * unsigned integers). A full table falls back to a direct global atomic_max,
 * so nothing is ever lost. The global buffer is what the host hands to
 * pnt_grid_end_pass_dense(): the largest density seen per cell, 0 = none.
 */

/* Round like the scalar C tracker: no a*b+c contraction into fma. */
#pragma OPENCL FP_CONTRACT OFF

#ifndef PNT_CL_TABLE_SIZE
#define PNT_CL_TABLE_SIZE 256u /* slots per work-group, a power of two */
#endif
#define PNT_CL_EMPTY 0xffffffffu
#define PNT_CL_MAX_PROBES 8u

typedef struct pnt_cl_recorder {
  __local volatile uint *keys;       /* cell per slot, PNT_CL_EMPTY = free  */
  __local volatile uint *values;     /* float bits of the largest density   */
  __local volatile uint *counts;     /* evaluations, clamps, invalid        */
  __global volatile uint *max_bits;  /* per cell, float bits, 0 = none      */
  uint cell_count;
  uint evaluations, clamps, invalid; /* this work-item's counts             */
} pnt_cl_recorder;

/* Clears the work-group's table. Every work-item of the group must call it,
 * before any recording (it contains a barrier). */
void pnt_cl_recorder_begin(pnt_cl_recorder *rec, __local volatile uint *keys,
                           __local volatile uint *values,
                           __local volatile uint *counts,
                           __global volatile uint *max_bits, uint cell_count) {
  const uint lid = (uint)get_local_id(0), lsize = (uint)get_local_size(0);
  for (uint i = lid; i < PNT_CL_TABLE_SIZE; i += lsize) {
    keys[i] = PNT_CL_EMPTY;
    values[i] = 0u;
  }
  if (lid < 3u) counts[lid] = 0u;
  rec->keys = keys;
  rec->values = values;
  rec->counts = counts;
  rec->max_bits = max_bits;
  rec->cell_count = cell_count;
  rec->evaluations = rec->clamps = rec->invalid = 0u;
  barrier(CLK_LOCAL_MEM_FENCE);
}

/* Keeps max(density) for cell: local table first, global on overflow. */
void pnt_cl_record_exceeded(pnt_cl_recorder *rec, uint cell, float density) {
  const uint bits = as_uint(density);
  uint slot = (cell * 0x9E3779B1u) & (PNT_CL_TABLE_SIZE - 1u);
  for (uint probe = 0u; probe < PNT_CL_MAX_PROBES; ++probe) {
    const uint key = atomic_cmpxchg(&rec->keys[slot], PNT_CL_EMPTY, cell);
    if (key == PNT_CL_EMPTY || key == cell) {
      atomic_max(&rec->values[slot], bits);
      return;
    }
    slot = (slot + 1u) & (PNT_CL_TABLE_SIZE - 1u);
  }
  atomic_max(&rec->max_bits[cell], bits);
}

/* The clamp query: min(density, majorant) with pnt_clamp's rules. The caller
 * passes the cell's majorant it already holds (it sampled with it). */
float pnt_cl_clamp(pnt_cl_recorder *rec, uint cell, float density,
                   float majorant) {
  rec->evaluations++;
  if (cell < rec->cell_count && density <= majorant && density >= 0.0f)
    return density; /* the common case; NaN fails both tests */
  const pnt_k_density k = pnt_k_sanitize(density, majorant); /* the kernel header's rule */
  if (cell >= rec->cell_count || k.invalid) {
    rec->invalid++;
    return cell < rec->cell_count ? k.value : 0.0f;
  }
  rec->clamps++;
  pnt_cl_record_exceeded(rec, cell, density);
  return majorant;
}

/* Merges the group's table into the global buffer and writes the group's
 * counts to group_counts[3 * group]. Every work-item must call it. */
void pnt_cl_recorder_end(pnt_cl_recorder *rec, __global uint *group_counts) {
  atomic_add(&rec->counts[0], rec->evaluations);
  atomic_add(&rec->counts[1], rec->clamps);
  atomic_add(&rec->counts[2], rec->invalid);
  barrier(CLK_LOCAL_MEM_FENCE);
  const uint lid = (uint)get_local_id(0), lsize = (uint)get_local_size(0);
  for (uint i = lid; i < PNT_CL_TABLE_SIZE; i += lsize) {
    const uint key = rec->keys[i];
    if (key != PNT_CL_EMPTY) atomic_max(&rec->max_bits[key], rec->values[i]);
  }
  if (lid < 3u) group_counts[3u * get_group_id(0) + lid] = rec->counts[lid];
}

/* Test and utility kernel: clamps n given (cell, density) pairs, one per
 * work-item, against `majorants`; writes the clamped values. */
__kernel void pnt_cl_clamp_values(__global const uint *cells,
                                  __global const float *densities,
                                  __global float *clamped, uint n,
                                  __global const float *majorants,
                                  uint cell_count,
                                  __global volatile uint *max_bits,
                                  __global uint *group_counts) {
  __local volatile uint keys[PNT_CL_TABLE_SIZE];
  __local volatile uint values[PNT_CL_TABLE_SIZE];
  __local volatile uint counts[3];
  pnt_cl_recorder rec;
  pnt_cl_recorder_begin(&rec, keys, values, counts, max_bits, cell_count);
  const uint i = (uint)get_global_id(0);
  if (i < n) {
    const uint cell = cells[i];
    const float majorant = cell < cell_count ? majorants[cell] : 0.0f;
    clamped[i] = pnt_cl_clamp(&rec, cell, densities[i], majorant);
  }
  pnt_cl_recorder_end(&rec, group_counts);
}
