/* SPDX-License-Identifier: Apache-2.0 */
// A renderer-owned density for the SIMD tests, defined in plain C
// (user_density.c, compiled without Highway): a tilted ramp on the unit box,
// sigma(p) = base + slope (x + y + z), 0 outside. Linear, so the optical
// depth along a ray has a closed form (user_density_optical_depth).
#ifndef PNT_TEST_USER_DENSITY_H
#define PNT_TEST_USER_DENSITY_H

#include "pnt/pnt_packet_density.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct user_ramp {
  float base, slope;
  unsigned long long packet_calls; /* how often the packet function ran */
  unsigned max_width;              /* the widest packet seen            */
} user_ramp;

/* The scalar density (pnt_density_fn shape) for the scalar tracker. */
float user_ramp_density(void *user, const float point[3]);
/* The same density as a packet function (pnt_packet_density_fn). */
void user_ramp_packet(const pnt_density_packet *packet);
/* Largest density in the box [lo, hi] (the +x+y+z corner). */
float user_ramp_box_max(const user_ramp *ramp, const float lo[3], const float hi[3]);
/* Exact optical depth of the ray o + t d, t in [t_min, t_max] (may be inf). */
double user_ramp_optical_depth(const user_ramp *ramp, const float o[3], const float d[3],
                               double t_min, double t_max);

#ifdef __cplusplus
}
#endif

#endif
