/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt-experiments-residual — residual ratio tracking over the grid's
 * learned control (pnt_grid_enable_control) beside ratio tracking, at equal
 * density evaluations, on the standard and the hard test media.
 *
 * A pass is one transmittance sample for each of R fixed rays; the answer
 * per ray is the average of its passes; relMSE = mean over rays of
 * ((average - T) / T)^2 against the exact transmittance T. Methods:
 *   ratio-oracle  ratio tracking, FIXED, majorant = per-cell maximum
 *                 (pnt_medium_box_max: exact or a bound; the cloud's sampled);
 *   resid-oracle  residual ratio tracking, FIXED, the same majorants and an
 *                 oracle control: per cell the minimum and the mean of the
 *                 density over a dense 12^3 lattice of the cell (a sampled
 *                 minimum, not a bound: FIXED mode does not clamp, so the
 *                 estimator stays unbiased), put into the grid through its
 *                 learning state;
 *   ratio-prog    ratio tracking, progressive from 0.01 (delta --delta-abs),
 *                 the paper's method;
 *   resid-prog    residual ratio tracking over the learned control,
 *                 progressive from 0.01 (the same grid rule, with a control);
 *   ratio-def, resid-def: the same with pnt-render's defaults (discovery
 *                 rounds before pass 1, 16 evaluations per cell, the warm-up
 *                 rule of pnt_schedule.h, discovery probes 0.1); discovery
 *                 and warm-up evaluations count;
 *   resid-mid, resid-nomargin: resid-def with another rule, emulated
 *                 through the learning state at every pass boundary:
 *                 control = midpoint (floor + majorant) / 2 instead of the
 *                 mean; floor = lowest density seen, without the delta
 *                 margin.
 * Table: relMSE at equal evaluations per ray (log-log interpolation), and
 * resid/ratio ratios at the evaluations the cheaper of the two reached after
 * P passes.
 *
 * Uncertainty: --seed S draws another ray set and other streams (0: the
 * documented ones); each ratio also gets a bootstrap 95% interval over the
 * rays (--boot B resamples), and a "tail" ratio: relMSE x evaluations of
 * the average of the second half of the passes only (the learning
 * transient left out; not the definition, reported beside it).
 *
 * Usage: pnt-experiments-residual [--out DIR] [--rays R] [--passes P]
 *            [--res N] [--delta-abs A] [--methods a,b,...] [--threads T]
 *            [--seed S] [--boot B] [--media a,b,...]
 * Writes DIR/residual.csv (medium,method,passes,evals_per_ray,relmse) and
 * DIR/ratios.csv (seed,rays,medium,ratio,value,lo,hi,tail,tail_lo,tail_hi).
 */
#define _POSIX_C_SOURCE 200809L
#include <pnt/pnt.h>
#include <pnt/pnt_media.h>
#include <pnt/pnt_trackers.h>

#include "bench_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
  M_RATIO_ORACLE,
  M_RESID_ORACLE,
  M_RATIO_PROG,
  M_RESID_PROG,
  M_RATIO_DEF,
  M_RESID_DEF,
  M_RESID_MID,
  M_RESID_NOMARGIN,
  M_COUNT
};
static const char *method_name[M_COUNT] = {"ratio-oracle", "resid-oracle", "ratio-prog",
                                           "resid-prog",   "ratio-def",    "resid-def",
                                           "resid-mid",    "resid-nomargin"};
static const char *method_label[M_COUNT] = {"ratio-or",  "resid-or",  "ratio-prog",
                                            "resid-prog", "ratio-def", "resid-def",
                                            "resid-mid",  "resid-nomar"};
static int is_residual(int m) {
  return m != M_RATIO_ORACLE && m != M_RATIO_PROG && m != M_RATIO_DEF;
}
static int is_oracle(int m) { return m == M_RATIO_ORACLE || m == M_RESID_ORACLE; }
/* pnt-render's defaults: discovery rounds before pass 1, the warm-up rule,
 * discovery probes 0.1 (the variants of the rule run on these too). */
