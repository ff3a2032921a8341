/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_kernel.h — the per-sample tracking specification every pnt tracker
 * shares, in a C subset that C11, C++17, OpenCL C 1.2 and CUDA all compile:
 * the estimator / mode / free-flight lists (X-macros), ray validity, density
 * sanitising, the probe decision, the per-point estimator updates, the
 * random stream (pnt_rng's hash and float mapping), the exponential step
 * and the procedural cloud's gradient noise. Not part of the core
 * (adapters/kernel: the core knows no tracker).
 *
 * One definition, included by the scalar trackers (pnt_trackers.h), the
 * media (adapters/media), the OpenCL kernels (embedded before them) and the
 * SIMD kernels (lists and constants; the vector code applies the same
 * operations lane by lane). Changing a number here changes every backend at
 * once, and the random streams stay bit-identical across them.
 *
 * Rules for this file: no headers beyond <stdint.h>/<math.h> (and <cmath>
 * in C++) outside OpenCL,
 * no globals (OpenCL would need __constant), no pointers to private memory
 * (address spaces), no double. Everything is static inline (PNT_K_FN) and
 * prefixed pnt_k_ / PNT_K_. Threading: pure functions.
 */
#ifndef PNT_KERNEL_H
#define PNT_KERNEL_H

#if defined(__OPENCL_VERSION__)
typedef uint pnt_k_u32;
typedef int pnt_k_i32;
#define PNT_K_FN static inline
#define PNT_K_LOGF(x) log(x)
#define PNT_K_FLOORF(x) floor(x)
#define PNT_K_NEXT_UP(x) nextafter((x), INFINITY)
#define PNT_K_ISFINITE(x) isfinite(x)
#else
#ifdef __cplusplus
#include <cmath> /* std::isfinite (<cmath> removes the C macro) */
#endif
#include <math.h>
#include <stdint.h>
typedef uint32_t pnt_k_u32;
typedef int32_t pnt_k_i32;
#if defined(__CUDACC__)
#define PNT_K_FN static inline __host__ __device__
#else
#define PNT_K_FN static inline
#endif
#define PNT_K_LOGF(x) logf(x)
#define PNT_K_FLOORF(x) floorf(x)
#define PNT_K_NEXT_UP(x) nextafterf((x), INFINITY)
#ifdef __cplusplus
#define PNT_K_ISFINITE(x) std::isfinite(x)
#else
#define PNT_K_ISFINITE(x) isfinite(x)
#endif
#endif

/* ---- Random stream ------------------------------------------------------
 * u_i = H(H(i ^ key0) ^ key1), H = Wellons' "triple32" mixer (a bijection
 * on 32 bits), i the stream's counter; the float is the top 24 bits times
 * 2^-24, uniform in [0, 1). */
#define PNT_K_HASH_MUL1 0xed5ad4bbu
#define PNT_K_HASH_MUL2 0xac4c1b51u
#define PNT_K_HASH_MUL3 0x31848babu
#define PNT_K_HASH_SHIFT1 17
#define PNT_K_HASH_SHIFT2 11
#define PNT_K_HASH_SHIFT3 15
#define PNT_K_HASH_SHIFT4 14
#define PNT_K_FLOAT_BITS_SHIFT 8   /* 32 - 24 */
#define PNT_K_FLOAT_SCALE 0x1p-24f

PNT_K_FN pnt_k_u32 pnt_k_hash32(pnt_k_u32 x) {
  x ^= x >> PNT_K_HASH_SHIFT1;
  x *= PNT_K_HASH_MUL1;
  x ^= x >> PNT_K_HASH_SHIFT2;
  x *= PNT_K_HASH_MUL2;
  x ^= x >> PNT_K_HASH_SHIFT3;
  x *= PNT_K_HASH_MUL3;
  x ^= x >> PNT_K_HASH_SHIFT4;
  return x;
}

/* The stream's bits at `counter` (the caller advances the counter). */
PNT_K_FN pnt_k_u32 pnt_k_rng_bits(pnt_k_u32 key0, pnt_k_u32 key1, pnt_k_u32 counter) {
  return pnt_k_hash32(pnt_k_hash32(counter ^ key0) ^ key1);
}

/* 32 random bits -> a float in [0, 1) on the 2^-24 lattice. */
PNT_K_FN float pnt_k_unit_float(pnt_k_u32 bits) {
  return (float)(bits >> PNT_K_FLOAT_BITS_SHIFT) * PNT_K_FLOAT_SCALE;
}

/* ---- Exponential step ---------------------------------------------------
 * The free path to the next tentative point at `rate`: -log(1 - u) / rate
 * (u in [0, 1), so the log is finite), and t + dt strictly greater than t
 * (a step that rounds to no move advances by one ulp, so a walk always
 * ends). */
PNT_K_FN float pnt_k_exp_step(float u, float rate) { return -PNT_K_LOGF(1.0f - u) / rate; }

PNT_K_FN float pnt_k_advance(float t, float dt) {
  const float next = t + dt;
  return next > t ? next : PNT_K_NEXT_UP(t);
}

/* ---- The lists: one entry per estimator, mode, free-flight method ------
 * X(ID, name): the entry's position is its id, PNT_K_EST_<ID> here and
 * PNT_ESTIMATOR_<ID> in pnt_trackers.h (likewise PNT_K_MODE_ /
 * PNT_MAJORANT_, PNT_K_FF_ / PNT_FREE_FLIGHT_); name is what the CLI, the
 * reports and the Python helpers call it. The enums, the name and parse
 * functions, the range checks, pnt-render's choices, the OpenCL kernels'
 * ids and (checked by python/tests/test_kernel_constants.py) the Mitsuba
 * helper's names all come from these lists. A new estimator is one entry
 * here plus its update function below and its loop in the trackers. */
#define PNT_K_ESTIMATORS(X)              \
  X(RATIO, "ratio")                      \
  X(TRACK_LENGTH, "track-length")        \
  X(RESIDUAL_RATIO, "residual-ratio")    \
  X(ADAPTIVE_RATIO, "adaptive-ratio")
#define PNT_K_MODES(X)                   \
  X(FIXED, "fixed")                      \
  X(CLAMPED, "clamped")                  \
  X(PROGRESSIVE, "progressive")
#define PNT_K_FREE_FLIGHTS(X)            \
  X(DELTA, "delta")                      \
  X(WEIGHTED_DELTA, "weighted-delta")

/* The test media's kinds (pnt_media.h: PNT_MEDIUM_<ID>, pnt_medium_kind_name). */
#define PNT_K_MEDIA(X)                   \
  X(CONSTANT, "constant")                \
  X(RAMP, "ramp")                        \
  X(GAUSSIANS, "gaussians")              \
  X(SINE, "sine")                        \
  X(VOXELS, "voxels")                    \
  X(CLOUD, "cloud")

#define PNT_K_EST_ID_(id, name) PNT_K_EST_##id,
#define PNT_K_MODE_ID_(id, name) PNT_K_MODE_##id,
#define PNT_K_FF_ID_(id, name) PNT_K_FF_##id,
#define PNT_K_MEDIUM_ID_(id, name) PNT_K_MEDIUM_##id,
enum pnt_k_estimator_id { PNT_K_ESTIMATORS(PNT_K_EST_ID_) PNT_K_EST_COUNT };
enum pnt_k_mode_id { PNT_K_MODES(PNT_K_MODE_ID_) PNT_K_MODE_COUNT };
enum pnt_k_free_flight_id { PNT_K_FREE_FLIGHTS(PNT_K_FF_ID_) PNT_K_FF_COUNT };
enum pnt_k_medium_id { PNT_K_MEDIA(PNT_K_MEDIUM_ID_) PNT_K_MEDIUM_COUNT };
#undef PNT_K_EST_ID_
#undef PNT_K_MODE_ID_
#undef PNT_K_FF_ID_
#undef PNT_K_MEDIUM_ID_

/* Host-side names (OpenCL C has no generic char pointers): the entry's
 * name, "unknown" outside the list; parse: the id of a name, -1 if none. */
#if !defined(__OPENCL_VERSION__)
PNT_K_FN int pnt_k_same_name(const char *a, const char *b) {
  while (*a && *a == *b) ++a, ++b;
  return *a == *b;
}
#define PNT_K_NAME_IF_(id, name) if (i-- == 0) return name;
#define PNT_K_NAMES_FN_(fn, parse, LIST, COUNT)                                   \
  PNT_K_FN const char *fn(int i) {                                                \
    LIST(PNT_K_NAME_IF_)                                                          \
    return "unknown";                                                             \
  }                                                                               \
  PNT_K_FN int parse(const char *name) {                                          \
    for (int i = 0; name && i < (int)(COUNT); ++i)                               \
      if (pnt_k_same_name(fn(i), name)) return i;                                 \
    return -1;                                                                    \
  }
PNT_K_NAMES_FN_(pnt_k_estimator_name, pnt_k_estimator_parse, PNT_K_ESTIMATORS, PNT_K_EST_COUNT)
PNT_K_NAMES_FN_(pnt_k_mode_name, pnt_k_mode_parse, PNT_K_MODES, PNT_K_MODE_COUNT)
PNT_K_NAMES_FN_(pnt_k_free_flight_name, pnt_k_free_flight_parse, PNT_K_FREE_FLIGHTS,
                PNT_K_FF_COUNT)
PNT_K_NAMES_FN_(pnt_k_medium_name, pnt_k_medium_parse, PNT_K_MEDIA, PNT_K_MEDIUM_COUNT)
#undef PNT_K_NAMES_FN_
#undef PNT_K_NAME_IF_
#endif

/* ---- Defaults ------------------------------------------------------------
 * Residual ratio tracking's default control density is
 * PNT_K_RESIDUAL_CONTROL x the segment majorant; the adaptive-ratio floor
 * default is f = 0.1 in lambda = max(m - mu, f m). */
#define PNT_K_RESIDUAL_CONTROL 0.5f
#define PNT_K_ADAPTIVE_FLOOR 0.1f

/* ---- Ray validity --------------------------------------------------------
 * A ray every tracker accepts: finite origin and direction, a finite t_min,
 * a t_max that is not NaN and not below t_min (+inf allowed). The core's
 * segment iterator applies the same rule (pnt_traversal.h). */
PNT_K_FN int pnt_k_ray_valid(float ox, float oy, float oz, float dx, float dy, float dz,
                             float t_min, float t_max) {
  return PNT_K_ISFINITE(ox) && PNT_K_ISFINITE(oy) && PNT_K_ISFINITE(oz) &&
         PNT_K_ISFINITE(dx) && PNT_K_ISFINITE(dy) && PNT_K_ISFINITE(dz) &&
         PNT_K_ISFINITE(t_min) && !(t_max != t_max) && t_max >= t_min;
}

/* ---- Entry cell ----------------------------------------------------------
 * The cell of an axis a ray enters: f = (p - box_min) / (box_max -
 * box_min) x res at the clipped entry point p (the origin for an unbounded
 * start), clamped into [0, res - 1]; the walk then steps along the
 * direction (no nudge of the entry point). The core's DDA uses the same
 * rule in double (lib/traversal.c); the SIMD set-up calls the double
 * version, OpenCL the float one. */
PNT_K_FN pnt_k_i32 pnt_k_entry_cell(float f, pnt_k_i32 res) {
  return f <= 0.0f ? 0 : (f >= (float)res ? res - 1 : (pnt_k_i32)f);
}
#if !defined(__OPENCL_VERSION__)
PNT_K_FN pnt_k_i32 pnt_k_entry_cell_d(double f, pnt_k_i32 res) {
  return f <= 0.0 ? 0 : (f >= res ? res - 1 : (pnt_k_i32)f);
}
#endif

/* ---- Density sanitising --------------------------------------------------
 * A density the estimators can use: NaN or negative -> 0, +inf -> the
 * segment majorant, anything else as it is; `invalid` says the raw value
 * was one of those (every tracker counts it in counts.invalid). */
typedef struct pnt_k_density {
  float value;
  int invalid;
} pnt_k_density;

PNT_K_FN pnt_k_density pnt_k_sanitize(float raw, float majorant) {
  pnt_k_density d;
  d.value = raw;
  d.invalid = 0;
  if (!(raw >= 0.0f)) { /* NaN or negative */
    d.value = 0.0f;
    d.invalid = 1;
  } else if (raw == INFINITY) {
    d.value = majorant;
    d.invalid = 1;
  }
  return d;
}

/* The density an estimator uses in CLAMPED mode (and the value PROGRESSIVE
 * records through): min(value, majorant) of a sanitised value. */
PNT_K_FN float pnt_k_clamp_to(float value, float majorant) {
  return value > majorant ? majorant : value;
}

/* ---- The probe decision --------------------------------------------------
 * Discovery probes (pnt_tracker.probe_rate): a segment in a cell nothing
 * has observed yet gets a recorded-only evaluation with probability
 * p = min(1, rate / (1 + passes)^decay), decided by one draw u of the
 * probe stream (p = 1: no draw); the point is t0 + u' (t1 - t0) with a
 * second draw, kept inside the cell. The probability is computed once
 * per call by the host (double pow; OpenCL has no double). */
PNT_K_FN int pnt_k_probe_taken(float probability, float u) { return u < probability; }

#if !defined(__OPENCL_VERSION__)
/* The per-call probability on the host, to the bit the same in every
 * tracker: rate / (1 + passes)^decay in double, rounded once, capped at 1. */
PNT_K_FN float pnt_k_probe_probability(float rate, float decay, double passes) {
  const double p = (double)rate / pow(1.0 + passes, (double)decay);
  return p < 1.0 ? (float)p : 1.0f;
}
#endif

PNT_K_FN float pnt_k_probe_point(float t0, float t1, float u) {
  const float t = t0 + u * (t1 - t0);
  return t < t1 ? t : t0;
}

/* ---- Per-point estimator updates ----------------------------------------
 * One tentative point of a walk: the weight w after a point with density mu
 * (sanitised, clamped per mode) in a segment of majorant m. */

/* RATIO: rate m, w *= 1 - mu / m. */
PNT_K_FN float pnt_k_ratio_update(float w, float mu, float m) { return w * (1.0f - mu / m); }

/* TRACK_LENGTH (delta): a real collision when u m < mu (then w = 0). */
PNT_K_FN int pnt_k_track_length_collides(float u, float mu, float m) { return u * m < mu; }

/* RESIDUAL_RATIO with control c at rate r: w *= 1 - (mu - c) / r (and
 * exp(-c L) per segment, applied by the walk). */
PNT_K_FN float pnt_k_residual_update(float w, float mu, float c, float r) {
  return w * (1.0f - (mu - c) / r);
}
/* Its rate for control c in a segment of majorant m (default control). */
PNT_K_FN float pnt_k_residual_rate(float m, float c) { return m - c > c ? m - c : c; }

/* ADAPTIVE_RATIO: w *= (m - mu) / lambda at a point; the next rate is
 * lambda = max(m - mu, f m). */
PNT_K_FN float pnt_k_adaptive_update(float w, float mu, float m, float lambda) {
  return w * ((m - mu) / lambda);
}
PNT_K_FN float pnt_k_adaptive_rate(float m, float mu, float f) {
  return m - mu > f * m ? m - mu : f * m;
}

/* ---- Cloud noise --------------------------------------------------------
 * Gradient noise on the integer lattice: the corner (i, j, k) hashes to
 * h = H(i * A ^ j * B ^ k * C ^ seed) & 15, which picks one of 16
 * gradients (the 12 cube edge directions, the first four repeated, Perlin
 * 2002). Each gradient component is +1, -1 or 0: bit h of the POS / NEG
 * masks below. Corners are blended with the quintic fade. */
#define PNT_K_LATTICE_X 0x8da6b343u
#define PNT_K_LATTICE_Y 0xd8163841u
#define PNT_K_LATTICE_Z 0xcb1ab31fu
#define PNT_K_GRAD_POS_X 0x1055u
#define PNT_K_GRAD_NEG_X 0x20aau
#define PNT_K_GRAD_POS_Y 0x3503u
#define PNT_K_GRAD_NEG_Y 0xca0cu
#define PNT_K_GRAD_POS_Z 0x4330u
#define PNT_K_GRAD_NEG_Z 0x8cc0u

/* Gradient index of lattice corner (i, j, k). */
PNT_K_FN pnt_k_u32 pnt_k_lattice_index(pnt_k_i32 i, pnt_k_i32 j, pnt_k_i32 k, pnt_k_u32 seed) {
  const pnt_k_u32 h = ((pnt_k_u32)i * PNT_K_LATTICE_X) ^ ((pnt_k_u32)j * PNT_K_LATTICE_Y) ^
                      ((pnt_k_u32)k * PNT_K_LATTICE_Z) ^ seed;
  return pnt_k_hash32(h) & 15u;
}

/* Component of gradient h from its masks: +1, -1 or 0. */
PNT_K_FN float pnt_k_gradient(pnt_k_u32 pos, pnt_k_u32 neg, pnt_k_u32 h) {
  return (float)((pnt_k_i32)((pos >> h) & 1u) - (pnt_k_i32)((neg >> h) & 1u));
}

PNT_K_FN float pnt_k_fade(float f) { return f * f * f * (f * (f * 6.0f - 15.0f) + 10.0f); }

PNT_K_FN float pnt_k_lerp(float a, float b, float t) { return a + t * (b - a); }

/* floor(x) as a lattice index without undefined behaviour: values beyond
 * +-2^30 are clamped (the noise is meaningless there anyway: float spacing
 * exceeds one cell), NaN gives 0. */
PNT_K_FN pnt_k_i32 pnt_k_lattice_floor(float fl) {
  if (!(fl > -1073741824.0f)) return fl != fl ? 0 : -1073741824;
  if (!(fl < 1073741824.0f)) return 1073741824;
  return (pnt_k_i32)fl;
}

/* The noise at q (lattice units), value roughly in [-1, 1]; defined for
 * every float input (huge or non-finite q give a finite value). */
PNT_K_FN float pnt_k_noise(float qx, float qy, float qz, pnt_k_u32 seed) {
  const float flx = PNT_K_FLOORF(qx), fly = PNT_K_FLOORF(qy), flz = PNT_K_FLOORF(qz);
  const pnt_k_i32 ix = pnt_k_lattice_floor(flx), iy = pnt_k_lattice_floor(fly),
                  iz = pnt_k_lattice_floor(flz);
  /* Inf/NaN inputs: fraction 0 (a finite value, never NaN arithmetic). */
  const float fx = PNT_K_ISFINITE(qx) ? qx - flx : 0.0f;
  const float fy = PNT_K_ISFINITE(qy) ? qy - fly : 0.0f;
  const float fz = PNT_K_ISFINITE(qz) ? qz - flz : 0.0f;
  float corner[8];
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const pnt_k_u32 h = pnt_k_lattice_index(ix + dx, iy + dy, iz + dz, seed);
    corner[c] = pnt_k_gradient(PNT_K_GRAD_POS_X, PNT_K_GRAD_NEG_X, h) * (fx - (float)dx) +
                pnt_k_gradient(PNT_K_GRAD_POS_Y, PNT_K_GRAD_NEG_Y, h) * (fy - (float)dy) +
                pnt_k_gradient(PNT_K_GRAD_POS_Z, PNT_K_GRAD_NEG_Z, h) * (fz - (float)dz);
  }
  const float ux = pnt_k_fade(fx), uy = pnt_k_fade(fy), uz = pnt_k_fade(fz);
  const float x00 = pnt_k_lerp(corner[0], corner[1], ux);
  const float x10 = pnt_k_lerp(corner[2], corner[3], ux);
  const float x01 = pnt_k_lerp(corner[4], corner[5], ux);
  const float x11 = pnt_k_lerp(corner[6], corner[7], ux);
  return pnt_k_lerp(pnt_k_lerp(x00, x10, uy), pnt_k_lerp(x01, x11, uy), uz);
}

#endif /* PNT_KERNEL_H */
