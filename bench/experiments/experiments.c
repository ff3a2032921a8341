/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt-experiments — the paper's central comparison on the standard test
 * media (adapters/media) with the scalar trackers (adapters/trackers).
 *
 * A "pass" is one ratio-tracking transmittance sample for each of R fixed
 * rays (one sample per pixel of an R-pixel image); the answer per ray is the
 * average of its passes, compared with the exact transmittance.
 *
 *  1. relMSE vs density evaluations per ray, for ratio tracking with
 *     oracle     the exact per-cell maxima (8^3 grid by default), FIXED mode;
 *     conserv    one constant majorant, 4x the true maximum, FIXED;
 *     lowfixed   half the oracle grid, FIXED (non-bounding, no clamp);
 *     prog       progressive from 0.01 (delta 0.2), walk on after weight 0;
 *     prog-stop  progressive, stop at weight 0;
 *     prog-adapt progressive with adaptive ratio tracking (walk on);
 *     prog-probe, prog-adapt-probe: prog / prog-adapt with discovery probes
 *                (pnt_tracker.probe_rate; not in the paper), whose
 *                evaluations count like any other;
 *     default    pnt-render's defaults: prog with probes 0.1, discovery
 *                rounds over the rays before pass 1 (pnt_tracker_discover,
 *                16 evaluations per cell) and the warm-up rule
 *                (pnt_schedule.h); --passes P passes enter the average,
 *                and discovery and warm-up evaluations count;
 *     learn      default on a grid that learns coarse-to-fine
 *                (pnt_grid_set_learning, PNT_LEARN_DEFAULT | REINFER:
 *                unobserved cells inferred from the smallest block with
 *                observed cells, re-inferred each pass, tightening) with
 *                discovery by points per ray
 *                (pnt_tracker_discover_points) within one evaluation per
 *                ray for all rounds, whatever the cell count (pnt-render's
 *                defaults on such grids).
 *  2. majorant discovery from 0.01: non-bounding cells (majorant below the
 *     cell's true maximum), their fraction, cells still at the initial
 *     majorant and the tentative points they get, and the clamp rate per
 *     pass.
 *  3. bias of the progressive running averages: exact, from the clamped
 *     medium's transmittance of every pass (E[pass] = exp(-int min(mu,
 *     mu_bar))), and the measured error.
 *
 * Usage: pnt-experiments [--out DIR] [--rays R] [--passes P] [--res N]
 *                        [--delta-abs A] [--delta-rel R]   (update policy)
 *                        [--probe-rate C] [--probe-decay A] (probe methods)
 *                        [--methods a,b,...]               (default: all)
 *                        [--threads T]       (runs in parallel, default 2)
 * Writes DIR/relmse.csv, DIR/discovery.csv, DIR/bias.csv and prints tables.
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, open_memstream */
#include <pnt/pnt.h>
#include <pnt/pnt_media.h>
#include <pnt/pnt_trackers.h>

#include "bench_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum {
  M_ORACLE,
  M_CONSERV,
  M_LOWFIXED,
  M_PROG,
  M_PROG_STOP,
  M_PROG_ADAPT,
  M_PROG_PROBE,
  M_PROG_ADAPT_PROBE,
  M_DEFAULT,
  M_LEARN,
  M_RUN_COUNT,
  /* derived from the prog-probe run: the average of passes 2..N (pass 1,
   * run at 0.01 everywhere, only discovers); its evaluations include pass 1 */
  M_PROBE_SKIP1 = M_RUN_COUNT,
  M_COUNT
};
static const char *method_name[M_COUNT] = {
    "oracle",     "conserv",          "lowfixed",   "prog",      "prog-stop",
    "prog-adapt", "prog-probe",       "prog-adapt-probe", "default", "learn", "probe-skip1"};
/* Column labels of the printed tables (11 characters at most). */
static const char *method_label[M_COUNT] = {
    "oracle",     "conserv",    "lowfixed",    "prog",       "prog-stop",
    "prog-adapt", "prog-probe", "adapt-probe", "default", "learn", "probe-skip1"};
/* Progressive methods (from 0.01); the others use a fixed grid. */
static int is_progressive(int method) { return method >= M_PROG && method < M_RUN_COUNT; }
static int uses_probes(int method) {
  return method == M_PROG_PROBE || method == M_PROG_ADAPT_PROBE || method == M_DEFAULT ||
         method == M_LEARN;
}
/* The methods with pnt-render's discovery and warm-up schedule. */
static int uses_schedule(int method) { return method == M_DEFAULT || method == M_LEARN; }
static int uses_adaptive(int method) {
  return method == M_PROG_ADAPT || method == M_PROG_ADAPT_PROBE;
}

typedef struct config {
  const char *out;
  int rays;
  int passes; /* a power of two */
  unsigned res;
  int bias_rays; /* rays with the exact per-pass bias */
  float probe_rate, probe_decay;
  int run[M_COUNT]; /* which methods run (--methods); run[M_PROBE_SKIP1] follows prog-probe */
  int threads;      /* runs in parallel (--threads) */
} config;

