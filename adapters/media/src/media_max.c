/* SPDX-License-Identifier: Apache-2.0 */
/* media_max.c — the maximum of a medium over a box (the oracle majorant of
 * a grid cell): exact for the simple kinds, branch and bound for sums of
 * Gaussians, a dense-sampling estimate for the cloud. */
#include "media_internal.h"

#include <math.h>
#include <stdlib.h>

#define PI_D 3.14159265358979323846

/* max of sin over [x, y]. */
static double max_sin(double x, double y) {
  if (y - x >= 2.0 * PI_D) return 1.0;
  const double peak = PI_D / 2.0 + 2.0 * PI_D * ceil((x - PI_D / 2.0) / (2.0 * PI_D));
  if (peak <= y) return 1.0;
  return fmax(sin(x), sin(y));
}

static double sine_max(const pnt_medium *m, const double lo[3], const double hi[3]) {
  double x = m->sine_phase, y = m->sine_phase;
  for (int k = 0; k < 3; ++k) {
    const double a = m->sine_wavevector[k] * lo[k], b = m->sine_wavevector[k] * hi[k];
    x += fmin(a, b);
    y += fmax(a, b);
  }
  double A = m->sine_amplitude;
  if (A < 0.0) { /* A sin t = |A| sin(t + pi) */
    A = -A;
    x += PI_D;
    y += PI_D;
  }
  return m->sine_mean + A * max_sin(x, y);
}

/* Squared distance from a point to a box. */
static double box_distance2(const double lo[3], const double hi[3], const float c[3]) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double x = c[k] < lo[k] ? lo[k] - c[k] : (c[k] > hi[k] ? c[k] - hi[k] : 0.0);
    d2 += x * x;
  }
  return d2;
}

static double gaussian_value(const pnt_medium *m, const double p[3]) {
  double v = 0.0;
  for (uint32_t j = 0; j < m->gaussian_count; ++j) {
    const pnt_gaussian *g = &m->gaussians[j];
    double r2 = 0.0;
    for (int k = 0; k < 3; ++k) r2 += (p[k] - g->center[k]) * (p[k] - g->center[k]);
    v += g->amplitude * exp(-r2 / (2.0 * (double)g->sigma * g->sigma));
  }
  return v;
}

/* Sum over Gaussians of each one's maximum on the box: an upper bound. */
static double gaussian_upper(const pnt_medium *m, const double lo[3], const double hi[3]) {
  double v = 0.0;
  for (uint32_t j = 0; j < m->gaussian_count; ++j) {
    const pnt_gaussian *g = &m->gaussians[j];
    v += g->amplitude * exp(-box_distance2(lo, hi, g->center) /
                            (2.0 * (double)g->sigma * g->sigma));
  }
  return v;
}

/* Raises *best with the sum evaluated at the box centre and at each
 * Gaussian's closest point of the box (lower bounds of the maximum). */
static void gaussian_lower(const pnt_medium *m, const double lo[3], const double hi[3],
                           double *best) {
  double p[3];
  for (int k = 0; k < 3; ++k) p[k] = 0.5 * (lo[k] + hi[k]);
  *best = fmax(*best, gaussian_value(m, p));
  for (uint32_t j = 0; j < m->gaussian_count; ++j) {
    for (int k = 0; k < 3; ++k)
      p[k] = fmin(fmax((double)m->gaussians[j].center[k], lo[k]), hi[k]);
    *best = fmax(*best, gaussian_value(m, p));
  }
  /* corners: where the tails are convex the maximum is at one of them */
  for (int c = 0; c < 8; ++c) {
    for (int k = 0; k < 3; ++k) p[k] = (c >> k) & 1 ? hi[k] : lo[k];
    *best = fmax(*best, gaussian_value(m, p));
  }
}

/* phi(u) = (u - 1) exp(-u/2), u = |p - c|^2 / s^2: the largest Hessian
 * eigenvalue of a Gaussian is (a / s^2) max(phi(u), -exp(-u/2)); phi peaks
 * at u = 3. Largest value of max(phi, 0) over [u_lo, u_hi]. */
static double phi_max(double u_lo, double u_hi) {
  if (u_hi <= 1.0) return 0.0;
  double u = u_hi < 3.0 ? u_hi : (u_lo > 3.0 ? u_lo : 3.0);
  return (u - 1.0) * exp(-0.5 * u);
}

/* Second-order upper bound on the box: f(c) + sum_k |df/dx_k(c)| h_k +
 * (K/2) |h|^2 with K >= the largest Hessian eigenvalue of the sum anywhere
 * in the box. Its gap to the maximum shrinks like h^2 near the maximiser,
 * so branch and bound needs few boxes. */
