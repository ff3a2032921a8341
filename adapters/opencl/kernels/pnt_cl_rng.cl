/* SPDX-License-Identifier: Apache-2.0 */
/* pnt_cl_rng.cl: pnt_rng (adapters/trackers/include/pnt/pnt_trackers.h) on a
 * device, from the shared kernel header (adapters/kernel/include/pnt/pnt_kernel.h, embedded
 * before this file): the same hash, the same stream, the same floats. */
typedef struct pnt_cl_rng {
  uint key0, key1, counter;
} pnt_cl_rng;

float pnt_cl_rng_next_float(pnt_cl_rng *r) {
  const uint bits = pnt_k_rng_bits(r->key0, r->key1, r->counter);
  r->counter += 1u;
  return pnt_k_unit_float(bits);
}
