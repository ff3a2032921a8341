/* SPDX-License-Identifier: Apache-2.0 */
/* media_internal.h — what the media source files share. */
#ifndef PNT_MEDIA_INTERNAL_H
#define PNT_MEDIA_INTERNAL_H

#include <pnt/pnt_media.h>

#include "pnt_fail.h" /* errors: pnt_fail, the core's one channel */

/* Clips [*t0, *t1] of origin + t direction to the closed box; 0 if the
 * overlap is empty (or a single point). */
int pnt_medium_clip(const float lo[3], const float hi[3], const double o[3],
                   const double d[3], double *t0, double *t1);

/* Adaptive Gauss-Kronrod 7/15 of f over [a, b]. */
typedef double (*pnt_medium_integrand)(void *user, double t);
double pnt_medium_integrate(pnt_medium_integrand f, void *user, double a,
                           double b, double rel_tol, double abs_tol);

/* Trilinear interpolation of the voxel nodes at lattice coordinates
 * (gx, gy, gz) in [0, n-1] (double, for the exact integrals and maxima). */
double pnt_medium_voxel_at(const pnt_medium *m, double gx, double gy,
                          double gz);

/* The cloud density in double precision (same formula and hashing). */
double pnt_medium_cloud_at(const pnt_medium *m, const double p[3]);

#endif /* PNT_MEDIA_INTERNAL_H */
