/* SPDX-License-Identifier: Apache-2.0 */
/* pnt_cl_tracker.cl: the transmittance estimators of pnt_trackers.h, one
 * ray per work-item: the same 3D-DDA stepping, exponential steps restarting
 * at every segment boundary, the same random stream per ray, and clamping +
 * recording through pnt_cl_clamp (pnt_cl_record.cl). The density is the
 * program's pnt_density(params, data, p), defined by the source before this
 * one: pnt's media (pnt_cl_media.cl) or the renderer's own.
 *
 * The bias indicator (pnt_tracker_counts.path_length): each work-item sums
 * its ray's walked majorant segments (ray parameter units, up to the
 * collision or the settled weight, as the scalar tracker) and the part in
 * cells whose majorant equals initial_majorant, and writes both after its
 * estimate: estimates[n + ray], estimates[2n + ray]. The host scales them
 * by |direction| and sums them in double (deterministic, no float atomics;
 * 8 bytes more per ray of read-back). estimates[3n + ray] is 1 when the
 * ray passed the work bound of every tracker (PNT_TRACKER_MAX_EXPECTED_STEPS,
 * handed in as max_work): its segments' m * (t1 - t0), summed in float as
 * the scalar tracker does, passed max_work (or is NaN/Inf: a zero direction
 * with t_max = inf, a huge majorant); the segment that passes it is not
 * walked and the estimate is 0 (the host returns TOO_LARGE). Else 0. */
/* Estimator and mode ids, the exponential step and the residual control
 * come from the kernel header (pnt_kernel.h). */

typedef struct pnt_cl_grid {
  float box_min[3], box_max[3];
  int res[3];
  __global const float *majorants;
  __global const float *faces[3];
} pnt_cl_grid;

/* Clip to the box and find the entry cell (pnt's DDA set-up, in float). */
int pnt_cl_start(const pnt_cl_grid *g, const float o[3], const float d[3],
                 float t_min, float t_max, float *t0, float *t1, int cell[3],
                 int step[3], float inv[3], float next_t[3]) {
  float lo_t = t_min, hi_t = t_max;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0f) {
      if (o[a] < g->box_min[a] || o[a] > g->box_max[a]) return 0;
      continue;
    }
    float ta = (g->box_min[a] - o[a]) / d[a], tb = (g->box_max[a] - o[a]) / d[a];
    if (ta > tb) { const float s = ta; ta = tb; tb = s; }
    if (ta > lo_t) lo_t = ta;
    if (tb < hi_t) hi_t = tb;
  }
  if (!(hi_t > lo_t)) return 0;
  *t0 = lo_t;
  *t1 = hi_t;
  for (int a = 0; a < 3; ++a) {
    inv[a] = d[a] != 0.0f ? 1.0f / d[a] : 0.0f;
    step[a] = d[a] > 0.0f ? 1 : (d[a] < 0.0f ? -1 : 0);
    const float p = isfinite(lo_t) ? o[a] + lo_t * d[a] : o[a];
    const float f = (p - g->box_min[a]) / (g->box_max[a] - g->box_min[a]) * (float)g->res[a];
    const int c = f <= 0.0f ? 0 : (f >= (float)g->res[a] ? g->res[a] - 1 : (int)f);
    cell[a] = c;
    next_t[a] = step[a] == 0 ? INFINITY
                             : (g->faces[a][step[a] > 0 ? c + 1 : c] - o[a]) * inv[a];
  }
  return 1;
}

/* The buffers are arguments (OpenCL 1.2 struct arguments hold no
 * pointers); every scalar is in `P` (pnt_cl_trace_params.h). */