typedef struct ray {
  float o[3], d[3];
  double T;
} ray;

/* Budgets (evaluations per ray) of the equal-evaluation table; rows no
 * method reaches are not printed. */
static const double budgets[] = {8, 64, 256, 1024, 4096, 16384};
#define N_BUDGETS 6
#define MAX_LOG 16 /* passes up to 2^15 */

typedef struct curve {
  int n;
  double evals[MAX_LOG]; /* cumulative evaluations per ray at pass 2^k */
  double relmse[MAX_LOG];
  double nonbounding[MAX_LOG]; /* progressive: fraction of cells at pass 2^k */
  double initial[MAX_LOG];     /* progressive: fraction still at 0.01        */
  double initial_tentative[MAX_LOG]; /* progressive: m0 x chord in those, per ray */
  double probes[MAX_LOG];      /* progressive: probes per ray in pass 2^k    */
  double est_evals[MAX_LOG];   /* estimator evaluations per ray in pass 2^k  */
  double clamp_rate[MAX_LOG];  /* progressive: clamps / evaluations in it   */
  double bias[MAX_LOG];        /* progressive: exact relative bias of the average */
  double error[MAX_LOG];       /* progressive: measured relative error       */
  int last_clamp_pass;         /* progressive: last pass with a clamp (1-based) */
  double probe_share;          /* probes / evaluations over all passes       */
} curve;

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Rays between random points of [-0.1, 1.1]^3 that cross the medium. */
static void make_rays(const pnt_medium *m, ray *rays, int n, uint64_t seed) {
  for (int i = 0; i < n;) {
    ray *r = &rays[i];
    for (int k = 0; k < 3; ++k) {
      const float a = (float)(-0.1 + 1.2 * bench_uniform(&seed));
      const float b = (float)(-0.1 + 1.2 * bench_uniform(&seed));
      r->o[k] = a;
      r->d[k] = b - a;
    }
    double tau;
    pnt_medium_optical_depth(m, r->o, r->d, 0.0, 1.0, &tau, NULL);
    if (tau <= 0.0) continue; /* misses the support: nothing to estimate */
    r->T = exp(-tau);
    ++i;
  }
}

/* The update policy of every progressive grid (--delta-abs, --delta-rel). */
static float g_delta_absolute = 0.2f, g_delta_relative = 0.0f;

static pnt_grid *new_grid(unsigned res, float initial) {
  pnt_grid_desc d;
  pnt_grid_desc_init_box(&d, NULL, NULL, res);
  d.initial_majorant = initial;
  d.delta_absolute = g_delta_absolute;
  d.delta_relative = g_delta_relative;
  pnt_grid *g = NULL;
  if (pnt_grid_create(&d, &g) != PNT_OK) {
    fprintf(stderr, "pnt_grid_create: %s\n", pnt_last_error_message());
    exit(1);
  }
  return g;
}

/* Exact bias bookkeeping for one ray: the majorants along it at the last
 * computation of its clamped transmittance (recomputed only on change). */
typedef struct bias_ray {
  uint32_t n_cells;
  uint32_t *cells;
  float *majorants;
  double Tc;
} bias_ray;

static void bias_ray_init(bias_ray *b, const pnt_grid *g, const ray *r) {
  pnt_segment_iterator it;
  pnt_segment s;
  uint32_t cap = 64;
  b->n_cells = 0;
  b->cells = malloc(sizeof(uint32_t) * cap);
  pnt_segment_iterator_init(&it, g, r->o, r->d, 0.0f, 1.0f);
  while (pnt_segment_iterator_next(&it, &s)) {
    if (b->n_cells == cap) b->cells = realloc(b->cells, sizeof(uint32_t) * (cap *= 2));
    b->cells[b->n_cells++] = s.cell;
  }
  b->majorants = calloc(b->n_cells ? b->n_cells : 1, sizeof(float));
  b->Tc = -1.0;
}

static double bias_ray_Tc(bias_ray *b, const pnt_medium *m, const pnt_grid *g, const ray *r) {
  int changed = b->Tc < 0.0;
  for (uint32_t i = 0; i < b->n_cells; ++i) {
    const float v = pnt_grid_majorant(g, b->cells[i]);
    if (v != b->majorants[i]) changed = 1;
    b->majorants[i] = v;
  }
  if (changed) {
    double tau = 0.0;
    pnt_medium_grid_clamped_depth(m, g, r->o, r->d, 0.0f, 1.0f, &tau, NULL);
    b->Tc = exp(-tau);
  }
  return b->Tc;
}

/* Expected tentative points per ray that this pass's estimator puts in
 * cells still at the initial majorant m0: m0 x their chord (in t). This is
 * all a rate-m tracker can ever see of such a cell's excess. */
