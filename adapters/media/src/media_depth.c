/* SPDX-License-Identifier: Apache-2.0 */
/* media_depth.c — optical depths int mu dt and clamped depths
 * int min(mu, cap) dt along a ray: closed forms where they exist,
 * Gauss-Kronrod otherwise. Double precision throughout. */
#include "media_internal.h"

#include <math.h>

#define PI_D 3.14159265358979323846

/* Relative tolerances of the quadrature (double-precision integrands; the
 * cloud's many kinks, where max(0, .) switches, get a looser one). */
#define REL_TOL_DOUBLE 1e-10
#define REL_TOL_CLOUD 1e-8

typedef struct ray_d {
  double o[3], d[3];
} ray_d;

static void at(const ray_d *r, double t, double p[3]) {
  for (int k = 0; k < 3; ++k) p[k] = r->o[k] + t * r->d[k];
}

/* ---- Gaussians ----------------------------------------------------------*/

static double gaussian_sum_at(const pnt_medium *m, const double p[3]) {
  double v = 0.0;
  for (uint32_t j = 0; j < m->gaussian_count; ++j) {
    const pnt_gaussian *g = &m->gaussians[j];
    double r2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double x = p[k] - g->center[k];
      r2 += x * x;
    }
    const double s = g->sigma;
    v += g->amplitude * exp(-r2 / (2.0 * s * s));
  }
  return v;
}

/* erf(x1) - erf(x0) without cancellation in the tails. */
static double erf_difference(double x0, double x1) {
  if (x0 >= 0.0) return erfc(x0) - erfc(x1);
  if (x1 <= 0.0) return erfc(-x1) - erfc(-x0);
  return erf(x1) - erf(x0);
}

static double gaussians_depth(const pnt_medium *m, const ray_d *r, double t0,
                              double t1) {
  const double a = r->d[0] * r->d[0] + r->d[1] * r->d[1] + r->d[2] * r->d[2];
  double total = 0.0;
  for (uint32_t j = 0; j < m->gaussian_count; ++j) {
    const pnt_gaussian *g = &m->gaussians[j];
    const double s = g->sigma;
    double b = 0.0;
    for (int k = 0; k < 3; ++k) b += r->d[k] * (r->o[k] - g->center[k]);
    const double tstar = -b / a; /* closest approach */
    double p[3], r2min = 0.0;
    at(r, tstar, p);
    for (int k = 0; k < 3; ++k) r2min += (p[k] - g->center[k]) * (p[k] - g->center[k]);
    const double scale = sqrt(a) / (s * sqrt(2.0));
    const double dif = erf_difference((t0 - tstar) * scale, (t1 - tstar) * scale);
    total += g->amplitude * exp(-r2min / (2.0 * s * s)) * s * sqrt(PI_D / (2.0 * a)) * dif;
  }
  return total;
}

/* ---- Sine ----------------------------------------------------------------*/

/* Along the ray: mu = M + A sin(omega t + psi). */
static void sine_along(const pnt_medium *m, const ray_d *r, double *omega, double *psi) {
  *omega = 0.0;
  *psi = m->sine_phase;
  for (int k = 0; k < 3; ++k) {
    *omega += (double)m->sine_wavevector[k] * r->d[k];
    *psi += (double)m->sine_wavevector[k] * r->o[k];
  }
}

static double sinc(double x) {
  return fabs(x) < 1e-4 ? 1.0 - x * x / 6.0 : sin(x) / x;
}

static double sine_depth(const pnt_medium *m, const ray_d *r, double t0, double t1) {
  double omega, psi;
  sine_along(m, r, &omega, &psi);
  const double len = t1 - t0, tm = 0.5 * (t0 + t1);
  /* int sin(omega t + psi) = 2 sin(omega tm + psi) sin(omega L/2) / omega */
  return m->sine_mean * len +
         m->sine_amplitude * len * sin(omega * tm + psi) * sinc(0.5 * omega * len);
}

