/* pnt_cl_rng.cl: pnt_rng (adapters/trackers/include/pnt/pnt_trackers.h) on a
 * device, verbatim: 32-bit xor/shift/multiply only. */
uint pnt_cl_hash32(uint x) {
  x ^= x >> 17;
  x *= 0xed5ad4bbu;
  x ^= x >> 11;
  x *= 0xac4c1b51u;
  x ^= x >> 15;
  x *= 0x31848babu;
  x ^= x >> 14;
  return x;
}

typedef struct pnt_cl_rng {
  uint key0, key1, counter;
} pnt_cl_rng;

float pnt_cl_rng_next_float(pnt_cl_rng *r) {
  uint x = pnt_cl_hash32(r->counter ^ r->key0);
  r->counter += 1u;
  x = pnt_cl_hash32(x ^ r->key1);
  return (float)(x >> 8) * 0x1p-24f;
}