static int uses_schedule(int m) { return m >= M_RATIO_DEF; }

#define N_MEDIA (PNT_MEDIUM_STANDARD_COUNT + PNT_MEDIUM_HARD_COUNT)
#define MAX_LOG 16

typedef struct config {
  const char *out;
  int rays, passes, threads;
  unsigned res;
  float delta;
  int run[M_COUNT];
  unsigned seed;   /* 0: the documented ray set and streams; else independent ones */
  int media[N_MEDIA];
  int boot;        /* bootstrap resamples over rays of the ratios (0: none) */
} config;

typedef struct ray {
  float o[3], d[3];
  double T;
} ray;

typedef struct curve {
  int n;
  double evals[MAX_LOG], relmse[MAX_LOG];
  /* per ray squared relative errors at every logged pass (e2[k * rays +
   * i], for the bootstrap), and of the average of the second half of the
   * passes with the evaluations those passes spent (learning left out) */
  double *e2, *e2_tail;
  double tail_relmse, tail_evals;
} curve;

typedef struct medium_data {
  int index;
  pnt_medium m;
  float *voxels;
  ray *rays;
  float *cell_max, *cell_min, *cell_mean;
} medium_data;

static const char *medium_name(int index) {
  static const char *names[N_MEDIA] = {"constant", "ramp", "gaussians", "sine", "voxels",
                                       "cloud",    "shell", "peaks",    "core"};
  return names[index];
}

static pnt_grid *new_grid(const config *cfg, float initial) {
  pnt_grid_desc d;
  pnt_grid_desc_init_box(&d, NULL, NULL, cfg->res);
  d.initial_majorant = initial;
  d.delta_absolute = cfg->delta;
  pnt_grid *g = NULL;
  if (pnt_grid_create(&d, &g) != PNT_OK) {
    fprintf(stderr, "pnt_grid_create: %s\n", pnt_last_error_message());
    exit(1);
  }
  return g;
}

/* Rays between random points of [-0.1, 1.1]^3 that cross the support; for
 * the hard media half of them aimed through a feature (as the tests). */
static void prepare(const config *cfg, medium_data *d) {
  d->voxels = malloc(sizeof(float) * PNT_MEDIUM_HARD_VOXEL_COUNT);
  if (d->index < PNT_MEDIUM_STANDARD_COUNT)
    pnt_medium_standard((uint32_t)d->index, &d->m, d->voxels);
  else
    pnt_medium_hard((uint32_t)(d->index - PNT_MEDIUM_STANDARD_COUNT), &d->m, d->voxels);
  d->rays = malloc(sizeof(ray) * (size_t)cfg->rays);
  uint64_t seed = 4321u + (uint64_t)d->index + 1000003u * (uint64_t)cfg->seed;
  for (int i = 0; i < cfg->rays;) {
    ray *r = &d->rays[i];
    float a[3], b[3];
    for (int k = 0; k < 3; ++k) a[k] = (float)(-0.1 + 1.2 * bench_uniform(&seed));
    if (d->index >= PNT_MEDIUM_STANDARD_COUNT && (i & 1)) {
      pnt_medium_hard_feature((uint32_t)(d->index - PNT_MEDIUM_STANDARD_COUNT), (uint32_t)i, b);
      for (int k = 0; k < 3; ++k) b[k] += (float)(0.02 * (bench_uniform(&seed) - 0.5));
      for (int k = 0; k < 3; ++k) b[k] = a[k] + 2.0f * (b[k] - a[k]);
    } else {
      for (int k = 0; k < 3; ++k) b[k] = (float)(-0.1 + 1.2 * bench_uniform(&seed));
    }
    for (int k = 0; k < 3; ++k) {
      r->o[k] = a[k];
      r->d[k] = b[k] - a[k];
    }
    double tau;
    pnt_medium_optical_depth(&d->m, r->o, r->d, 0.0, 1.0, &tau, NULL);
    if (!(tau > 0.0)) continue;
    r->T = exp(-tau);
    ++i;
  }
  pnt_grid *g = new_grid(cfg, 0.01f);
  const uint32_t n = pnt_grid_cell_count(g);
  d->cell_max = malloc(sizeof(float) * n);
  d->cell_min = malloc(sizeof(float) * n);
  d->cell_mean = malloc(sizeof(float) * n);
  enum { S = 12 };
  for (uint32_t c = 0; c < n; ++c) {
    float lo[3], hi[3];
    pnt_grid_cell_bounds(g, c, lo, hi);
    pnt_medium_box_max(&d->m, lo, hi, &d->cell_max[c], NULL);
    double sum = 0.0;
    float mn = INFINITY, mx = 0.0f;
    for (int z = 0; z < S; ++z)
      for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) {
          const float p[3] = {lo[0] + (hi[0] - lo[0]) * ((float)x + 0.5f) / S,
                              lo[1] + (hi[1] - lo[1]) * ((float)y + 0.5f) / S,
                              lo[2] + (hi[2] - lo[2]) * ((float)z + 0.5f) / S};
          const float v = pnt_medium_density(&d->m, p);
          sum += v;
          if (v < mn) mn = v;
          if (v > mx) mx = v;
        }
    if (mx > d->cell_max[c]) d->cell_max[c] = mx; /* the cloud's estimate */
    d->cell_min[c] = mn;
    d->cell_mean[c] = (float)(sum / (S * S * S));
  }
  pnt_grid_destroy(g);
}