static double gaussian_upper2(const pnt_medium *m, const double lo[3], const double hi[3]) {
  double c[3], h[3], grad[3] = {0, 0, 0}, f = 0.0, K = 0.0, h2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    c[k] = 0.5 * (lo[k] + hi[k]);
    h[k] = 0.5 * (hi[k] - lo[k]);
    h2 += h[k] * h[k];
  }
  for (uint32_t j = 0; j < m->gaussian_count; ++j) {
    const pnt_gaussian *g = &m->gaussians[j];
    const double s2 = (double)g->sigma * g->sigma;
    double r2 = 0.0, far2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double r = c[k] - g->center[k];
      r2 += r * r;
      const double far = fmax(fabs(lo[k] - g->center[k]), fabs(hi[k] - g->center[k]));
      far2 += far * far;
    }
    const double v = g->amplitude * exp(-r2 / (2.0 * s2));
    f += v;
    for (int k = 0; k < 3; ++k) grad[k] += -v * (c[k] - g->center[k]) / s2;
    K += g->amplitude / s2 * phi_max(box_distance2(lo, hi, g->center) / s2, far2 / s2);
  }
  return f + fabs(grad[0]) * h[0] + fabs(grad[1]) * h[1] + fabs(grad[2]) * h[2] + 0.5 * K * h2;
}

#define BB_REL_TOL 1e-6
#define BB_ABS_TOL 1e-7
#define BB_STACK 256
#define BB_BUDGET 200000

/* Branch and bound: returns a value >= the maximum, within BB_REL_TOL
 * relative + BB_ABS_TOL absolute of it (or, if the budget runs out, the
 * largest open upper bound). */
static double gaussian_max(const pnt_medium *m, const double lo[3], const double hi[3]) {
  double best = 0.0;
  gaussian_lower(m, lo, hi, &best);
  double stack[BB_STACK][6];
  int top = 0;
  for (int k = 0; k < 3; ++k) {
    stack[0][k] = lo[k];
    stack[0][3 + k] = hi[k];
  }
  top = 1;
  double unresolved = 0.0; /* upper bounds of boxes given up on */
  long budget = BB_BUDGET;
  while (top > 0) {
    double *b = stack[--top];
    double blo[3] = {b[0], b[1], b[2]}, bhi[3] = {b[3], b[4], b[5]};
    const double ub = fmin(gaussian_upper(m, blo, bhi), gaussian_upper2(m, blo, bhi));
    if (ub <= best * (1.0 + BB_REL_TOL) + BB_ABS_TOL) continue;
    gaussian_lower(m, blo, bhi, &best);
    if (ub <= best * (1.0 + BB_REL_TOL) + BB_ABS_TOL) continue;
    if (--budget <= 0 || top + 2 > BB_STACK) {
      unresolved = fmax(unresolved, ub);
      continue;
    }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (bhi[k] - blo[k] > bhi[axis] - blo[axis]) axis = k;
    const double mid = 0.5 * (blo[axis] + bhi[axis]);
    if (!(mid > blo[axis] && mid < bhi[axis])) { /* cannot split further */
      unresolved = fmax(unresolved, ub);
      continue;
    }
    double *c0 = stack[top++], *c1 = stack[top++];
    for (int k = 0; k < 3; ++k) {
      c0[k] = c1[k] = blo[k];
      c0[3 + k] = c1[3 + k] = bhi[k];
    }
    c0[3 + axis] = mid;
    c1[axis] = mid;
  }
  return fmax(best * (1.0 + BB_REL_TOL) + BB_ABS_TOL, unresolved);
}

/* Trilinear interpolation is multilinear: on each piece of the box inside
 * one lattice cell its maximum is at a corner of that piece, so the
 * candidates per axis are the box bounds and the lattice planes between. */
static double voxel_max(const pnt_medium *m, const double lo[3], const double hi[3]) {
  double *cand[3];
  int count[3];
  double result = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double s = (double)(m->voxel_res[k] - 1u) / ((double)m->box_max[k] - m->box_min[k]);
    const double glo = (lo[k] - m->box_min[k]) * s, ghi = (hi[k] - m->box_min[k]) * s;
    const long first = (long)floor(glo) + 1, last = (long)ceil(ghi) - 1;
    const long inner = last >= first ? last - first + 1 : 0;
    cand[k] = (double *)malloc(sizeof(double) * (size_t)(inner + 2));
    if (!cand[k]) {
      for (int j = 0; j < k; ++j) free(cand[j]);
      return -1.0;
    }
    int n = 0;
    cand[k][n++] = glo;
    for (long i = first; i <= last; ++i) cand[k][n++] = (double)i;
    cand[k][n++] = ghi;
    count[k] = n;
  }
  for (int z = 0; z < count[2]; ++z)
    for (int y = 0; y < count[1]; ++y)
      for (int x = 0; x < count[0]; ++x)
        result = fmax(result, pnt_medium_voxel_at(m, cand[0][x], cand[1][y], cand[2][z]));
  for (int k = 0; k < 3; ++k) free(cand[k]);
  return result;
}

