/* SPDX-License-Identifier: Apache-2.0 */
/* media_density.c — the density formulas of every test medium (the ones the
 * SIMD and OpenCL trackers reimplement), the cloud noise, validation. */
#include "media_internal.h"

#include <pnt/pnt_kernel.h>

#include <math.h>
#include <string.h>

/* The 12 edge directions of a cube, the first four repeated (Perlin 2002),
 * so h & 15 picks one without a modulo. */
const float pnt_medium_gradients[16][3] = {
    {1, 1, 0},  {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1},  {-1, 0, 1},
    {1, 0, -1}, {-1, 0, -1}, {0, 1, 1}, {0, -1, 1},  {0, 1, -1}, {0, -1, -1},
    {1, 1, 0},  {-1, 1, 0}, {0, -1, 1}, {0, -1, -1}};

uint32_t pnt_medium_hash32(uint32_t x) { return pnt_k_hash32(x); }

/* The gradient at lattice corner i + (dx, dy, dz): shared by the float
 * cloud and its double-precision twin, so both see the same lattice. */
static const float *lattice_gradient(const int32_t i[3], int dx, int dy, int dz,
                                     uint32_t seed) {
  return pnt_medium_gradients[pnt_k_lattice_index(i[0] + dx, i[1] + dy, i[2] + dz, seed)];
}

/* floor(q) as a lattice index and the fraction q - floor(q) in double (the
 * cloud's double twin), defined for every input: at |floor(q)| >= 2^30,
 * +-Inf or NaN the index is pinned (NaN: 0) and the fraction is 0, the same
 * rule as the float noise's pnt_k_lattice_floor (pnt_kernel.h). */
static void lattice_cell_d(double q, int32_t *i, double *f) {
  const double fl = floor(q);
  if (fabs(fl) < 1073741824.0) {
    *i = (int32_t)fl;
    *f = q - fl;
    return;
  }
  *i = fl > 0.0 ? 1073741824 : (fl < 0.0 ? -1073741824 : 0);
  *f = 0.0;
}

/* The kernel header's noise (pnt_kernel.h): one definition for the scalar
 * code, the SIMD lanes and the OpenCL kernels. */
float pnt_medium_noise(const float q[3], uint32_t seed) {
  return pnt_k_noise(q[0], q[1], q[2], seed);
}

static float cloud_density(const pnt_medium *m, const float p[3]) {
  float q[3], e = 1.0f;
  for (int k = 0; k < 3; ++k) {
    const float size = m->box_max[k] - m->box_min[k];
    const float center = 0.5f * (m->box_min[k] + m->box_max[k]);
    const float r = 2.0f * (p[k] - center) / size;
    e -= r * r;
    q[k] = m->cloud_frequency * (p[k] - m->box_min[k]);
  }
  float fbm = 0.0f, amplitude = 1.0f;
  for (uint32_t o = 0; o < m->cloud_octaves; ++o) {
    fbm += amplitude * pnt_medium_noise(q, m->cloud_seed + o);
    amplitude *= 0.5f;
    q[0] *= 2.0f;
    q[1] *= 2.0f;
    q[2] *= 2.0f;
  }
  const float d = e - m->cloud_threshold + m->cloud_noise_amplitude * fbm;
  return d > 0.0f ? m->cloud_scale * d : 0.0f;
}

/* Trilinear interpolation of the nodes (float, the tracker's formula). */
static float voxel_density(const pnt_medium *m, const float p[3]) {
  const uint32_t *n = m->voxel_res;
  uint32_t i[3];
  float f[3];
  for (int k = 0; k < 3; ++k) {
    const float g = (p[k] - m->box_min[k]) / (m->box_max[k] - m->box_min[k]) *
                    (float)(n[k] - 1u);
    float fl = floorf(g);
    if (fl < 0.0f) fl = 0.0f;
    if (fl > (float)(n[k] - 2u)) fl = (float)(n[k] - 2u);
    i[k] = (uint32_t)fl;
    f[k] = g - fl;
  }
  const float *v = m->voxels;
  const size_t sx = 1, sy = n[0], sz = (size_t)n[0] * n[1];
  const size_t b = i[0] + sy * i[1] + sz * i[2];
  float x00 = pnt_k_lerp(v[b], v[b + sx], f[0]);
  float x10 = pnt_k_lerp(v[b + sy], v[b + sy + sx], f[0]);
  float x01 = pnt_k_lerp(v[b + sz], v[b + sz + sx], f[0]);
  float x11 = pnt_k_lerp(v[b + sz + sy], v[b + sz + sy + sx], f[0]);
  return pnt_k_lerp(pnt_k_lerp(x00, x10, f[1]), pnt_k_lerp(x01, x11, f[1]), f[2]);
}