/* The control part of a learning state of a grid that does not learn:
 * header 16 bytes, then lowest (float), count (u64), sum (double) per cell. */
typedef struct state {
  unsigned char *b;
  uint64_t size;
  uint32_t n;
} state;

static void state_get(pnt_grid *g, state *s) {
  s->n = pnt_grid_cell_count(g);
  s->size = pnt_grid_learning_state_size(g);
  s->b = realloc(s->b, s->size);
  if (pnt_grid_save_learning_state(g, s->b, s->size, NULL) != PNT_OK) {
    fprintf(stderr, "save_learning_state: %s\n", pnt_last_error_message());
    exit(1);
  }
}
static float *st_lowest(state *s, uint32_t c) { return (float *)(void *)(s->b + 16 + 4 * (size_t)c); }
static void st_get(state *s, uint32_t c, float *lowest, uint64_t *count, double *sum) {
  memcpy(lowest, s->b + 16 + 4 * (size_t)c, 4);
  memcpy(count, s->b + 16 + 4 * (size_t)s->n + 8 * (size_t)c, 8);
  memcpy(sum, s->b + 16 + 12 * (size_t)s->n + 8 * (size_t)c, 8);
}
static void st_set(state *s, uint32_t c, float lowest, uint64_t count, double sum) {
  memcpy(s->b + 16 + 4 * (size_t)c, &lowest, 4);
  memcpy(s->b + 16 + 4 * (size_t)s->n + 8 * (size_t)c, &count, 8);
  memcpy(s->b + 16 + 12 * (size_t)s->n + 8 * (size_t)c, &sum, 8);
}
static void state_put(pnt_grid *g, state *s) {
  if (pnt_grid_load_learning_state(g, s->b, s->size) != PNT_OK) {
    fprintf(stderr, "load_learning_state: %s\n", pnt_last_error_message());
    exit(1);
  }
}

/* Emulated rules (resid-mid, resid-nomargin): after each boundary rewrite
 * the evidence so that the library's rule gives the variant's floor and
 * control; `true_lowest` keeps the real smallest density seen. */