/* int_0^x min(M + A sin th, cap) d th for x in [0, 2 pi], A > 0 and
 * M - A < cap < M + A: split at the two points where sin th = s0. */
static double sine_clamped_period_part(double M, double A, double cap, double x) {
  const double s0 = (cap - M) / A;
  const double alpha = asin(s0);
  double b1 = alpha < 0.0 ? alpha + 2.0 * PI_D : alpha, b2 = PI_D - alpha;
  if (b1 > b2) {
    const double t = b1;
    b1 = b2;
    b2 = t;
  }
  const double cuts[4] = {0.0, fmin(b1, x), fmin(b2, x), x};
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double lo = cuts[i], hi = cuts[i + 1];
    if (!(hi > lo)) continue;
    if (sin(0.5 * (lo + hi)) > s0)
      sum += cap * (hi - lo);
    else
      sum += M * (hi - lo) + A * (cos(lo) - cos(hi));
  }
  return sum;
}

/* int_0^theta min(M + A sin, cap) for any theta (periodic extension). */
static double sine_clamped_antiderivative(double M, double A, double cap, double theta) {
  const double period = 2.0 * PI_D;
  const double k = floor(theta / period);
  const double rest = theta - k * period;
  return k * sine_clamped_period_part(M, A, cap, period) +
         sine_clamped_period_part(M, A, cap, rest);
}

static double sine_clamped_depth(const pnt_medium *m, const ray_d *r, double t0,
                                 double t1, double cap) {
  double M = m->sine_mean, A = m->sine_amplitude, omega, psi;
  sine_along(m, r, &omega, &psi);
  if (A < 0.0) { /* A sin(x) = |A| sin(x + pi) */
    A = -A;
    psi += PI_D;
  }
  const double len = t1 - t0;
  if (cap >= M + A) return sine_depth(m, r, t0, t1);
  if (cap <= M - A) return cap * len;
  if (fabs(omega) * len < 1e-9) {
    const double v = M + A * sin(omega * 0.5 * (t0 + t1) + psi);
    return fmin(v, cap) * len;
  }
  double th0 = omega * t0 + psi, th1 = omega * t1 + psi;
  if (th0 > th1) {
    const double t = th0;
    th0 = th1;
    th1 = t;
  }
  return (sine_clamped_antiderivative(M, A, cap, th1) -
          sine_clamped_antiderivative(M, A, cap, th0)) / fabs(omega);
}

/* ---- Ramp ----------------------------------------------------------------*/

static double ramp_at(const pnt_medium *m, const double p[3]) {
  double v = m->ramp_base;
  for (int k = 0; k < 3; ++k) v += (double)m->ramp_gradient[k] * (p[k] - m->box_min[k]);
  return v;
}

static double ramp_clamped_depth(const pnt_medium *m, const ray_d *r, double t0,
                                 double t1, double cap) {
  double p0[3], p1[3];
  at(r, t0, p0);
  at(r, t1, p1);
  const double v0 = ramp_at(m, p0), v1 = ramp_at(m, p1), len = t1 - t0;
  if (v0 <= cap && v1 <= cap) return 0.5 * (v0 + v1) * len;
  if (v0 >= cap && v1 >= cap) return cap * len;
  /* one crossing at fraction s of the segment */
  const double s = (cap - v0) / (v1 - v0);
  const double below = v0 < cap ? s : 1.0 - s; /* fraction where v < cap */
  const double vlow = v0 < cap ? v0 : v1;      /* the end below the cap   */
  return (0.5 * (vlow + cap) * below + cap * (1.0 - below)) * len;
}

/* ---- Voxels --------------------------------------------------------------*/

typedef struct voxel_ray {
  const pnt_medium *m;
  double g0[3], gd[3]; /* lattice coordinates g(t) = g0 + t gd */
  double cap;          /* for the clamped integrand */
} voxel_ray;

