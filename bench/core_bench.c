/* SPDX-License-Identifier: Apache-2.0 */
/* pnt core micro-benchmark: prints ns per clamp query (not exceeded and
 * exceeded), ns per traversed segment, and the pass-boundary merge time for
 * 10^3..10^6 exceeded cells recorded by 1 and 2 threads; then the same
 * clamps and merges on a grid with a learned control (pnt_clamp and
 * pnt_clamp_residual) and the recorder memory with and without it. Each
 * figure is the median of 7 repeats. Usage: pnt_core_bench [--quick] */
#define _POSIX_C_SOURCE 200809L
#include <pnt/pnt.h>

#ifdef __GLIBC__
#include <malloc.h> /* mallinfo2: the recorder memory table */
#endif
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { REPEATS = 7 };

static double now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return v[n / 2];
}

static uint64_t rng_state = 88172645463325252ull;
static uint32_t next_u32(void) {
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return (uint32_t)(rng_state >> 16);
}

static int g_control; /* make_grid gives the grids a learned control */

static pnt_grid *make_grid(uint32_t res, float initial) {
  pnt_grid_desc d;
  pnt_grid_desc_init(&d);
  d.resolution[0] = d.resolution[1] = d.resolution[2] = res;
  d.initial_majorant = initial;
  pnt_grid *g = NULL;
  if (pnt_grid_create(&d, &g) != PNT_OK || (g_control && pnt_grid_enable_control(g) != PNT_OK)) {
    fprintf(stderr, "grid: %s\n", pnt_last_error_message());
    exit(1);
  }
  return g;
}

typedef float (*clamp_fn)(pnt_recorder *, uint32_t, float);
static clamp_fn g_clamp = pnt_clamp; /* the clamp bench_clamp times */

/* ns per clamp over a precomputed stream of cells and densities. */
static double bench_clamp(pnt_grid *g, int exceeded, size_t n) {
  uint32_t *cells = malloc(n * sizeof *cells);
  float *dens = malloc(n * sizeof *dens);
  const uint32_t count = pnt_grid_cell_count(g);
  /* Exceeded: densities above the majorant in a working set of 4096 cells
   * (a realistic pass touches a bounded set, and the map stays warm). */
  for (size_t i = 0; i < n; ++i) {
    cells[i] = exceeded == 1   ? (next_u32() % 4096u) * 61u % count
               : exceeded == 2 ? (uint32_t)(i / 8) % count /* coherent: a ray's cells */
                               : next_u32() % count;
    dens[i] = exceeded == 1 ? 1.0f + (float)(next_u32() % 1000) : 0.5f * (next_u32() % 1000) / 1000.0f;
  }
  double t[REPEATS];
  volatile float sink = 0;
  for (int r = 0; r < REPEATS; ++r) {
    pnt_recorder *rec;
    pnt_recorder_create(g, &rec);
    double t0 = now_ns();
    float acc = 0;
    for (size_t i = 0; i < n; ++i) acc += g_clamp(rec, cells[i], dens[i]);
    t[r] = (now_ns() - t0) / (double)n;
    sink += acc;
    pnt_recorder_destroy(rec);
  }
  (void)sink;
  free(cells);
  free(dens);
  return median(t, REPEATS);
}

/* ns per segment over random rays through the box. */
static double bench_traversal(pnt_grid *g, int rays, double *segs_per_ray) {
  double t[REPEATS];
  uint64_t total = 0;
  for (int r = 0; r < REPEATS; ++r) {
    total = 0;
    double t0 = now_ns();
    for (int i = 0; i < rays; ++i) {
      float o[3] = {-0.5f, (next_u32() % 1000) / 1000.0f, (next_u32() % 1000) / 1000.0f};
      float d[3] = {1.0f, (next_u32() % 1000) / 2000.0f - 0.25f,
                    (next_u32() % 1000) / 2000.0f - 0.25f};
      pnt_segment_iterator it;
      pnt_segment s;
      pnt_segment_iterator_init(&it, g, o, d, 0.0f, 1e30f);
      while (pnt_segment_iterator_next(&it, &s)) total++;
    }
    t[r] = (now_ns() - t0) / (double)total;
  }
  *segs_per_ray = (double)total / rays;
  return median(t, REPEATS);
}

typedef struct fill_job {
  pnt_recorder *rec;
  uint32_t first, count, stride;
} fill_job;

static void *fill(void *arg) {
  fill_job *j = arg;
  for (uint32_t i = 0; i < j->count; ++i)
    g_clamp(j->rec, (j->first + i * j->stride) * 2654435761u % (1u << 24), 1.0f);
  return NULL;
}

/* Merge time (ms) of `cells` exceeded cells recorded by `threads` threads,
 * each thread seeing the same cells (the realistic overlap). */
