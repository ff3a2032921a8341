/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_media.h — test media with exact answers, for every tracker of pnt.
 *
 * Each medium is a density mu(p) >= 0 on a closed support box (0 outside),
 * with
 *   - pnt_medium_density        the density (float, the formula the scalar,
 *                               SIMD and OpenCL trackers all evaluate),
 *   - pnt_medium_optical_depth  int mu along a ray segment: closed form where
 *                               one exists, else adaptive Gauss-Kronrod,
 *   - pnt_medium_clamped_depth  int min(mu, cap) (the CLAMPED medium's
 *                               depth): closed form or quadrature,
 *   - pnt_medium_box_max        max of mu over a box (oracle majorants):
 *                               exact, a tight guaranteed bound, or, for the
 *                               cloud, only an estimate (nobody knows it).
 * Every answer says how it was obtained (pnt_medium_accuracy).
 *
 * The kinds and their formulas (p = point, b = box_min, all float):
 *   CONSTANT   mu = constant
 *   RAMP       mu = ramp_base + dot(ramp_gradient, p - b)   (>= 0 on the box)
 *   GAUSSIANS  mu = sum_j a_j exp(-|p - c_j|^2 / (2 s_j^2))
 *              (line integral through erf/erfc, closed form)
 *   SINE       mu = sine_mean + sine_amplitude * sin(dot(k, p) + phase),
 *              sine_mean >= |sine_amplitude|  (one plane wave: exact max
 *              over a box and exact clamped integral)
 *   VOXELS     node values v[x + nx (y + ny z)] on an nx x ny x nz lattice
 *              whose corner nodes sit on the box corners; mu = trilinear
 *              interpolation. Along a ray it is cubic in t inside a lattice
 *              cell, so 2-point Gauss-Legendre per piece is exact.
 *   CLOUD      q = cloud_frequency * (p - b);
 *              fbm = sum_{o < octaves} 0.5^o noise(2^o q, seed + o);
 *              e = 1 - |2 (p - center) / size|^2   (ellipsoid envelope)
 *              mu = cloud_scale * max(0, e - cloud_threshold
 *                                        + cloud_noise_amplitude * fbm).
 *              noise = gradient noise with hashed lattice gradients:
 *                i = floor(q) (int32, pinned to +-2^30 outside it; f = 0 for
 *                non-finite q), f = q - i, fade(f) = f^3 (f (6f - 15) + 10);
 *                for each corner (dx,dy,dz) in {0,1}^3:
 *                  h = pnt_medium_hash32((uint32)(ix+dx) * 0x8da6b343
 *                       ^ (uint32)(iy+dy) * 0xd8163841
 *                       ^ (uint32)(iz+dz) * 0xcb1ab31f ^ seed_octave);
 *                  g = pnt_medium_gradients[h & 15];
 *                  value = dot(g, f - (dx,dy,dz));
 *                trilinear blend of the 8 values with fade(f) weights.
 *              32-bit integer operations and a 16-entry table only: ports
 *              to OpenCL C and SIMD lanes. Its maximum is not known.
 */
#ifndef PNT_MEDIA_H
#define PNT_MEDIA_H

#include <pnt/pnt.h>
#include <pnt/pnt_kernel.h>

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The kinds (ids and names: PNT_K_MEDIA in pnt_kernel.h). */
#define PNT_MEDIUM_ID_(id, name) PNT_MEDIUM_##id = PNT_K_MEDIUM_##id,
typedef enum pnt_medium_kind { PNT_K_MEDIA(PNT_MEDIUM_ID_) } pnt_medium_kind;
#undef PNT_MEDIUM_ID_

#define PNT_MEDIUM_MAX_GAUSSIANS 16

typedef struct pnt_gaussian {
  float center[3];
  float sigma;     /* > 0 */
  float amplitude; /* >= 0 */
} pnt_gaussian;

/* A plain struct (no pointers but `voxels`), so a device can copy it. Fill
 * only the fields of its kind; the others are ignored. */