static double voxel_value(const voxel_ray *v, double t) {
  return pnt_medium_voxel_at(v->m, v->g0[0] + t * v->gd[0], v->g0[1] + t * v->gd[1],
                            v->g0[2] + t * v->gd[2]);
}

static double voxel_clamped_integrand(void *user, double t) {
  const voxel_ray *v = (const voxel_ray *)user;
  return fmin(voxel_value(v, t), v->cap);
}

/* Walks the lattice cells the ray crosses; inside each piece the trilinear
 * density is a cubic in t: 2-point Gauss-Legendre is exact (cap < 0), or
 * the clamped integrand is integrated by Gauss-Kronrod (cap >= 0). */
static double voxels_depth(const pnt_medium *m, const ray_d *r, double t0,
                           double t1, double cap, pnt_medium_accuracy *how) {
  voxel_ray v;
  v.m = m;
  v.cap = cap;
  double next[3], step[3];
  for (int k = 0; k < 3; ++k) {
    const double s = (double)(m->voxel_res[k] - 1u) / ((double)m->box_max[k] - m->box_min[k]);
    v.g0[k] = (r->o[k] - m->box_min[k]) * s;
    v.gd[k] = r->d[k] * s;
    next[k] = INFINITY;
    step[k] = INFINITY;
    if (v.gd[k] != 0.0) {
      const double g = v.g0[k] + t0 * v.gd[k];
      const double plane = v.gd[k] > 0.0 ? floor(g) + 1.0 : ceil(g) - 1.0;
      next[k] = (plane - v.g0[k]) / v.gd[k];
      step[k] = 1.0 / fabs(v.gd[k]);
    }
  }
  const double gl = 0.5 / sqrt(3.0);
  double total = 0.0, a = t0;
  while (a < t1) {
    int k = 0;
    if (next[1] < next[k]) k = 1;
    if (next[2] < next[k]) k = 2;
    double b = fmin(next[k], t1);
    if (b > a) {
      if (cap < 0.0) {
        const double c = 0.5 * (a + b), h = b - a;
        total += 0.5 * h * (voxel_value(&v, c - gl * h) + voxel_value(&v, c + gl * h));
      } else {
        total += pnt_medium_integrate(voxel_clamped_integrand, &v, a, b, REL_TOL_DOUBLE,
                                     1e-14 * (b - a));
        *how = PNT_MEDIUM_QUADRATURE;
      }
    }
    a = b;
    next[k] += step[k];
  }
  return total;
}

/* ---- Generic quadrature integrands --------------------------------------*/

typedef struct quad_ray {
  const pnt_medium *m;
  const ray_d *r;
  double cap; /* < 0: no clamp */
} quad_ray;

static double gaussian_integrand(void *user, double t) {
  const quad_ray *q = (const quad_ray *)user;
  double p[3];
  at(q->r, t, p);
  const double v = gaussian_sum_at(q->m, p);
  return q->cap < 0.0 ? v : fmin(v, q->cap);
}

/* The cloud through its double-precision twin. */
static double cloud_integrand(void *user, double t) {
  const quad_ray *q = (const quad_ray *)user;
  double p[3];
  at(q->r, t, p);
  const double v = pnt_medium_cloud_at(q->m, p);
  return q->cap < 0.0 ? v : fmin(v, q->cap);
}

/* ---- Entry points --------------------------------------------------------*/