static double bench_merge(uint32_t cells, int threads) {
  double t[REPEATS];
  for (int r = 0; r < REPEATS; ++r) {
    pnt_grid *g = make_grid(256, 0.01f);
    pnt_recorder *recs[2];
    pthread_t th[2];
    fill_job jobs[2];
    for (int k = 0; k < threads; ++k) {
      pnt_recorder_create(g, &recs[k]);
      jobs[k] = (fill_job){recs[k], 0, cells, 1};
      pthread_create(&th[k], NULL, fill, &jobs[k]);
    }
    for (int k = 0; k < threads; ++k) pthread_join(th[k], NULL);
    pnt_pass_stats s;
    double t0 = now_ns();
    pnt_grid_end_pass(g, recs, (size_t)threads, &s);
    t[r] = (now_ns() - t0) / 1e6;
    if (s.cells_raised != cells) fprintf(stderr, "unexpected raise count %u\n", s.cells_raised);
    for (int k = 0; k < threads; ++k) pnt_recorder_destroy(recs[k]);
    pnt_grid_destroy(g);
  }
  return median(t, REPEATS);
}

int main(int argc, char **argv) {
  const int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
  const size_t n = quick ? 1000000 : 20000000;
  printf("pnt %s core micro-benchmark (median of %d repeats)\n\n", pnt_version_string(),
         REPEATS);
  pnt_grid *g = make_grid(128, 1.0f);
  printf("| operation | result |\n|---|---|\n");
  printf("| clamp, not exceeded, coherent cells (8 per cell, as along a ray) | %.2f ns |\n",
         bench_clamp(g, 2, n));
  printf("| clamp, not exceeded, random cells of an 8 MiB grid (cache misses) | %.2f ns |\n",
         bench_clamp(g, 0, n));
  pnt_grid_fill(g, 0.01f);
  printf("| clamp, exceeded (4096 hot cells, recorded) | %.2f ns |\n", bench_clamp(g, 1, n));
  double spr;
  double ns_seg = bench_traversal(g, quick ? 2000 : 20000, &spr);
  printf("| traversal, per segment (128^3, %.0f segments/ray) | %.2f ns |\n", spr, ns_seg);
  pnt_grid_destroy(g);
  printf("\n| exceeded cells | merge, 1 recorder | merge, 2 recorders (2 threads) |\n|---|---|---|\n");
  for (uint32_t cells = 1000; cells <= (quick ? 10000u : 1000000u); cells *= 10)
    printf("| %u | %.3f ms | %.3f ms |\n", cells, bench_merge(cells, 1), bench_merge(cells, 2));

  /* The learned control (pnt_grid_enable_control): the same clamps through
   * pnt_clamp (it also keeps the control statistics) and pnt_clamp_residual
   * (clamps into [floor, majorant]), and the merges (256^3 grid: the rule
   * runs over every cell at each boundary). */
  g_control = 1;
  g = make_grid(128, 1.0f);
  printf("\nWith a learned control (128^3 grid):\n\n| operation | pnt_clamp | pnt_clamp_residual |\n"
         "|---|---|---|\n");
  double a = bench_clamp(g, 2, n);
  g_clamp = pnt_clamp_residual;
  printf("| clamp, not exceeded, coherent cells | %.2f ns | %.2f ns |\n", a, bench_clamp(g, 2, n));
  g_clamp = pnt_clamp;
  a = bench_clamp(g, 0, n);
  g_clamp = pnt_clamp_residual;
  printf("| clamp, not exceeded, random cells | %.2f ns | %.2f ns |\n", a, bench_clamp(g, 0, n));
  pnt_grid_fill(g, 0.01f);
  g_clamp = pnt_clamp;
  a = bench_clamp(g, 1, n);
  g_clamp = pnt_clamp_residual;
  printf("| clamp, exceeded (4096 hot cells) | %.2f ns | %.2f ns |\n", a, bench_clamp(g, 1, n));
  pnt_grid_destroy(g);
  g_clamp = pnt_clamp_residual;
  printf("\n| exceeded cells | merge, 1 recorder, control | merge, 2 recorders, control |\n"
         "|---|---|---|\n");
  for (uint32_t cells = 1000; cells <= (quick ? 10000u : 1000000u); cells *= 10)
    printf("| %u | %.3f ms | %.3f ms |\n", cells, bench_merge(cells, 1), bench_merge(cells, 2));
#ifdef __GLIBC__
  /* Recorder heap after one clamp in every cell of a 128^3 grid (every
   * page allocated), and after 4096 cells of one page (the sparse case). */
  printf("\n| recorder memory (128^3 grid) | 4096 cells evaluated | all 2097152 cells |\n"
         "|---|---|---|\n");
  for (int control = 0; control < 2; ++control) {
    g_control = control;
    g = make_grid(128, 1.0f);
    size_t used[2];
    for (int all = 0; all < 2; ++all) {
      const size_t before = mallinfo2().uordblks;
      pnt_recorder *rec;
      pnt_recorder_create(g, &rec);
      const uint32_t cells = all ? pnt_grid_cell_count(g) : 4096u;
      for (uint32_t c = 0; c < cells; ++c) pnt_clamp(rec, c, 0.5f);
      used[all] = mallinfo2().uordblks - before;
      pnt_recorder_destroy(rec);
    }
    printf("| %s | %zu bytes | %zu bytes |\n", control ? "with a control" : "without",
           used[0], used[1]);
    pnt_grid_destroy(g);
  }
#endif
  return 0;
}
