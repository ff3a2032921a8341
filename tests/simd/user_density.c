/* SPDX-License-Identifier: Apache-2.0 */
/* A renderer-owned density in plain C (no Highway, no pnt vector code): the
 * scalar function and the packet function share one expression, so both
 * trackers see bit-identical densities. */
#include "user_density.h"

#include <math.h>

static float ramp_at(const user_ramp *r, float x, float y, float z) {
  if (!(x >= 0.0f && x <= 1.0f && y >= 0.0f && y <= 1.0f && z >= 0.0f && z <= 1.0f))
    return 0.0f;
  return r->base + r->slope * (x + y + z);
}

float user_ramp_density(void *user, const float point[3]) {
  return ramp_at((const user_ramp *)user, point[0], point[1], point[2]);
}

void user_ramp_packet(const pnt_density_packet *packet) {
  user_ramp *r = (user_ramp *)packet->user;
  r->packet_calls++;
  if (packet->width > r->max_width) r->max_width = packet->width;
  for (unsigned i = 0; i < packet->width; ++i)
    if (packet->valid[i])
      packet->density[i] = ramp_at(r, packet->x[i], packet->y[i], packet->z[i]);
}

float user_ramp_box_max(const user_ramp *r, const float lo[3], const float hi[3]) {
  (void)lo;
  return r->base + r->slope * (hi[0] + hi[1] + hi[2]);
}

double user_ramp_optical_depth(const user_ramp *r, const float o[3], const float d[3],
                               double t_min, double t_max) {
  double lo = t_min, hi = t_max;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0f) {
      if (o[a] < 0.0f || o[a] > 1.0f) return 0.0;
      continue;
    }
    double t0 = (0.0 - o[a]) / d[a], t1 = (1.0 - o[a]) / d[a];
    if (t0 > t1) {
      const double x = t0;
      t0 = t1;
      t1 = x;
    }
    lo = t0 > lo ? t0 : lo;
    hi = t1 < hi ? t1 : hi;
  }
  if (!(hi > lo)) return 0.0;
  /* Linear along the ray: the integral is length x value at the midpoint. */
  const double tm = 0.5 * (lo + hi);
  double s = 0.0;
  for (int a = 0; a < 3; ++a) s += o[a] + tm * d[a];
  return (hi - lo) * (r->base + r->slope * s);
}