static void emulate(pnt_grid *g, state *s, float *true_lowest, float *written, int mid,
                    int nomargin, float delta) {
  state_get(g, s);
  const float *m = pnt_grid_majorants(g);
  for (uint32_t c = 0; c < s->n; ++c) {
    float lowest;
    uint64_t count;
    double sum;
    st_get(s, c, &lowest, &count, &sum);
    if (lowest != written[c] && lowest < true_lowest[c]) true_lowest[c] = lowest;
    if (!count) {
      written[c] = lowest;
      continue;
    }
    const float lw = nomargin ? true_lowest[c] + delta : true_lowest[c];
    float f = lw - delta > 0.0f ? lw - delta : 0.0f;
    if (f > m[c] - delta) f = m[c] - delta > 0.0f ? m[c] - delta : 0.0f;
    if (mid) sum = 0.5 * ((double)f + m[c]) * (double)count;
    st_set(s, c, lw, count, sum);
    written[c] = lw;
  }
  state_put(g, s);
  (void)st_lowest;
}

/* As bench_relmse_at, and the last logged point itself (a curve of one
 * point, or where the interpolation would read a zero). */
static double relmse_at(const curve *c, double budget) {
  const double v = bench_relmse_at(c->evals, c->relmse, c->n, budget);
  if (isnan(v) && c->n > 0 && budget == c->evals[c->n - 1]) return c->relmse[c->n - 1];
  return v;
}

