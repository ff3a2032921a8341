/* SPDX-License-Identifier: Apache-2.0 */
/* media_quadrature.c — ray clipping and adaptive Gauss-Kronrod 7/15, the
 * deterministic reference for integrals without a closed form. */
#include "media_internal.h"

#include <math.h>

int pnt_medium_clip(const float lo[3], const float hi[3], const double o[3],
                   const double d[3], double *t0, double *t1) {
  double a = *t0, b = *t1;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (o[k] < lo[k] || o[k] > hi[k]) return 0;
      continue;
    }
    double ta = (lo[k] - o[k]) / d[k], tb = (hi[k] - o[k]) / d[k];
    if (ta > tb) {
      double s = ta;
      ta = tb;
      tb = s;
    }
    if (ta > a) a = ta;
    if (tb < b) b = tb;
  }
  if (!(a < b)) return 0;
  *t0 = a;
  *t1 = b;
  return 1;
}

/* Kronrod nodes (positive half, last is 0) and weights; Gauss 7-point
 * weights on the odd-indexed Kronrod nodes. QUADPACK's table. */
static const double xgk[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
static const double wgk[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
static const double wg[4] = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

static double gk15(pnt_medium_integrand f, void *user, double a, double b,
                   double *err) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = f(user, c);
  double k = wgk[7] * fc, g = wg[3] * fc;
  for (int i = 0; i < 7; ++i) {
    const double x = h * xgk[i];
    const double s = f(user, c - x) + f(user, c + x);
    k += wgk[i] * s;
    if (i & 1) g += wg[i / 2] * s;
  }
  *err = fabs((k - g) * h);
  return k * h;
}

/* Recursive bisection; `budget` caps the number of rule applications so a
 * non-smooth or noisy integrand cannot run away (the cap is far above what
 * the test media need: they converge in at most a few thousand). */
static double adapt(pnt_medium_integrand f, void *user, double a, double b,
                    double tol_per_length, int depth, int min_depth,
                    long *budget) {
  double err;
  const double k = gk15(f, user, a, b, &err);
  *budget -= 1;
  if (depth >= min_depth &&
      (err <= tol_per_length * (b - a) || depth >= 40 || *budget <= 0))
    return k;
  const double m = 0.5 * (a + b);
  return adapt(f, user, a, m, tol_per_length, depth + 1, min_depth, budget) +
         adapt(f, user, m, b, tol_per_length, depth + 1, min_depth, budget);
}

double pnt_medium_integrate(pnt_medium_integrand f, void *user, double a,
                           double b, double rel_tol, double abs_tol) {
  if (!(b > a)) return 0.0;
  double err;
  const double rough = gk15(f, user, a, b, &err);
  const double tol = fmax(abs_tol, rel_tol * fabs(rough));
  long budget = 200000;
  /* four forced bisections (16 pieces) so narrow features are not missed
   * by the first rule */
  return adapt(f, user, a, b, tol / (b - a), 0, 4, &budget);
}