static double initial_tentative_per_ray(const pnt_grid *g, const ray *rays, int n, float m0) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    pnt_segment_iterator it;
    pnt_segment s;
    pnt_segment_iterator_init(&it, g, rays[i].o, rays[i].d, 0.0f, 1.0f);
    while (pnt_segment_iterator_next(&it, &s))
      if (s.majorant == m0) sum += (double)m0 * (double)(s.t1 - s.t0);
  }
  return sum / n;
}

/* log-log interpolation of a curve at `budget` evaluations; NAN outside. */
static double relmse_at(const curve *c, double budget) {
  return bench_relmse_at(c->evals, c->relmse, c->n, budget);
}

typedef struct files {
  FILE *relmse, *discovery, *bias;
} files;

/* The default method's discovery rounds over the rays (pnt_schedule.h). */
/* per_ray: points per ray (pnt_tracker_discover_points, learn), else per
 * segment (pnt_tracker_discover, default). */
static void run_discovery(pnt_tracker *tr, pnt_grid *g, pnt_recorder *rec, pnt_schedule *s,
                          const ray *rays, int n, int per_ray) {
  while (pnt_schedule_discovering(s)) {
    const uint32_t points = pnt_schedule_discovery_points(s);
    /* round 1 within a third of the budget: every k-th ray (as pnt-render) */
    pnt_schedule_desc sd;
    pnt_schedule_get_desc(s, &sd);
    const double budget = sd.discovery_budget;
    const int step = per_ray && budget > 0 && n > budget / 3.0 ? (int)ceil(3.0 * n / budget) : 1;
    for (int i = 0; i < n; i += step) {
      pnt_rng rng;
      pnt_rng_init(&rng, 77, (uint32_t)i, pnt_schedule_rounds(s), 0x80000000u);
      if (per_ray)
        pnt_tracker_discover_points(tr, rays[i].o, rays[i].d, 0.0f, 1.0f, points, &rng, NULL,
                                    NULL);
      else
        pnt_tracker_discover(tr, rays[i].o, rays[i].d, 0.0f, 1.0f, points, &rng, NULL);
    }
    pnt_pass_stats st;
    pnt_grid_end_pass(g, &rec, 1, &st);
    pnt_schedule_end_round(s, &st);
  }
}

/* Runs one method on one medium; fills its curve (and for prog-probe the
 * derived probe-skip1 curve `skip`) and, for the progressive methods, writes
 * the discovery (and for prog, prog-probe the bias) rows. */