/* cap < 0: the plain optical depth. */
static pnt_status depth(const pnt_medium *m, const float origin[3],
                        const float direction[3], double t0, double t1,
                        double cap, double *tau, pnt_medium_accuracy *how_out) {
  if (!tau) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "tau is NULL");
  *tau = 0.0;
  pnt_status st = pnt_medium_validate(m);
  if (st != PNT_OK) return st;
  if (!origin || !direction)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "NULL origin or direction");
  ray_d r;
  for (int k = 0; k < 3; ++k) {
    if (!isfinite(origin[k]) || !isfinite(direction[k]))
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "ray is not finite");
    r.o[k] = origin[k];
    r.d[k] = direction[k];
  }
  if (isnan(t0) || isnan(t1) || t1 < t0 || t0 == INFINITY)
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "bad t range");
  pnt_medium_accuracy how = PNT_MEDIUM_EXACT;
  if (how_out) *how_out = how;
  if (!pnt_medium_clip(m->box_min, m->box_max, r.o, r.d, &t0, &t1)) return PNT_OK;
  const double len = t1 - t0;
  const int clamp = cap >= 0.0;
  quad_ray q = {m, &r, cap};
  double result = 0.0;
  switch (m->kind) {
  case PNT_MEDIUM_CONSTANT:
    result = (clamp ? fmin(m->constant, cap) : m->constant) * len;
    break;
  case PNT_MEDIUM_RAMP: {
    if (clamp) {
      result = ramp_clamped_depth(m, &r, t0, t1, cap);
    } else {
      double p[3];
      at(&r, 0.5 * (t0 + t1), p);
      result = ramp_at(m, p) * len;
    }
    break;
  }
  case PNT_MEDIUM_GAUSSIANS:
    if (clamp) {
      result = pnt_medium_integrate(gaussian_integrand, &q, t0, t1, REL_TOL_DOUBLE,
                                   1e-14 * len);
      how = PNT_MEDIUM_QUADRATURE;
    } else {
      result = gaussians_depth(m, &r, t0, t1);
    }
    break;
  case PNT_MEDIUM_SINE:
    result = clamp ? sine_clamped_depth(m, &r, t0, t1, cap) : sine_depth(m, &r, t0, t1);
    break;
  case PNT_MEDIUM_VOXELS:
    result = voxels_depth(m, &r, t0, t1, cap, &how);
    break;
  case PNT_MEDIUM_CLOUD:
    result = pnt_medium_integrate(cloud_integrand, &q, t0, t1, REL_TOL_CLOUD, 1e-12 * len);
    how = PNT_MEDIUM_QUADRATURE;
    break;
  }
  *tau = result;
  if (how_out) *how_out = how;
  return PNT_OK;
}

pnt_status pnt_medium_optical_depth(const pnt_medium *m, const float origin[3],
                                    const float direction[3], double t0, double t1,
                                    double *tau, pnt_medium_accuracy *how) {
  return depth(m, origin, direction, t0, t1, -1.0, tau, how);
}

pnt_status pnt_medium_clamped_depth(const pnt_medium *m, const float origin[3],
                                    const float direction[3], double t0, double t1,
                                    double cap, double *tau, pnt_medium_accuracy *how) {
  if (!(cap >= 0.0) || isinf(cap)) {
    if (tau) *tau = 0.0;
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "cap must be finite and >= 0");
  }
  return depth(m, origin, direction, t0, t1, cap, tau, how);
}

pnt_status pnt_medium_grid_clamped_depth(const pnt_medium *m, const pnt_grid *grid,
                                         const float origin[3], const float direction[3],
                                         float t_min, float t_max, double *tau,
                                         pnt_medium_accuracy *how) {
  if (!tau) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "tau is NULL");
  *tau = 0.0;
  if (how) *how = PNT_MEDIUM_EXACT;
  if (!grid) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "grid is NULL");
  pnt_segment_iterator it;
  pnt_status st = pnt_segment_iterator_init(&it, grid, origin, direction, t_min, t_max);
  if (st != PNT_OK) return pnt_fail(st, "invalid ray for the grid");
  pnt_segment s;
  double sum = 0.0;
  pnt_medium_accuracy worst = PNT_MEDIUM_EXACT;
  while (pnt_segment_iterator_next(&it, &s)) {
    double part;
    pnt_medium_accuracy a;
    st = pnt_medium_clamped_depth(m, origin, direction, s.t0, s.t1, s.majorant, &part, &a);
    if (st != PNT_OK) return st;
    sum += part;
    if (a > worst) worst = a;
  }
  *tau = sum;
  if (how) *how = worst;
  return PNT_OK;
}