static void run_method(const config *cfg, const medium_data *d, int method, curve *out) {
  pnt_grid *g = new_grid(cfg, 0.01f);
  const uint32_t n = pnt_grid_cell_count(g);
  if (is_residual(method)) pnt_grid_enable_control(g);
  state s = {NULL, 0, 0};
  float *true_lowest = NULL, *written = NULL;
  if (is_oracle(method)) {
    float *v = malloc(sizeof(float) * n);
    for (uint32_t c = 0; c < n; ++c) {
      const float x = d->cell_max[c] * (1.0f + 1e-5f);
      v[c] = x > 1e-3f ? x : 1e-3f;
    }
    pnt_grid_set_majorants(g, v, n);
    free(v);
    if (method == M_RESID_ORACLE) { /* floor = sampled min, control = sampled mean */
      state_get(g, &s);
      for (uint32_t c = 0; c < n; ++c)
        st_set(&s, c, d->cell_min[c] + cfg->delta, 1, (double)d->cell_mean[c]);
      state_put(g, &s);
    }
  }
  const int mid = method == M_RESID_MID;
  const int nomargin = method == M_RESID_NOMARGIN;
  if (mid || nomargin) {
    true_lowest = malloc(sizeof(float) * n);
    written = malloc(sizeof(float) * n);
    for (uint32_t c = 0; c < n; ++c) true_lowest[c] = written[c] = INFINITY;
  }
  pnt_recorder *rec = NULL;
  pnt_recorder_create(g, &rec);
  pnt_tracker tr;
  pnt_tracker_init(&tr, g, pnt_medium_density_fn, (void *)&d->m);
  tr.mode = is_oracle(method) ? PNT_MAJORANT_FIXED : PNT_MAJORANT_PROGRESSIVE;
  tr.recorder = rec;
  const pnt_transmittance_estimator est =
      is_residual(method) ? PNT_ESTIMATOR_RESIDUAL_RATIO : PNT_ESTIMATOR_RATIO;
  pnt_schedule *sched = NULL;
  pnt_schedule_desc sd;
  pnt_schedule_desc_init(&sd);
  sd.discovery_budget = 16.0 * n;
  if (!uses_schedule(method)) sd.discovery_rounds = 0, sd.warmup = 0;
  if (pnt_schedule_create(&sd, (uint64_t)cfg->passes, &sched) != PNT_OK) {
    fprintf(stderr, "pnt_schedule_create: %s\n", pnt_last_error_message());
    exit(1);
  }
  if (uses_schedule(method)) {
    tr.probe_rate = 0.1f;
    while (pnt_schedule_discovering(sched)) {
      const uint32_t points = pnt_schedule_discovery_points(sched);
      for (int i = 0; i < cfg->rays; ++i) {
        pnt_rng rng;
        pnt_rng_init(&rng, 77 + 1000u * (uint64_t)cfg->seed, (uint32_t)i, points, 0x80000000u);
        pnt_tracker_discover(&tr, d->rays[i].o, d->rays[i].d, 0.0f, 1.0f, points, &rng, NULL);
      }
      pnt_pass_stats st;
      pnt_grid_end_pass(g, &rec, 1, &st);
      pnt_schedule_end_round(sched, &st);
      if (mid || nomargin) emulate(g, &s, true_lowest, written, mid, nomargin, cfg->delta);
    }
  }
  double *sum = calloc((size_t)cfg->rays, sizeof(double));
  double *tail = calloc((size_t)cfg->rays, sizeof(double));
  double tail_start = 0.0;
  out->n = 0;
  out->e2 = calloc((size_t)cfg->rays * MAX_LOG, sizeof(double));
  out->e2_tail = calloc((size_t)cfg->rays, sizeof(double));
  for (int p = 0, done = 0; done < cfg->passes; ++p) {
    const int enters = pnt_schedule_pass_weight(sched, 1.0) > 0.0;
    for (int i = 0; i < cfg->rays; ++i) {
      pnt_rng rng;
      pnt_rng_init(&rng, 91u + (uint64_t)method + 1000u * (uint64_t)cfg->seed, (uint32_t)i,
                   (uint32_t)p, 0);
      float x = 0.0f;
      if (enters && done == cfg->passes / 2 && i == 0)
        tail_start = (double)tr.counts.evaluations / cfg->rays;
      pnt_estimate_transmittance(&tr, est, d->rays[i].o, d->rays[i].d, 0.0f, 1.0f, &rng, &x);
      if (enters) sum[i] += x;
      if (enters && done >= cfg->passes / 2) tail[i] += x;
    }
    if (!is_oracle(method)) {
      pnt_pass_stats st;
      pnt_grid_end_pass(g, &rec, 1, &st);
      pnt_schedule_end_pass(sched, &st, 1.0);
      if (mid || nomargin) emulate(g, &s, true_lowest, written, mid, nomargin, cfg->delta);
    }
    done += enters;
    if (enters && (done & (done - 1)) == 0) {
      double rel = 0.0;
      for (int i = 0; i < cfg->rays; ++i) {
        const double e = (sum[i] / done - d->rays[i].T) / d->rays[i].T;
        rel += e * e / cfg->rays;
        out->e2[(size_t)out->n * cfg->rays + i] = e * e;
      }
      out->evals[out->n] = (double)tr.counts.evaluations / cfg->rays;
      out->relmse[out->n++] = rel;
    }
  }
  const int half = cfg->passes - cfg->passes / 2;
  out->tail_relmse = 0.0;
  for (int i = 0; i < cfg->rays; ++i) {
    const double e = (tail[i] / half - d->rays[i].T) / d->rays[i].T;
    out->e2_tail[i] = e * e;
    out->tail_relmse += e * e / cfg->rays;
  }
  out->tail_evals = (double)tr.counts.evaluations / cfg->rays - tail_start;
  pnt_schedule_destroy(sched);
  free(sum);
  free(tail);
  free(s.b);
  free(true_lowest);
  free(written);
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(g);
}

typedef struct job {
  const config *cfg;
  medium_data *d;
  int method; /* -1: prepare the medium */
  curve *out;
} job;

static void job_item(void *context, int i) {
  job *j = &((job *)context)[i];
  if (j->method < 0) prepare(j->cfg, j->d);
  else run_method(j->cfg, j->d, j->method, j->out);
}

static void usage(void) {
  fprintf(stderr, "usage: pnt-experiments-residual [--out DIR] [--rays R (1024)] [--passes P "
                  "(256, a power of 2)] [--res N (8)] [--delta-abs A (0.2)]\n"
                  "         [--methods a,b,...] [--threads T (2)] [--seed S (0)] [--boot B (200)]\n"
                  "         [--media a,b,...]\nmethods:");
  for (int k = 0; k < M_COUNT; ++k) fprintf(stderr, " %s", method_name[k]);
  fprintf(stderr, "\n");
}