static void run_method(const config *cfg, const pnt_medium *m, int method, const ray *rays,
                       const float *cell_max, float global_max, files *f, curve *out,
                       curve *skip) {
  const float m0 = 0.01f;
  pnt_grid *g = new_grid(cfg->res, m0);
  const uint32_t n_cells = pnt_grid_cell_count(g);
  const int progressive = is_progressive(method);
  if (method == M_LEARN) {
    pnt_learn_desc ld;
    pnt_learn_desc_init(&ld);
    ld.flags |= PNT_LEARN_REINFER; /* as pnt-render's --learning full */
    pnt_grid_set_learning(g, &ld);
  }
  if (method == M_ORACLE || method == M_LOWFIXED) {
    float *v = malloc(sizeof(float) * n_cells);
    for (uint32_t c = 0; c < n_cells; ++c) {
      const float x = method == M_ORACLE ? cell_max[c] * (1.0f + 1e-5f) : 0.5f * cell_max[c];
      v[c] = x > 1e-3f ? x : 1e-3f;
    }
    pnt_grid_set_majorants(g, v, n_cells);
    free(v);
  } else if (method == M_CONSERV) {
    pnt_grid_fill(g, 4.0f * global_max);
  }
  pnt_recorder *rec = NULL;
  pnt_recorder_create(g, &rec);
  pnt_tracker tr;
  pnt_tracker_init(&tr, g, pnt_medium_density_fn, (void *)m);
  tr.mode = progressive ? PNT_MAJORANT_PROGRESSIVE : PNT_MAJORANT_FIXED;
  tr.recorder = rec;
  tr.walk_on = method != M_PROG_STOP;
  if (uses_probes(method)) {
    tr.probe_rate = uses_schedule(method) ? 0.1f : cfg->probe_rate;
    tr.probe_decay = uses_schedule(method) ? 1.0f : cfg->probe_decay;
  }
  pnt_schedule *sched = NULL;
  pnt_schedule_desc sd;
  pnt_schedule_desc_init(&sd);
  sd.discovery_budget = method == M_LEARN ? 1.0 * cfg->rays : 16.0 * n_cells;
  if (!uses_schedule(method)) sd.discovery_rounds = 0, sd.warmup = 0;
  if (pnt_schedule_create(&sd, (uint64_t)cfg->passes, &sched) != PNT_OK) {
    fprintf(stderr, "experiments: %s\n", pnt_last_error_message());
    exit(1);
  }
  if (uses_schedule(method))
    run_discovery(&tr, g, rec, sched, rays, cfg->rays, method == M_LEARN);
  const pnt_transmittance_estimator est =
      uses_adaptive(method) ? PNT_ESTIMATOR_ADAPTIVE_RATIO : PNT_ESTIMATOR_RATIO;

  double *sum = calloc((size_t)cfg->rays, sizeof(double));
  double *sum_skip = calloc((size_t)cfg->rays, sizeof(double)); /* passes 2..N */
  if (skip) skip->n = 0;
  bias_ray *br = NULL;
  double bias_sum = 0.0;
  if (method == M_PROG || method == M_PROG_PROBE || uses_schedule(method)) { /* table 3 */
    br = calloc((size_t)cfg->bias_rays, sizeof(bias_ray));
    for (int i = 0; i < cfg->bias_rays; ++i) bias_ray_init(&br[i], g, &rays[i]);
  }
  out->n = 0;
  out->last_clamp_pass = 0;
  int entered = 0; /* passes in the average (all but the default's warm-up) */
  for (int p = 0; entered < cfg->passes; ++p) {
    const int enters = pnt_schedule_pass_weight(sched, 1.0) > 0.0;
    if (br && enters) /* E[this pass] per ray, before the pass changes the grid */
      for (int i = 0; i < cfg->bias_rays; ++i)
        bias_sum += (bias_ray_Tc(&br[i], m, g, &rays[i]) - rays[i].T) / rays[i].T;
    const uint64_t evals_before = tr.counts.evaluations, probes_before = tr.counts.probes;
    entered += enters;
    /* the count of passes in the average is a power of two */
    const int logged = enters && ((entered & (entered - 1)) == 0);
    const double initial_tentative = /* a diagnostic: only at logged passes */
        progressive && logged ? initial_tentative_per_ray(g, rays, cfg->rays, m0) : NAN;
    for (int i = 0; i < cfg->rays; ++i) {
      pnt_rng rng;
      pnt_rng_init(&rng, (uint64_t)method + 1u, (uint32_t)i, (uint32_t)p, 0);
      float x = 0.0f;
      pnt_estimate_transmittance(&tr, est, rays[i].o, rays[i].d, 0.0f, 1.0f, &rng, &x);
      if (enters) sum[i] += x;
      if (p > 0) sum_skip[i] += x;
    }
    pnt_pass_stats st;
    memset(&st, 0, sizeof st);
    uint32_t nonbounding = 0, at_initial = 0;
    if (progressive) {
      for (uint32_t c = 0; c < n_cells; ++c) {
        nonbounding += pnt_grid_majorant(g, c) < cell_max[c];
        at_initial += pnt_grid_majorant(g, c) == m0;
      }
      pnt_grid_end_pass(g, &rec, 1, &st);
      pnt_schedule_end_pass(sched, &st, 1.0);
      if (st.clamps > 0) out->last_clamp_pass = p + 1;
    }
    const int n_done = entered;
    if (logged) {
      double rel = 0.0, err = 0.0;
      for (int i = 0; i < cfg->rays; ++i) {
        const double e = (sum[i] / n_done - rays[i].T) / rays[i].T;
        rel += e * e / cfg->rays;
      }
      for (int i = 0; i < cfg->bias_rays; ++i)
        err += (sum[i] / n_done - rays[i].T) / rays[i].T / cfg->bias_rays;
      out->evals[out->n] = (double)tr.counts.evaluations / cfg->rays;
      out->relmse[out->n] = rel;
      const double pass_evals =
          (double)(tr.counts.evaluations - evals_before - (tr.counts.probes - probes_before));
      out->nonbounding[out->n] = (double)nonbounding / n_cells;
      out->initial[out->n] = (double)at_initial / n_cells;
      out->initial_tentative[out->n] = initial_tentative;
      out->probes[out->n] = (double)(tr.counts.probes - probes_before) / cfg->rays;
      out->est_evals[out->n] = pass_evals / cfg->rays;
      out->clamp_rate[out->n] = pass_evals > 0 ? (double)st.clamps / pass_evals : 0.0;
      out->bias[out->n] = br ? bias_sum / cfg->bias_rays / n_done : NAN;
      out->error[out->n] = err;
      out->n++;
      fprintf(f->relmse, "%s,%s,%d,%.6g,%.6g\n", pnt_medium_kind_name(m->kind),
              method_name[method], n_done, (double)tr.counts.evaluations / cfg->rays, rel);
      if (skip && n_done > 1) {
        double rel_skip = 0.0;
        for (int i = 0; i < cfg->rays; ++i) {
          const double e = (sum_skip[i] / (n_done - 1) - rays[i].T) / rays[i].T;
          rel_skip += e * e / cfg->rays;
        }
        skip->evals[skip->n] = out->evals[out->n - 1];
        skip->relmse[skip->n++] = rel_skip;
        fprintf(f->relmse, "%s,%s,%d,%.6g,%.6g\n", pnt_medium_kind_name(m->kind),
                method_name[M_PROBE_SKIP1], n_done, (double)tr.counts.evaluations / cfg->rays,
                rel_skip);
      }
      if (br)
        fprintf(f->bias, "%s,%s,%d,%.6g,%.6g\n", pnt_medium_kind_name(m->kind),
                method_name[method], n_done, bias_sum / cfg->bias_rays / n_done, err);
    }
    if (progressive) {
      const double pass_evals = (double)(tr.counts.evaluations - evals_before);
      const double pass_probes = (double)(tr.counts.probes - probes_before);
      /* clamp rate: clamps of the estimator's evaluations (probes excluded) */
      const double est_evals = pass_evals - pass_probes;
      fprintf(f->discovery, "%s,%s,%d,%u,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
              pnt_medium_kind_name(m->kind), method_name[method], p + 1, nonbounding,
              (double)nonbounding / n_cells, est_evals > 0 ? (double)st.clamps / est_evals : 0.0,
              pass_evals / cfg->rays, (double)at_initial / n_cells, initial_tentative,
              pass_probes / cfg->rays);
    }
  }
  out->probe_share =
      tr.counts.evaluations ? (double)tr.counts.probes / (double)tr.counts.evaluations : 0.0;
  if (br) {
    for (int i = 0; i < cfg->bias_rays; ++i) {
      free(br[i].cells);
      free(br[i].majorants);
    }
    free(br);
  }
  free(sum);
  free(sum_skip);
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(g);
  pnt_schedule_destroy(sched);
}