/* Dense sampling (not a bound): 9^3 lattice points of the box. */
static double sampled_max(const pnt_medium *m, const double lo[3], const double hi[3]) {
  const int n = 9;
  double best = 0.0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const int i[3] = {x, y, z};
        float p[3];
        for (int k = 0; k < 3; ++k)
          p[k] = (float)(lo[k] + (hi[k] - lo[k]) * (double)i[k] / (double)(n - 1));
        best = fmax(best, pnt_medium_density(m, p));
      }
  return best;
}

pnt_status pnt_medium_box_max(const pnt_medium *m, const float lo_in[3],
                              const float hi_in[3], float *max,
                              pnt_medium_accuracy *how) {
  if (!max) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "max is NULL");
  *max = 0.0f;
  if (how) *how = PNT_MEDIUM_EXACT;
  pnt_status st = pnt_medium_validate(m);
  if (st != PNT_OK) return st;
  if (!lo_in || !hi_in) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL box");
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    if (!isfinite(lo_in[k]) || !isfinite(hi_in[k]) || lo_in[k] > hi_in[k])
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "box must be finite with lo <= hi");
    lo[k] = fmax((double)lo_in[k], (double)m->box_min[k]);
    hi[k] = fmin((double)hi_in[k], (double)m->box_max[k]);
    if (lo[k] > hi[k]) return PNT_OK; /* no overlap with the support */
  }
  double v = 0.0;
  pnt_medium_accuracy a = PNT_MEDIUM_EXACT;
  switch (m->kind) {
  case PNT_MEDIUM_CONSTANT:
    v = m->constant;
    break;
  case PNT_MEDIUM_RAMP:
    v = m->ramp_base;
    for (int k = 0; k < 3; ++k)
      v += fmax(m->ramp_gradient[k] * (lo[k] - m->box_min[k]),
                m->ramp_gradient[k] * (hi[k] - m->box_min[k]));
    break;
  case PNT_MEDIUM_GAUSSIANS:
    v = gaussian_max(m, lo, hi);
    a = m->gaussian_count > 1 ? PNT_MEDIUM_BOUND : PNT_MEDIUM_EXACT;
    break;
  case PNT_MEDIUM_SINE:
    v = sine_max(m, lo, hi);
    break;
  case PNT_MEDIUM_VOXELS:
    v = voxel_max(m, lo, hi);
    if (v < 0.0) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "out of memory");
    break;
  case PNT_MEDIUM_CLOUD:
    v = sampled_max(m, lo, hi);
    a = PNT_MEDIUM_ESTIMATE;
    break;
  }
  /* round up so the float is still >= the double maximum */
  float f = (float)v;
  if ((double)f < v) f = nextafterf(f, INFINITY);
  *max = f;
  if (how) *how = a;
  return PNT_OK;
}

pnt_status pnt_medium_fill_oracle_grid(const pnt_medium *m, pnt_grid *grid,
                                       float relative_margin, float floor_value,
                                       pnt_medium_accuracy *how) {
  if (how) *how = PNT_MEDIUM_EXACT;
  if (!grid) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "grid is NULL");
  if (!(relative_margin >= 0.0f && isfinite(relative_margin)) ||
      !(floor_value > 0.0f && isfinite(floor_value)))
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                          "need a finite margin >= 0 and a finite floor > 0");
  pnt_status st = pnt_medium_validate(m);
  if (st != PNT_OK) return st;
  const uint32_t n = pnt_grid_cell_count(grid);
  float *values = (float *)malloc(sizeof(float) * (size_t)n);
  if (!values) return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "out of memory");
  pnt_medium_accuracy worst = PNT_MEDIUM_EXACT;
  for (uint32_t c = 0; c < n; ++c) {
    float lo[3], hi[3], v;
    pnt_medium_accuracy a;
    st = pnt_grid_cell_bounds(grid, c, lo, hi);
    if (st == PNT_OK) st = pnt_medium_box_max(m, lo, hi, &v, &a);
    if (st != PNT_OK) {
      free(values);
      return st;
    }
    if (a > worst) worst = a;
    v *= 1.0f + relative_margin;
    values[c] = v > floor_value ? v : floor_value;
  }
  st = pnt_grid_set_majorants(grid, values, n);
  free(values);
  if (st != PNT_OK) return pnt_fail(st, "pnt_grid_set_majorants failed");
  if (how) *how = worst;
  return PNT_OK;
}