__kernel void pnt_cl_transmittance(
    __global const float *origins, __global const float *directions,
    __global const float *t_range, /* 2 per ray: t_min, t_max */
    __global uint *rng_state,      /* 3 per ray, in/out */
    __global float *estimates, __global const uint *params, __global const float *data,
    __global const float *majorants, __global const float *faces,
    __global volatile uint *max_bits, __global uint *group_counts,
    const pnt_cl_trace_params P) {
  const uint n = P.n;
  const int estimator = P.estimator, mode = P.mode, walk_on = P.walk_on;
  const float initial_majorant = P.initial_majorant, max_work = P.max_work;
  __local volatile uint keys[PNT_CL_TABLE_SIZE];
  __local volatile uint values[PNT_CL_TABLE_SIZE];
  __local volatile uint counts[3];
  pnt_cl_recorder rec;
  pnt_cl_recorder_begin(&rec, keys, values, counts, max_bits, P.cell_count);
  const uint ray = (uint)get_global_id(0);
  if (ray < n) {
    pnt_cl_grid g;
    for (int a = 0; a < 3; ++a) { g.box_min[a] = P.box_min[a]; g.box_max[a] = P.box_max[a]; g.res[a] = P.res[a]; }
    g.majorants = majorants;
    g.faces[0] = faces;
    g.faces[1] = faces + P.res[0] + 1;
    g.faces[2] = faces + P.res[0] + 1 + P.res[1] + 1;
    const float o[3] = {origins[3 * ray], origins[3 * ray + 1], origins[3 * ray + 2]};
    const float d[3] = {directions[3 * ray], directions[3 * ray + 1], directions[3 * ray + 2]};
    pnt_cl_rng rng = {rng_state[3 * ray], rng_state[3 * ray + 1], rng_state[3 * ray + 2]};
    float w = 1.0f, t_dda, t_end, inv[3], next_t[3];
    int cell[3], step[3];
    const float f = P.adaptive_floor;
#ifdef PNT_CL_USER_DENSITY /* a renderer's density: its buffers start past the header */
    __global const uint *density_params = params + PNT_CL_BUFFER_HEADER;
    __global const float *density_data = data + PNT_CL_BUFFER_HEADER;
#else
    __global const uint *density_params = params;
    __global const float *density_data = data;
#endif
    int have_mu = 0;
    float mu_last = 0.0f;
    float path = 0.0f, initial_path = 0.0f;
    float work = 0.0f; /* sum of m * (s1 - s0): the expected step bound */
    int over_budget = 0;
    int running = pnt_cl_start(&g, o, d, t_range[2 * ray], t_range[2 * ray + 1], &t_dda,
                               &t_end, cell, step, inv, next_t);
    while (running) {
      /* Next segment of the DDA (pnt_segment_iterator_next). */
      int axis = 0;
      if (next_t[1] < next_t[axis]) axis = 1;
      if (next_t[2] < next_t[axis]) axis = 2;
      const float crossing = next_t[axis];
      const float t_next = crossing < t_end ? crossing : t_end;
      const uint seg_cell = (uint)cell[0] + (uint)g.res[0] * ((uint)cell[1] + (uint)g.res[1] * (uint)cell[2]);
      const float s0 = t_dda, s1 = t_next;
      if (crossing >= t_end) {
        running = 0;
      } else {
        cell[axis] += step[axis];
        if (cell[axis] < 0 || cell[axis] >= g.res[axis]) running = 0;
        else next_t[axis] = (g.faces[axis][step[axis] > 0 ? cell[axis] + 1 : cell[axis]] - o[axis]) * inv[axis];
      }
      if (t_next > t_dda) t_dda = t_next;
      if (!(s1 > s0)) continue; /* zero-length segment: never yielded */

      /* Tentative points in [s0, s1) with this segment's majorant. */
      const float m = g.majorants[seg_cell];
      work += m * (s1 - s0);
      if (!(work <= max_work)) { /* as the scalar tracker: not walked */
        over_budget = 1;
        w = 0.0f;
        break;
      }
      float rate = m, c = 0.0f;
      if (estimator == PNT_K_EST_ADAPTIVE_RATIO) rate = have_mu ? fmax(m - mu_last, f * m) : m;
      if (estimator == PNT_K_EST_RESIDUAL_RATIO) {
        c = PNT_K_RESIDUAL_CONTROL * m;
        rate = fmax(m - c, c);
        w *= exp(-c * (s1 - s0));
      }
      float t = s0, seg_end = s1;
      for (;;) {
        const float u = pnt_cl_rng_next_float(&rng);
        const float next = pnt_k_advance(t, pnt_k_exp_step(u, rate));
        if (estimator == PNT_K_EST_ADAPTIVE_RATIO)
          w *= exp(-(m - rate) * ((next >= s1 ? s1 : next) - t));
        if (next >= s1) break;
        t = next;
        const float3 p = (float3)(o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]);
        const float raw = pnt_density(density_params, density_data, p);
        float mu;
        if (mode == PNT_K_MODE_PROGRESSIVE) {
          mu = pnt_cl_clamp(&rec, seg_cell, raw, m);
        } else {
          float value = raw;
          rec.evaluations++;
          if (!(raw >= 0.0f)) { value = 0.0f; rec.invalid++; }
          else if (isinf(raw)) { value = m; rec.invalid++; }
          const int exceeded = value > m;
          rec.clamps += (uint)exceeded;
          mu = (mode == PNT_K_MODE_CLAMPED && exceeded) ? m : value;
        }
        if (estimator == PNT_K_EST_TRACK_LENGTH) {
          if (pnt_cl_rng_next_float(&rng) * m < mu) { w = 0.0f; running = 0; seg_end = t; break; }
          continue;
        }
        if (estimator == PNT_K_EST_RATIO) {
          w *= 1.0f - mu / m;
        } else if (estimator == PNT_K_EST_RESIDUAL_RATIO) {
          w *= 1.0f - (mu - c) / rate;
        } else {
          w *= (m - mu) / rate;
          mu_last = mu;
          have_mu = 1;
          rate = fmax(m - mu, f * m);
        }
        if (w == 0.0f && !walk_on) { running = 0; seg_end = t; break; }
      }
      const float len = seg_end > s0 ? seg_end - s0 : 0.0f;
      path += len;
      if (m == initial_majorant) initial_path += len;
    }
    estimates[ray] = w;
    estimates[n + ray] = path;
    estimates[2u * n + ray] = initial_path;
    estimates[3u * n + ray] = (float)over_budget;
    rng_state[3 * ray + 2] = rng.counter;
  }
  pnt_cl_recorder_end(&rec, group_counts);
}