static FILE *open_csv(const char *dir, const char *name, const char *header) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "cannot write %s\n", path);
    exit(1);
  }
  fprintf(f, "%s\n", header);
  return f;
}

/* A growing in-memory CSV fragment (one per run and file), so runs can go
 * in parallel and the files still list them in order. */
typedef struct text {
  char *text;
  size_t size;
} text;

/* One medium: its rays and true cell maxima, shared read-only by its runs. */
typedef struct medium_data {
  uint32_t index;
  pnt_medium m;
  float *voxels;
  ray *rays;
  float *cell_max;
  float global_max;
  pnt_medium_accuracy how;
} medium_data;

static void prepare_medium(const config *cfg, medium_data *d) {
  d->voxels = malloc(sizeof(float) * PNT_MEDIUM_STANDARD_VOXEL_COUNT);
  pnt_medium_standard(d->index, &d->m, d->voxels);
  d->rays = malloc(sizeof(ray) * (size_t)cfg->rays);
  make_rays(&d->m, d->rays, cfg->rays, 1234 + d->index);
  /* true per-cell maxima (the cloud: dense-sampled estimate) */
  pnt_grid *g = new_grid(cfg->res, 0.01f);
  const uint32_t n_cells = pnt_grid_cell_count(g);
  d->cell_max = malloc(sizeof(float) * n_cells);
  d->global_max = 0.0f;
  d->how = PNT_MEDIUM_EXACT;
  for (uint32_t c = 0; c < n_cells; ++c) {
    float lo[3], hi[3];
    pnt_grid_cell_bounds(g, c, lo, hi);
    pnt_medium_box_max(&d->m, lo, hi, &d->cell_max[c], &d->how);
    if (d->cell_max[c] > d->global_max) d->global_max = d->cell_max[c];
  }
  pnt_grid_destroy(g);
}

static void free_medium(medium_data *d) {
  free(d->voxels);
  free(d->rays);
  free(d->cell_max);
}

/* One (medium, method) run; `skip` is the derived probe-skip1 curve. */
typedef struct run_job {
  const config *cfg;
  const medium_data *medium;
  int method;
  curve *out, *skip;
  text rows[3]; /* relmse, discovery, bias */
  double seconds;
} run_job;

static void run_job_run(run_job *job) {
  const double t0 = now();
  const medium_data *d = job->medium;
  files f;
  f.relmse = open_memstream(&job->rows[0].text, &job->rows[0].size);
  f.discovery = open_memstream(&job->rows[1].text, &job->rows[1].size);
  f.bias = open_memstream(&job->rows[2].text, &job->rows[2].size);
  if (!f.relmse || !f.discovery || !f.bias) {
    fprintf(stderr, "out of memory\n");
    exit(1);
  }
  run_method(job->cfg, &d->m, job->method, d->rays, d->cell_max, d->global_max, &f, job->out,
             job->skip);
  fclose(f.relmse);
  fclose(f.discovery);
  fclose(f.bias);
  job->seconds = now() - t0;
}

/* Work items, in the order given: the medium preparations, then the runs. */
typedef struct work_queue {
  const config *cfg;
  medium_data *media;
  uint32_t n_media;
  run_job **runs; /* in start order: slowest media first */
  uint32_t n_runs;
} work_queue;

static void work_item(void *context, int i) {
  work_queue *q = context;
  if ((uint32_t)i < q->n_media) prepare_medium(q->cfg, &q->media[i]);
  else run_job_run(q->runs[(uint32_t)i - q->n_media]);
}