typedef struct pnt_medium {
  pnt_medium_kind kind;
  float box_min[3]; /* support; density 0 outside the closed box */
  float box_max[3];
  /* CONSTANT */
  float constant;
  /* RAMP */
  float ramp_base;
  float ramp_gradient[3];
  /* GAUSSIANS */
  uint32_t gaussian_count;
  pnt_gaussian gaussians[PNT_MEDIUM_MAX_GAUSSIANS];
  /* SINE */
  float sine_mean;
  float sine_amplitude;
  float sine_wavevector[3];
  float sine_phase;
  /* VOXELS: the caller owns the array (nx*ny*nz floats >= 0, finite) */
  const float *voxels;
  uint32_t voxel_res[3]; /* nodes per axis, >= 2 */
  /* CLOUD */
  float cloud_scale;
  float cloud_frequency; /* > 0; validate: frequency x largest box side x
                            2^(octaves-1) <= 2^22 (finer is float noise) */
  float cloud_threshold;
  float cloud_noise_amplitude;
  uint32_t cloud_octaves; /* 1..12 */
  uint32_t cloud_seed;
} pnt_medium;

/* How an answer was obtained. */
typedef enum pnt_medium_accuracy {
  PNT_MEDIUM_EXACT = 0,      /* closed form (double precision)               */
  PNT_MEDIUM_QUADRATURE = 1, /* adaptive Gauss-Kronrod (7/15) of the
                               formula in double precision, relative
                               tolerance 1e-10 (cloud 1e-8)                  */
  PNT_MEDIUM_BOUND = 2,      /* branch and bound: >= the true maximum and
                               within 1e-6 relative + 1e-7 of it             */
  PNT_MEDIUM_ESTIMATE = 3    /* dense sampling: NOT a bound (cloud maximum)  */
} pnt_medium_accuracy;

/* The gradient table of the cloud noise (12 cube edge directions, 4
 * repeated), and the integer mixer (Wellons' triple32, the same as
 * pnt_rng_hash32 in pnt_trackers.h). */
extern PNT_API const float pnt_medium_gradients[16][3];
PNT_API uint32_t pnt_medium_hash32(uint32_t x);

/* Gradient noise of the cloud at q (roughly in [-1, 1]). */
PNT_API float pnt_medium_noise(const float q[3], uint32_t seed);

/* PNT_OK or INVALID_ARGUMENT (message in pnt_last_error_message()). */
PNT_API pnt_status pnt_medium_validate(const pnt_medium *medium);

/* The density at p (0 outside the support box). No checks: validate once. */
PNT_API float pnt_medium_density(const pnt_medium *medium, const float p[3]);

/* The same with the black-box callback signature of pnt_trackers.h
 * (user = const pnt_medium *). */
PNT_API float pnt_medium_density_fn(void *user, const float p[3]);

/* int_{t0}^{t1} mu(origin + t direction) dt (the support box clips it).
 * how (may be NULL) gets EXACT or QUADRATURE.
 * Errors: INVALID_ARGUMENT (medium, NULL, NaN/Inf, t1 < t0). */
PNT_API pnt_status pnt_medium_optical_depth(const pnt_medium *medium,
                                            const float origin[3],
                                            const float direction[3],
                                            double t0, double t1, double *tau,
                                            pnt_medium_accuracy *how);

/* int_{t0}^{t1} min(mu, cap) dt, cap >= 0: closed form for CONSTANT, RAMP
 * and SINE, quadrature for the others. */
PNT_API pnt_status pnt_medium_clamped_depth(const pnt_medium *medium,
                                            const float origin[3],
                                            const float direction[3],
                                            double t0, double t1, double cap,
                                            double *tau,
                                            pnt_medium_accuracy *how);

/* The optical depth of the medium clamped by a majorant grid,
 * sum over the ray's pnt segments of int min(mu, segment majorant): what a
 * CLAMPED or PROGRESSIVE pass estimates. how = the worst accuracy used. */
