/* SPDX-License-Identifier: Apache-2.0 */
/* pnt-bench-traversal: pnt's segment iterator against a plain float 3D-DDA
 * (the textbook Amanatides-Woo walk: float slab clip, float tMax += tDelta,
 * no exactness guarantees) over the same grid and the same rays, side by
 * side in one run. Both consume every segment the same way (sum of
 * majorant x length, so neither loop can be optimised away) and both pay
 * their per-ray set-up. Prints ns per segment, the median of 9 repeats in
 * which the two walks alternate (so a load change hits both), on 16^3,
 * 64^3 and 128^3 grids. Usage: pnt-bench-traversal [--quick] */
#define _POSIX_C_SOURCE 200809L
#include <pnt/pnt.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { REPEATS = 9 };

/* One call per ray on both sides (and one symbol each for callgrind). */
#if defined(__GNUC__)
#define BENCH_NOINLINE __attribute__((noinline))
#else
#define BENCH_NOINLINE
#endif

static double now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return v[n / 2];
}

static uint64_t rng_state = 88172645463325252ull;
static float next_unit(void) {
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return (float)(rng_state >> 40) * 0x1p-24f;
}

/* Rays from random points on a sphere around the unit box towards random
 * points inside it: every direction, every entry face. */
static void make_rays(size_t n, float *origins, float *directions) {
  for (size_t i = 0; i < n; ++i) {
    float s[3], len = 0.0f;
    for (int a = 0; a < 3; ++a) {
      s[a] = 2.0f * next_unit() - 1.0f;
      len += s[a] * s[a];
    }
    len = sqrtf(len) + 1e-6f;
    for (int a = 0; a < 3; ++a) {
      origins[3 * i + a] = 0.5f + 1.5f * s[a] / len;
      directions[3 * i + a] = next_unit() - origins[3 * i + a];
    }
  }
}

/* ---- The plain float DDA (the baseline) --------------------------------*/
typedef struct plain_grid {
  int res;
  const float *majorants;
} plain_grid;

BENCH_NOINLINE static double plain_dda_ray(const plain_grid *g, const float o[3], const float d[3],
                            uint64_t *segments) {
  float t0 = 0.0f, t1 = INFINITY;
  for (int a = 0; a < 3; ++a) {
    const float inv = 1.0f / d[a];
    float ta = (0.0f - o[a]) * inv, tb = (1.0f - o[a]) * inv;
    if (ta > tb) { const float x = ta; ta = tb; tb = x; }
    t0 = ta > t0 ? ta : t0;
    t1 = tb < t1 ? tb : t1;
  }
  if (!(t1 > t0)) return 0.0;
  const int res = g->res;
  int cell[3], step[3];
  float t_max[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    const float p = (o[a] + t0 * d[a]) * (float)res;
    int c = (int)p;
    c = c < 0 ? 0 : (c >= res ? res - 1 : c);
    cell[a] = c;
    step[a] = d[a] >= 0.0f ? 1 : -1;
    const float face = (float)(d[a] >= 0.0f ? c + 1 : c) / (float)res;
    t_max[a] = d[a] != 0.0f ? (face - o[a]) / d[a] : INFINITY;
    t_delta[a] = d[a] != 0.0f ? 1.0f / ((float)res * fabsf(d[a])) : INFINITY;
  }
  double sum = 0.0;
  float t = t0;
  for (;;) {
    const int axis = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2)
                                         : (t_max[1] < t_max[2] ? 1 : 2);
    const float t_next = t_max[axis] < t1 ? t_max[axis] : t1;
    const float m = g->majorants[cell[0] + res * (cell[1] + res * cell[2])];
    sum += (double)(m * (t_next - t));
    ++*segments;
    if (t_max[axis] >= t1) break;
    t = t_next;
    cell[axis] += step[axis];
    if (cell[axis] < 0 || cell[axis] >= res) break;
    t_max[axis] += t_delta[axis];
  }
  return sum;
}

BENCH_NOINLINE static double pnt_ray(const pnt_grid *g, const float o[3], const float d[3],
                      uint64_t *segments) {
  pnt_segment_iterator it;
  pnt_segment s;
  double sum = 0.0;
  pnt_segment_iterator_init(&it, g, o, d, 0.0f, INFINITY);
  while (pnt_segment_iterator_next(&it, &s)) {
    sum += (double)(s.majorant * (s.t1 - s.t0));
    ++*segments;
  }
  return sum;
}

typedef struct side_by_side {
  double pnt_ns, plain_ns, segments_per_ray, pnt_sum, plain_sum;
} side_by_side;

static side_by_side run_grid(int res, size_t rays) {
  pnt_grid_desc desc;
  pnt_grid_desc_init(&desc);
  desc.resolution[0] = desc.resolution[1] = desc.resolution[2] = (uint32_t)res;
  pnt_grid *grid = NULL;
  if (pnt_grid_create(&desc, &grid) != PNT_OK) {
    fprintf(stderr, "grid: %s\n", pnt_last_error_message());
    exit(1);
  }
  const uint32_t cells = pnt_grid_cell_count(grid);
  float *maj = malloc(cells * sizeof *maj);
  for (uint32_t i = 0; i < cells; ++i) maj[i] = 0.5f + next_unit();
  pnt_grid_set_majorants(grid, maj, cells);
  const plain_grid plain = {res, maj};
  float *o = malloc(rays * 3 * sizeof *o), *d = malloc(rays * 3 * sizeof *d);
  make_rays(rays, o, d);
  double t_pnt[REPEATS], t_plain[REPEATS];
  side_by_side out = {0};
  for (int r = 0; r < REPEATS; ++r) {
    uint64_t n_pnt = 0, n_plain = 0;
    double sum_pnt = 0.0, sum_plain = 0.0;
    double t0 = now_ns();
    for (size_t i = 0; i < rays; ++i) sum_pnt += pnt_ray(grid, o + 3 * i, d + 3 * i, &n_pnt);
    double t1 = now_ns();
    for (size_t i = 0; i < rays; ++i)
      sum_plain += plain_dda_ray(&plain, o + 3 * i, d + 3 * i, &n_plain);
    double t2 = now_ns();
    t_pnt[r] = (t1 - t0) / (double)n_pnt;
    t_plain[r] = (t2 - t1) / (double)n_plain;
    out.segments_per_ray = (double)n_pnt / (double)rays;
    out.pnt_sum = sum_pnt;
    out.plain_sum = sum_plain;
  }
  out.pnt_ns = median(t_pnt, REPEATS);
  out.plain_ns = median(t_plain, REPEATS);
  free(o);
  free(d);
  free(maj);
  pnt_grid_destroy(grid);
  return out;
}

int main(int argc, char **argv) {
  const int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
  const int sizes[3] = {16, 64, 128};
  printf("| grid | segments/ray | pnt iterator ns/segment | plain float DDA ns/segment | ratio |"
         " optical depth check |\n|---|---|---|---|---|---|\n");
  for (int k = 0; k < 3; ++k) {
    const size_t rays = quick ? 2000 : (size_t)(4000000 / sizes[k]);
    const side_by_side r = run_grid(sizes[k], rays);
    printf("| %d^3 | %.1f | %.2f | %.2f | %.2fx | %.6f |\n", sizes[k], r.segments_per_ray,
           r.pnt_ns, r.plain_ns, r.pnt_ns / r.plain_ns, r.pnt_sum / r.plain_sum);
  }
  return 0;
}