/* Runs the queue's items on `threads` threads (the caller's included). */
static void run_parallel(work_queue *q, int threads) {
  bench_parallel_for((int)(q->n_media + q->n_runs), threads, work_item, q);
}

static void usage(void) {
  fprintf(stderr,
          "usage: pnt-experiments [--out DIR] [--rays R] [--passes P (power of 2)] [--res N]\n"
          "         [--delta-abs A (0.2)] [--delta-rel R (0)] [--probe-rate C (0.25)]\n"
          "         [--probe-decay A (1)] [--methods m1,m2,... (default all)]\n"
          "         [--threads T (2; runs in parallel)]\n"
          "methods:");
  for (int k = 0; k < M_RUN_COUNT; ++k) fprintf(stderr, " %s", method_name[k]);
  fprintf(stderr, "\n(probe-skip1, the prog-probe average without pass 1, comes with prog-probe)\n");
}

/* --methods: a comma-separated list of method names; 0 on an unknown one.
 * The derived methods (past M_RUN_COUNT) are not names a user lists. */
static int parse_methods(const char *list, int run[M_COUNT]) {
  for (int k = M_RUN_COUNT; k < M_COUNT; ++k) run[k] = 0;
  return bench_parse_names(list, method_name, M_RUN_COUNT, run);
}

/* Prints "%11.3e" or "-" for a missing value. */
static void print_value(double v, const char *fmt) {
  if (isnan(v)) printf(" %11s", "-");
  else printf(fmt, v);
}

/* Tables 2b and 3: one row (printer) per medium and progressive method run. */
typedef void (*row_printer)(const curve *c, const char *medium, const char *method);

static void print_progressive_rows(const config *cfg,
                                   curve curves[PNT_MEDIUM_STANDARD_COUNT][M_COUNT],
                                   float *voxels, row_printer row) {
  for (uint32_t mi = 0; mi < PNT_MEDIUM_STANDARD_COUNT; ++mi) {
    pnt_medium m;
    pnt_medium_standard(mi, &m, voxels);
    for (int method = M_PROG; method < M_COUNT; ++method)
      if (cfg->run[method] && (method == M_PROG || method == M_PROG_PROBE || uses_schedule(method)))
        row(&curves[mi][method], pnt_medium_kind_name(m.kind), method_name[method]);
  }
}

static void print_discovery_row(const curve *c, const char *medium, const char *method) {
  printf("%-10s %-16s", medium, method);
  for (int k = 0; k < c->n; k += 2)
    printf("  %6.4f/%5.3f/%5.2f", c->initial_tentative[k], c->probes[k], c->est_evals[k]);
  printf("\n");
}

static void print_bias_row(const curve *c, const char *medium, const char *method) {
  printf("%-10s %-16s %-6s", medium, method, "bias");
  for (int k = 0; k < c->n; k += 2) printf(" %10.3e", c->bias[k]);
  printf("\n%-10s %-16s %-6s", "", "", "error");
  for (int k = 0; k < c->n; k += 2) printf(" %10.3e", c->error[k]);
  printf("\n");
}