float pnt_medium_density(const pnt_medium *m, const float p[3]) {
  for (int k = 0; k < 3; ++k)
    if (!(p[k] >= m->box_min[k] && p[k] <= m->box_max[k])) return 0.0f;
  switch (m->kind) {
  case PNT_MEDIUM_CONSTANT:
    return m->constant;
  case PNT_MEDIUM_RAMP: {
    float v = m->ramp_base;
    for (int k = 0; k < 3; ++k) v += m->ramp_gradient[k] * (p[k] - m->box_min[k]);
    return v > 0.0f ? v : 0.0f; /* only rounding can make it negative */
  }
  case PNT_MEDIUM_GAUSSIANS: {
    float v = 0.0f;
    for (uint32_t j = 0; j < m->gaussian_count; ++j) {
      const pnt_gaussian *g = &m->gaussians[j];
      float r2 = 0.0f;
      for (int k = 0; k < 3; ++k) {
        const float x = p[k] - g->center[k];
        r2 += x * x;
      }
      v += g->amplitude * expf(-r2 / (2.0f * g->sigma * g->sigma));
    }
    return v;
  }
  case PNT_MEDIUM_SINE: {
    float phase = m->sine_phase;
    for (int k = 0; k < 3; ++k) phase += m->sine_wavevector[k] * p[k];
    const float v = m->sine_mean + m->sine_amplitude * sinf(phase);
    return v > 0.0f ? v : 0.0f;
  }
  case PNT_MEDIUM_VOXELS:
    return voxel_density(m, p);
  case PNT_MEDIUM_CLOUD:
    return cloud_density(m, p);
  }
  return 0.0f;
}

float pnt_medium_density_fn(void *user, const float p[3]) {
  return pnt_medium_density((const pnt_medium *)user, p);
}

double pnt_medium_voxel_at(const pnt_medium *m, double gx, double gy, double gz) {
  const uint32_t *n = m->voxel_res;
  const double g[3] = {gx, gy, gz};
  uint32_t i[3];
  double f[3];
  for (int k = 0; k < 3; ++k) {
    double fl = floor(g[k]);
    if (fl < 0.0) fl = 0.0;
    if (fl > (double)(n[k] - 2u)) fl = (double)(n[k] - 2u);
    i[k] = (uint32_t)fl;
    f[k] = g[k] - fl;
  }
  const float *v = m->voxels;
  const size_t sy = n[0], sz = (size_t)n[0] * n[1];
  const size_t b = i[0] + sy * i[1] + sz * i[2];
  double c[8];
  for (int q = 0; q < 8; ++q)
    c[q] = v[b + (size_t)(q & 1) + sy * (size_t)((q >> 1) & 1) + sz * (size_t)((q >> 2) & 1)];
  double x00 = c[0] + f[0] * (c[1] - c[0]), x10 = c[2] + f[0] * (c[3] - c[2]);
  double x01 = c[4] + f[0] * (c[5] - c[4]), x11 = c[6] + f[0] * (c[7] - c[6]);
  double y0 = x00 + f[1] * (x10 - x00), y1 = x01 + f[1] * (x11 - x01);
  return y0 + f[2] * (y1 - y0);
}

static int finite3(const float v[3]) {
  return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static pnt_status validate_cloud_lattice(const pnt_medium *m);

pnt_status pnt_medium_validate(const pnt_medium *m) {
  if (!m) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "medium is NULL");
  if (!finite3(m->box_min) || !finite3(m->box_max))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "medium box is not finite");
  for (int k = 0; k < 3; ++k)
    if (!(m->box_min[k] < m->box_max[k]))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "medium box is empty");
  switch (m->kind) {
  case PNT_MEDIUM_CONSTANT:
    if (!(m->constant >= 0.0f && isfinite(m->constant)))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "constant must be finite and >= 0");
    return PNT_OK;
  case PNT_MEDIUM_RAMP: {
    if (!isfinite(m->ramp_base) || !finite3(m->ramp_gradient))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "ramp is not finite");
    /* minimum over the box is at the corner picking the low side of every
     * positive gradient component */
    double lowest = m->ramp_base;
    for (int k = 0; k < 3; ++k)
      if (m->ramp_gradient[k] < 0.0f)
        lowest += (double)m->ramp_gradient[k] * (m->box_max[k] - m->box_min[k]);
    if (lowest < 0.0)
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "ramp is negative somewhere in its box");
    return PNT_OK;
  }
  case PNT_MEDIUM_GAUSSIANS:
    if (m->gaussian_count > PNT_MEDIUM_MAX_GAUSSIANS)
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "too many gaussians");
    for (uint32_t j = 0; j < m->gaussian_count; ++j) {
      const pnt_gaussian *g = &m->gaussians[j];
      if (!finite3(g->center) || !(g->sigma > 0.0f && isfinite(g->sigma)) ||
          !(g->amplitude >= 0.0f && isfinite(g->amplitude)))
        return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                              "gaussian needs finite center, sigma > 0, amplitude >= 0");
    }
    return PNT_OK;
  case PNT_MEDIUM_SINE:
    if (!isfinite(m->sine_mean) || !isfinite(m->sine_amplitude) ||
        !finite3(m->sine_wavevector) || !isfinite(m->sine_phase))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "sine is not finite");
    if (m->sine_mean < fabsf(m->sine_amplitude))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "sine needs mean >= |amplitude|");
    return PNT_OK;
  case PNT_MEDIUM_VOXELS: {
    if (!m->voxels) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "voxels is NULL");
    uint64_t count = 1;
    for (int k = 0; k < 3; ++k) {
      if (m->voxel_res[k] < 2u || m->voxel_res[k] > 4096u)
        return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "voxel_res must be in 2..4096");
      count *= m->voxel_res[k];
    }
    if (count > (1ull << 30))
      return pnt_fail(PNT_ERROR_TOO_LARGE, "too many voxels");
    for (uint64_t i = 0; i < count; ++i)
      if (!(m->voxels[i] >= 0.0f && isfinite(m->voxels[i])))
        return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "voxel values must be finite and >= 0");
    return PNT_OK;
  }
  case PNT_MEDIUM_CLOUD:
    if (!(m->cloud_scale >= 0.0f && isfinite(m->cloud_scale)) ||
        !(m->cloud_frequency > 0.0f && isfinite(m->cloud_frequency)) ||
        !isfinite(m->cloud_threshold) || !isfinite(m->cloud_noise_amplitude))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                            "cloud needs scale >= 0, frequency > 0, finite parameters");
    if (m->cloud_octaves < 1u || m->cloud_octaves > 12u)
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "cloud octaves must be 1..12");
    return validate_cloud_lattice(m);
  }
  return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "unknown medium kind");
}