PNT_API pnt_status pnt_medium_grid_clamped_depth(
    const pnt_medium *medium, const pnt_grid *grid, const float origin[3],
    const float direction[3], float t_min, float t_max, double *tau,
    pnt_medium_accuracy *how);

/* max of mu over the closed box [lo, hi] intersected with the support (0 if
 * they do not overlap). EXACT for CONSTANT, RAMP, SINE, VOXELS and a single
 * Gaussian, BOUND for sums of Gaussians, ESTIMATE (dense sampling, 9^3
 * points plus corners) for CLOUD. */
PNT_API pnt_status pnt_medium_box_max(const pnt_medium *medium,
                                      const float lo[3], const float hi[3],
                                      float *max, pnt_medium_accuracy *how);

/* Oracle majorants: every cell of the grid gets
 * max(floor, box_max(cell) * (1 + relative_margin)); the margin covers
 * float rounding of the density (1e-5 is plenty). how = worst accuracy
 * (ESTIMATE for the cloud: then it is not an oracle). */
PNT_API pnt_status pnt_medium_fill_oracle_grid(const pnt_medium *medium,
                                               pnt_grid *grid,
                                               float relative_margin,
                                               float floor,
                                               pnt_medium_accuracy *how);

/* ---- The standard test set (unit box [0,1]^3), shared by all adapters -- */
#define PNT_MEDIUM_STANDARD_COUNT 6
/* nodes of the standard voxel medium: 17^3 */
#define PNT_MEDIUM_STANDARD_VOXEL_RES 17u
#define PNT_MEDIUM_STANDARD_VOXEL_COUNT (17u * 17u * 17u)

/* Medium `index` (0 constant, 1 ramp, 2 gaussians, 3 sine, 4 voxels,
 * 5 cloud). The voxel medium points into voxel_storage
 * (PNT_MEDIUM_STANDARD_VOXEL_COUNT floats, caller-owned; may be NULL for the
 * others). Errors: INVALID_ARGUMENT (index, NULL). */
PNT_API pnt_status pnt_medium_standard(uint32_t index, pnt_medium *out,
                                      float *voxel_storage);
/* "constant", "ramp", "gaussians", "sine", "voxels", "cloud". */
PNT_API const char *pnt_medium_kind_name(pnt_medium_kind kind);

/* ---- The hard test set (unit box): features far smaller than a majorant
 * cell and far above the initial majorant. Exact optical depths (VOXELS,
 * GAUSSIANS). -------------------------------------------------------------- */
#define PNT_MEDIUM_HARD_COUNT 3
#define PNT_MEDIUM_HARD_SHELL_RES 65u
#define PNT_MEDIUM_HARD_CORE_RES 33u
#define PNT_MEDIUM_HARD_VOXEL_COUNT (65u * 65u * 65u)

/* Medium `index`: 0 "shell" (a thin dense spherical shell, radius 0.3,
 * about 1/32 thick, density 40), 1 "peaks" (six Gaussians, sigma 0.008,
 * height 400, centred on corners, edges and faces of the 8^3 and 16^3 cell
 * lattices), 2 "core" (exactly empty except a cube of side 1/8 around
 * (0.5625, 0.4375, 0.5), density up to 30). Shell and core point into
 * voxel_storage (PNT_MEDIUM_HARD_VOXEL_COUNT floats, caller-owned; may be NULL
 * for peaks). Errors: INVALID_ARGUMENT (index, NULL). */
PNT_API pnt_status pnt_medium_hard(uint32_t index, pnt_medium *out,
                                  float *voxel_storage);
/* "shell", "peaks", "core", "unknown". */
PNT_API const char *pnt_medium_hard_name(uint32_t index);
/* The k-th feature point of hard medium `index` (a point of the shell, a
 * peak centre, the core centre): test rays aimed through features. */
PNT_API void pnt_medium_hard_feature(uint32_t index, uint32_t k, float point[3]);

#ifdef __cplusplus
}
#endif

#endif /* PNT_MEDIA_H */