static int parse_methods(const char *list, int run[M_COUNT]) {
  return bench_parse_names(list, method_name, M_COUNT, run);
}

/* relMSE of method a over method b at the evaluations the cheaper of the
 * two reached after all passes. */
static double ratio_at_equal(const curve *a, const curve *b) {
  if (!a->n || !b->n) return NAN;
  const double ea = a->evals[a->n - 1], eb = b->evals[b->n - 1];
  const double budget = ea < eb ? ea : eb;
  return relmse_at(a, budget) / relmse_at(b, budget);
}

/* The same ratio over the rays w (a resample; NULL: all rays): means of the
 * per ray errors at the logged passes, interpolated as relmse_at. */
static double mean_w(const double *e2, const int *w, int rays) {
  double s = 0.0;
  for (int i = 0; i < rays; ++i) s += e2[w ? w[i] : i];
  return s / rays;
}
static double at_budget_w(const curve *c, double budget, const int *w, int rays) {
  curve t = *c;
  for (int k = 0; k < c->n; ++k) t.relmse[k] = mean_w(c->e2 + (size_t)k * rays, w, rays);
  return relmse_at(&t, budget);
}
static double ratio_w(const curve *a, const curve *b, const int *w, int rays) {
  const double ea = a->evals[a->n - 1], eb = b->evals[b->n - 1];
  const double budget = ea < eb ? ea : eb;
  return at_budget_w(a, budget, w, rays) / at_budget_w(b, budget, w, rays);
}
/* relMSE x evaluations of the second-half average, a over b (equal cost
 * when both fall as 1/evaluations: the learning passes left out). */
static double tail_w(const curve *a, const curve *b, const int *w, int rays) {
  return mean_w(a->e2_tail, w, rays) * a->tail_evals / (mean_w(b->e2_tail, w, rays) * b->tail_evals);
}
static int cmp_double(const void *x, const void *y) {
  const double a = *(const double *)x, b = *(const double *)y;
  return (a > b) - (a < b);
}
/* 2.5% and 97.5% bootstrap quantiles of f over resamples of the rays. */
static void boot_interval(double (*f)(const curve *, const curve *, const int *, int),
                          const curve *a, const curve *b, int rays, int n, unsigned seed,
                          double *lo, double *hi) {
  *lo = *hi = NAN;
  if (n < 2) return;
  int *w = malloc(sizeof(int) * (size_t)rays);
  double *v = malloc(sizeof(double) * (size_t)n);
  uint64_t st = 0xB0075ull + seed;
  int k = 0;
  for (int r = 0; r < n; ++r) {
    for (int i = 0; i < rays; ++i) w[i] = (int)(bench_uniform(&st) * rays);
    const double x = f(a, b, w, rays);
    if (x == x) v[k++] = x;
  }
  if (k >= 2) {
    qsort(v, (size_t)k, sizeof(double), cmp_double);
    *lo = v[(int)(0.025 * (k - 1))];
    *hi = v[(int)(0.975 * (k - 1) + 0.5)];
  }
  free(w);
  free(v);
}

static int parse_media(const char *list, int media[N_MEDIA]) {
  const char *names[N_MEDIA];
  for (int k = 0; k < N_MEDIA; ++k) names[k] = medium_name(k);
  return bench_parse_names(list, names, N_MEDIA, media);
}