/* The finest octave's lattice coordinate must stay below 2^22 inside the
 * box: beyond it a float has (almost) no fraction left, the noise is zero
 * at every lattice point and the cloud is meaningless. */
static pnt_status validate_cloud_lattice(const pnt_medium *m) {
  double extent = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double e = (double)m->box_max[k] - (double)m->box_min[k];
    extent = e > extent ? e : extent;
  }
  const double finest = (double)m->cloud_frequency * extent *
                        ldexp(1.0, (int)m->cloud_octaves - 1);
  if (!(finest <= 4194304.0))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                          "cloud frequency too large for its box: frequency x box size x "
                          "2^(octaves-1) must be <= 2^22 (float noise has no detail beyond)");
  return PNT_OK;
}

const char *pnt_medium_kind_name(pnt_medium_kind kind) {
  switch (kind) {
  case PNT_MEDIUM_CONSTANT: return "constant";
  case PNT_MEDIUM_RAMP: return "ramp";
  case PNT_MEDIUM_GAUSSIANS: return "gaussians";
  case PNT_MEDIUM_SINE: return "sine";
  case PNT_MEDIUM_VOXELS: return "voxels";
  case PNT_MEDIUM_CLOUD: return "cloud";
  }
  return "unknown";
}

/* ---- Double-precision twin of the cloud, for the quadrature reference ----
 * Same lattice hashing and gradients; only the arithmetic is double, so the
 * reference integrand is smooth at the scale of float rounding. */

static double fade_d(double f) { return f * f * f * (f * (f * 6.0 - 15.0) + 10.0); }

static double noise_d(const double q[3], uint32_t seed) {
  int32_t i[3];
  double f[3], u[3];
  for (int k = 0; k < 3; ++k) {
    lattice_cell_d(q[k], &i[k], &f[k]);
    u[k] = fade_d(f[k]);
  }
  double corner[8];
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const float *g = lattice_gradient(i, dx, dy, dz, seed);
    corner[c] = g[0] * (f[0] - dx) + g[1] * (f[1] - dy) + g[2] * (f[2] - dz);
  }
  double x00 = corner[0] + u[0] * (corner[1] - corner[0]);
  double x10 = corner[2] + u[0] * (corner[3] - corner[2]);
  double x01 = corner[4] + u[0] * (corner[5] - corner[4]);
  double x11 = corner[6] + u[0] * (corner[7] - corner[6]);
  double y0 = x00 + u[1] * (x10 - x00), y1 = x01 + u[1] * (x11 - x01);
  return y0 + u[2] * (y1 - y0);
}

double pnt_medium_cloud_at(const pnt_medium *m, const double p[3]) {
  double q[3], e = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (!(p[k] >= m->box_min[k] && p[k] <= m->box_max[k])) return 0.0;
    const double size = (double)m->box_max[k] - m->box_min[k];
    const double center = 0.5 * ((double)m->box_min[k] + m->box_max[k]);
    const double r = 2.0 * (p[k] - center) / size;
    e -= r * r;
    q[k] = (double)m->cloud_frequency * (p[k] - m->box_min[k]);
  }
  double fbm = 0.0, amplitude = 1.0;
  for (uint32_t o = 0; o < m->cloud_octaves; ++o) {
    fbm += amplitude * noise_d(q, m->cloud_seed + o);
    amplitude *= 0.5;
    q[0] *= 2.0;
    q[1] *= 2.0;
    q[2] *= 2.0;
  }
  const double d = e - m->cloud_threshold + (double)m->cloud_noise_amplitude * fbm;
  return d > 0.0 ? m->cloud_scale * d : 0.0;
}