int main(int argc, char **argv) {
  config cfg = {"out/experiments", 4096, 256, 8, 32, 0.25f, 1.0f, {0}, 2};
  for (int k = 0; k < M_COUNT; ++k) cfg.run[k] = 1;
  for (int i = 1; i < argc; ++i) {
    if (!strcmp(argv[i], "--out") && i + 1 < argc) cfg.out = argv[++i];
    else if (!strcmp(argv[i], "--rays") && i + 1 < argc) cfg.rays = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--passes") && i + 1 < argc) cfg.passes = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--res") && i + 1 < argc) cfg.res = (unsigned)atoi(argv[++i]);
    else if (!strcmp(argv[i], "--delta-abs") && i + 1 < argc)
      g_delta_absolute = (float)atof(argv[++i]);
    else if (!strcmp(argv[i], "--delta-rel") && i + 1 < argc)
      g_delta_relative = (float)atof(argv[++i]);
    else if (!strcmp(argv[i], "--probe-rate") && i + 1 < argc)
      cfg.probe_rate = (float)atof(argv[++i]);
    else if (!strcmp(argv[i], "--probe-decay") && i + 1 < argc)
      cfg.probe_decay = (float)atof(argv[++i]);
    else if (!strcmp(argv[i], "--threads") && i + 1 < argc) cfg.threads = atoi(argv[++i]);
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
      cfg.passes >= (1 << (MAX_LOG - 1)) || cfg.res < 1 || cfg.res > 256 ||
      !(cfg.probe_rate >= 0.0f && cfg.probe_rate < INFINITY) ||
      !(cfg.probe_decay >= 0.0f && cfg.probe_decay < INFINITY)) {
    usage();
    return 2;
  }
  if (cfg.bias_rays > cfg.rays) cfg.bias_rays = cfg.rays;
  cfg.run[M_PROBE_SKIP1] = cfg.run[M_PROG_PROBE];
  files f;
  f.relmse = open_csv(cfg.out, "relmse.csv", "medium,method,passes,evals_per_ray,relmse");
  f.discovery = open_csv(cfg.out, "discovery.csv",
                         "medium,method,pass,nonbounding_cells,nonbounding_fraction,"
                         "clamp_rate,evals_per_ray,initial_fraction,"
                         "initial_tentative_per_ray,probes_per_ray");
  f.bias = open_csv(cfg.out, "bias.csv",
                    "medium,method,passes,exact_relative_bias,measured_relative_error");
  printf("pnt-experiments: %d rays x %d passes, %u^3 grid, progressive from 0.01 with "
         "delta %g + %g x density; probes: rate %g, decay %g\n",
         cfg.rays, cfg.passes, cfg.res, g_delta_absolute, g_delta_relative,
         (double)cfg.probe_rate, (double)cfg.probe_decay);

  static curve curves[PNT_MEDIUM_STANDARD_COUNT][M_COUNT];
  static float voxels[PNT_MEDIUM_STANDARD_VOXEL_COUNT]; /* for the tables' names */
  enum { N_MEDIA = PNT_MEDIUM_STANDARD_COUNT };
  static medium_data media[N_MEDIA];
  static run_job jobs[N_MEDIA][M_RUN_COUNT];
  static run_job *order[N_MEDIA * M_RUN_COUNT];
  work_queue q = {&cfg, media, N_MEDIA, order, 0};
  for (uint32_t mi = 0; mi < N_MEDIA; ++mi) media[mi].index = mi;
  /* preparations first (all of them, so every run finds its medium ready),
   * then the runs, the cloud's (by far the slowest) first */
  work_queue prep = q;
  prep.n_runs = 0;
  run_parallel(&prep, cfg.threads);
  for (int k = 0; k < N_MEDIA; ++k) {
    const uint32_t mi = (uint32_t)(k == 0 ? N_MEDIA - 1 : k - 1);
    for (int method = 0; method < M_RUN_COUNT; ++method) {
      if (!cfg.run[method]) continue;
      run_job *j = &jobs[mi][method];
      j->cfg = &cfg;
      j->medium = &media[mi];
      j->method = method;
      j->out = &curves[mi][method];
      j->skip = method == M_PROG_PROBE ? &curves[mi][M_PROBE_SKIP1] : NULL;
      order[q.n_runs++] = j;
    }
  }
  q.n_media = 0;
  run_parallel(&q, cfg.threads);
  for (uint32_t mi = 0; mi < N_MEDIA; ++mi) { /* CSV rows in medium, method order */
    double seconds = 0.0;
    for (int method = 0; method < M_RUN_COUNT; ++method) {
      run_job *j = &jobs[mi][method];
      if (!cfg.run[method]) continue;
      fputs(j->rows[0].text, f.relmse);
      fputs(j->rows[1].text, f.discovery);
      fputs(j->rows[2].text, f.bias);
      for (int k = 0; k < 3; ++k) free(j->rows[k].text);
      seconds += j->seconds;
    }
    fprintf(stderr, "  %s: %.1f s of runs%s\n", pnt_medium_kind_name(media[mi].m.kind), seconds,
            media[mi].how == PNT_MEDIUM_ESTIMATE
                ? " (oracle = sampled maxima, not a proven bound)"
                : "");
    free_medium(&media[mi]);
  }
  fclose(f.relmse);
  fclose(f.discovery);
  fclose(f.bias);

  /* Table 1: relMSE at equal evaluations per ray (probe evaluations
   * included), and the ratios of the progressive variants to the oracle. */
  static const int ratio_of[] = {M_PROG, M_PROG_PROBE, M_PROG_ADAPT_PROBE, M_PROBE_SKIP1,
                                 M_DEFAULT, M_LEARN};
  static const char *ratio_name[] = {"prog/or", "probe/or", "ad-pr/or", "skip/or", "def/or",
                                     "learn/or"};
  const int n_ratios = 6;
  printf("\nTable 1. relMSE of ratio tracking at equal density evaluations per ray\n");
  printf("%-10s %7s", "medium", "evals");
  for (int k = 0; k < M_COUNT; ++k)
    if (cfg.run[k]) printf(" %11.11s", method_label[k]);
  for (int r = 0; r < n_ratios; ++r)
    if (cfg.run[ratio_of[r]] && cfg.run[M_ORACLE]) printf(" %8s", ratio_name[r]);
  printf("\n");
  for (uint32_t mi = 0; mi < PNT_MEDIUM_STANDARD_COUNT; ++mi) {
    pnt_medium m;
    pnt_medium_standard(mi, &m, voxels);
    for (int b = 0; b < N_BUDGETS; ++b) {
      int any = 0; /* rows only the fixed non-oracle grids reach are left out */
      for (int k = 0; k < M_COUNT; ++k)
        any |= cfg.run[k] && (k == M_ORACLE || k >= M_PROG) &&
               !isnan(relmse_at(&curves[mi][k], budgets[b]));
      if (!any) continue;
      printf("%-10s %7.0f", pnt_medium_kind_name(m.kind), budgets[b]);
      for (int k = 0; k < M_COUNT; ++k)
        if (cfg.run[k]) print_value(relmse_at(&curves[mi][k], budgets[b]), " %11.3e");
      for (int r = 0; r < n_ratios; ++r) {
        if (!cfg.run[ratio_of[r]] || !cfg.run[M_ORACLE]) continue;
        const double ratio = relmse_at(&curves[mi][ratio_of[r]], budgets[b]) /
                             relmse_at(&curves[mi][M_ORACLE], budgets[b]);
        if (isnan(ratio)) printf(" %8s", "-");
        else printf(" %8.2f", ratio);
      }
      printf("\n");
    }
  }
  printf("('-': that budget is outside the method's range of evaluations for %d passes;\n"
         " lowfixed is unbiased but its variance explodes; cloud oracle = sampled maxima;\n"
         " x/or = relMSE ratio to the oracle at equal evaluations)\n",
         cfg.passes);
  printf("\nEvaluations per ray per pass (after %d passes; probe evaluations included)\n"
         "and, for the probe methods, the share of probes in all evaluations:\n%-10s",
         cfg.passes, "medium");
  for (int k = 0; k < M_RUN_COUNT; ++k)
    if (cfg.run[k]) printf(" %11.11s", method_label[k]);
  for (int k = 0; k < M_RUN_COUNT; ++k)
    if (cfg.run[k] && uses_probes(k)) printf(" %11.11s", "probe share");
  printf("\n");
  for (uint32_t mi = 0; mi < PNT_MEDIUM_STANDARD_COUNT; ++mi) {
    pnt_medium m;
    pnt_medium_standard(mi, &m, voxels);
    printf("%-10s", pnt_medium_kind_name(m.kind));
    for (int k = 0; k < M_RUN_COUNT; ++k) {
      if (!cfg.run[k]) continue;
      const curve *c = &curves[mi][k];
      printf(" %11.2f", c->evals[c->n - 1] / cfg.passes);
    }
    for (int k = 0; k < M_RUN_COUNT; ++k)
      if (cfg.run[k] && uses_probes(k)) printf(" %11.4f", curves[mi][k].probe_share);
    printf("\n");
  }
  printf("\nTable 2. Majorant discovery from 0.01: at the start of pass N, the fraction of\n"
         "non-bounding cells / of cells still at 0.01, and the clamp rate in pass N\n"
         "(clamps / estimator evaluations); last = last pass with a clamp\n");
  printf("%-10s %-16s", "medium", "method");
  for (int k = 0; (1 << k) <= cfg.passes; k += 2) printf(" %20d", 1 << k);
  printf(" %6s\n", "last");
  for (uint32_t mi = 0; mi < PNT_MEDIUM_STANDARD_COUNT; ++mi) {
    pnt_medium m;
    pnt_medium_standard(mi, &m, voxels);
    for (int method = M_PROG; method < M_COUNT; ++method) {
      if (!cfg.run[method] || method == M_PROG_ADAPT || method == M_PROG_ADAPT_PROBE ||
          method == M_PROBE_SKIP1)
        continue;
      const curve *c = &curves[mi][method];
      printf("%-10s %-16s", pnt_medium_kind_name(m.kind), method_name[method]);
      for (int k = 0; k < c->n; k += 2)
        printf("  %5.3f/%5.3f/%7.1e", c->nonbounding[k], c->initial[k], c->clamp_rate[k]);
      printf(" %6d\n", c->last_clamp_pass);
    }
  }
  printf("\nTable 2b. Why discovery is slow without probes: per ray in pass N, the\n"
         "expected tentative points the estimator puts in cells still at 0.01\n"
         "(0.01 x chord) / probes / all estimator evaluations\n");
  printf("%-10s %-16s", "medium", "method");
  for (int k = 0; (1 << k) <= cfg.passes; k += 2) printf(" %20d", 1 << k);
  printf("\n");
  print_progressive_rows(&cfg, curves, voxels, print_discovery_row);
  printf("\nTable 3. Progressive running averages: exact relative bias (from the\n"
         "clamped media) and measured relative error over %d rays, at N passes\n",
         cfg.bias_rays);
  printf("%-10s %-16s %-6s", "medium", "method", "");
  for (int k = 0; (1 << k) <= cfg.passes; k += 2) printf(" %10d", 1 << k);
  printf("\n");
  print_progressive_rows(&cfg, curves, voxels, print_bias_row);
  printf("\nCSV files in %s: relmse.csv discovery.csv bias.csv "
         "(plots: bench/experiments/plot_experiments.py)\n",
         cfg.out);
  return 0;
}