int main(int argc, char **argv) {
  config cfg = {"out/experiments/residual", 1024, 256, 2, 8, 0.2f, {0}, 0, {0}, 200};
  for (int k = 0; k < M_COUNT; ++k) cfg.run[k] = 1;
  for (int k = 0; k < N_MEDIA; ++k) cfg.media[k] = 1;
  for (int i = 1; i < argc; ++i) {
    if (!strcmp(argv[i], "--out") && i + 1 < argc) cfg.out = argv[++i];
    else if (!strcmp(argv[i], "--rays") && i + 1 < argc) cfg.rays = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--passes") && i + 1 < argc) cfg.passes = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--res") && i + 1 < argc) cfg.res = (unsigned)atoi(argv[++i]);
    else if (!strcmp(argv[i], "--delta-abs") && i + 1 < argc) cfg.delta = (float)atof(argv[++i]);
    else if (!strcmp(argv[i], "--threads") && i + 1 < argc) cfg.threads = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--seed") && i + 1 < argc) cfg.seed = (unsigned)atoi(argv[++i]);
    else if (!strcmp(argv[i], "--boot") && i + 1 < argc) cfg.boot = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--media") && i + 1 < argc) {
      if (!parse_media(argv[++i], cfg.media)) {
        usage();
        return 2;
      }
    }
    else if (!strcmp(argv[i], "--methods") && i + 1 < argc) {
      if (!parse_methods(argv[++i], cfg.run)) {
        usage();
        return 2;
      }
    } else {
      usage();
      return 2;
    }
  }
  if (cfg.rays < 1 || cfg.passes < 1 || (cfg.passes & (cfg.passes - 1)) ||
      cfg.passes >= (1 << (MAX_LOG - 1)) || cfg.res < 1 || cfg.res > 128 ||
      !(cfg.delta > 0.0f && cfg.delta < INFINITY) || cfg.boot < 0 || cfg.boot > 100000) {
    usage();
    return 2;
  }
  char path[4096];
  snprintf(path, sizeof path, "%s/residual.csv", cfg.out);
  FILE *csv = fopen(path, "w");
  if (!csv) {
    fprintf(stderr, "cannot write %s\n", path);
    return 1;
  }
  static medium_data media[N_MEDIA];
  static curve curves[N_MEDIA][M_COUNT];
  static job jobs[N_MEDIA * (M_COUNT + 1)];
  int n_jobs = 0;
  for (int mi = 0; mi < N_MEDIA; ++mi) {
    media[mi].index = mi;
    if (cfg.media[mi]) jobs[n_jobs++] = (job){&cfg, &media[mi], -1, NULL};
  }
  bench_parallel_for(n_jobs, cfg.threads, job_item, jobs);
  n_jobs = 0;
  for (int mi = 0; mi < N_MEDIA; ++mi)
    for (int k = 0; k < M_COUNT; ++k)
      if (cfg.run[k] && cfg.media[mi]) jobs[n_jobs++] = (job){&cfg, &media[mi], k, &curves[mi][k]};
  bench_parallel_for(n_jobs, cfg.threads, job_item, jobs);

  fprintf(csv, "medium,method,passes,evals_per_ray,relmse\n");
  for (int mi = 0; mi < N_MEDIA; ++mi)
    for (int k = 0; k < M_COUNT; ++k)
      if (cfg.run[k] && cfg.media[mi])
        for (int j = 0; j < curves[mi][k].n; ++j)
          fprintf(csv, "%s,%s,%d,%.6g,%.6g\n", medium_name(mi), method_name[k], 1 << j,
                  curves[mi][k].evals[j], curves[mi][k].relmse[j]);
  fclose(csv);

  printf("pnt-experiments-residual: %d rays x %d passes, %u^3 grid, progressive from 0.01, "
         "delta %g\n\n",
         cfg.rays, cfg.passes, cfg.res, (double)cfg.delta);
  printf("Evaluations per ray after %d passes, and relMSE at those evaluations\n", cfg.passes);
  printf("%-10s", "medium");
  for (int k = 0; k < M_COUNT; ++k)
    if (cfg.run[k]) printf(" %11.11s %9s", method_label[k], "relMSE");
  printf("\n");
  for (int mi = 0; mi < N_MEDIA; ++mi) {
    if (!cfg.media[mi]) continue;
    printf("%-10s", medium_name(mi));
    for (int k = 0; k < M_COUNT; ++k) {
      if (!cfg.run[k]) continue;
      const curve *c = &curves[mi][k];
      printf(" %11.1f %9.2e", c->evals[c->n - 1], c->relmse[c->n - 1]);
    }
    printf("\n");
  }
  printf("\nrelMSE ratios at equal evaluations (the cheaper method's after %d passes; "
         "< 1: residual better)\n%-10s",
         cfg.passes, "medium");
  static const int num[] = {M_RESID_PROG, M_RESID_DEF, M_RESID_MID, M_RESID_NOMARGIN,
                            M_RESID_ORACLE};
  static const int den[] = {M_RATIO_PROG, M_RATIO_DEF, M_RATIO_DEF, M_RATIO_DEF,
                            M_RATIO_ORACLE};
  static const char *ratio_name[] = {"resid/ratio-prog", "resid/ratio-def", "mid/ratio-def",
                                     "nomargin/ratio-def", "resid/ratio-or"};
  for (int r = 0; r < 5; ++r)
    if (cfg.run[num[r]] && cfg.run[den[r]]) printf(" %18s", ratio_name[r]);
  printf("\n");
  for (int mi = 0; mi < N_MEDIA; ++mi) {
    if (!cfg.media[mi]) continue;
    printf("%-10s", medium_name(mi));
    for (int r = 0; r < 5; ++r)
      if (cfg.run[num[r]] && cfg.run[den[r]])
        printf(" %18.3f", ratio_at_equal(&curves[mi][num[r]], &curves[mi][den[r]]));
    printf("\n");
  }
  /* Uncertainty: bootstrap over the rays (the grid's learning is not
   * resampled: run other --seed values for that), and the second-half
   * efficiency ratio. DIR/ratios.csv holds the same. */
  snprintf(path, sizeof path, "%s/ratios.csv", cfg.out);
  FILE *rc = fopen(path, "w");
  if (rc) fprintf(rc, "seed,rays,medium,ratio,value,lo,hi,tail,tail_lo,tail_hi\n");
  printf("\nthe same with a %d-resample bootstrap 95%% interval over rays, and "
         "tail = relMSE x evaluations of the average of passes %d..%d (learning left out)\n",
         cfg.boot, cfg.passes / 2 + 1, cfg.passes);
  for (int mi = 0; mi < N_MEDIA; ++mi) {
    if (!cfg.media[mi]) continue;
    for (int r = 0; r < 5; ++r) {
      if (!cfg.run[num[r]] || !cfg.run[den[r]]) continue;
      const curve *a = &curves[mi][num[r]], *b = &curves[mi][den[r]];
      double lo, hi, tlo, thi;
      const double v = ratio_at_equal(a, b), t = tail_w(a, b, NULL, cfg.rays);
      boot_interval(ratio_w, a, b, cfg.rays, cfg.boot, cfg.seed, &lo, &hi);
      boot_interval(tail_w, a, b, cfg.rays, cfg.boot, cfg.seed, &tlo, &thi);
      printf("%-10s %-18s %8.3f [%7.3f, %7.3f]   tail %8.3f [%7.3f, %7.3f]\n", medium_name(mi),
             ratio_name[r], v, lo, hi, t, tlo, thi);
      if (rc)
        fprintf(rc, "%u,%d,%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", cfg.seed, cfg.rays,
                medium_name(mi), ratio_name[r], v, lo, hi, t, tlo, thi);
    }
  }
  if (rc) fclose(rc);
  printf("(targets of issue 21 for resid over ratio with learned majorants: <= 0.67 on\n"
         " constant, ramp, sine, gaussians, cloud; <= 1.1 on shell, peaks, core)\n");
  for (int mi = 0; mi < N_MEDIA; ++mi) {
    free(media[mi].voxels);
    free(media[mi].rays);
    free(media[mi].cell_max);
    free(media[mi].cell_min);
    free(media[mi].cell_mean);
    for (int k = 0; k < M_COUNT; ++k) {
      free(curves[mi][k].e2);
      free(curves[mi][k].e2_tail);
    }
  }
  return 0;
}
