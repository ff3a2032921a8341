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
 *     prog-adapt progressive with adaptive ratio tracking (walk on).
 *  2. majorant discovery from 0.01: non-bounding cells (majorant below the
 *     cell's true maximum), their fraction, and the clamp rate per pass.
 *  3. bias of the progressive running average: exact, from the clamped
 *     medium's transmittance of every pass (E[pass] = exp(-int min(mu,
 *     mu_bar))), and the measured error.
 *
 * Usage: pnt-experiments [--out DIR] [--rays R] [--passes P] [--res N]
 *                        [--delta-abs A] [--delta-rel R]   (update policy)
 * Writes DIR/relmse.csv, DIR/discovery.csv, DIR/bias.csv and prints tables.
 */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <pnt/pnt.h>
#include <pnt_media.h>
#include <pnt_trackers.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { M_ORACLE, M_CONSERV, M_LOWFIXED, M_PROG, M_PROG_STOP, M_PROG_ADAPT, M_COUNT };
static const char *method_name[M_COUNT] = {"oracle", "conserv", "lowfixed",
                                           "prog", "prog-stop", "prog-adapt"};

typedef struct config {
  const char *out;
  int rays;
  int passes; /* a power of two */
  unsigned res;
  int bias_rays; /* rays with the exact per-pass bias */
} config;

typedef struct ray {
  float o[3], d[3];
  double T;
} ray;

/* Budgets (evaluations per ray) of the equal-evaluation table. */
static const double budgets[] = {8, 64, 256};
#define N_BUDGETS 3
#define MAX_LOG 16 /* passes up to 2^15 */

typedef struct curve {
  int n;
  double evals[MAX_LOG]; /* cumulative evaluations per ray at pass 2^k */
  double relmse[MAX_LOG];
  double nonbounding[MAX_LOG]; /* progressive: fraction of cells at pass 2^k */
  double clamp_rate[MAX_LOG];  /* progressive: clamps / evaluations in it   */
  double bias[MAX_LOG];        /* M_PROG: exact relative bias of the average */
  double error[MAX_LOG];       /* M_PROG: measured relative error            */
} curve;

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double uniform(uint64_t *s) { /* SplitMix64 for ray placement */
  uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

/* Rays between random points of [-0.1, 1.1]^3 that cross the medium. */
static void make_rays(const pnt_medium *m, ray *rays, int n, uint64_t seed) {
  for (int i = 0; i < n;) {
    ray *r = &rays[i];
    for (int k = 0; k < 3; ++k) {
      const float a = (float)(-0.1 + 1.2 * uniform(&seed));
      const float b = (float)(-0.1 + 1.2 * uniform(&seed));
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
  pnt_grid_desc_init(&d);
  for (int k = 0; k < 3; ++k) {
    d.box_min[k] = 0.0f;
    d.box_max[k] = 1.0f;
    d.resolution[k] = res;
  }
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

/* log-log interpolation of a curve at `budget` evaluations; NAN outside. */
static double relmse_at(const curve *c, double budget) {
  for (int k = 0; k + 1 < c->n; ++k) {
    const double e0 = c->evals[k], e1 = c->evals[k + 1];
    if (budget >= e0 && budget <= e1 && e1 > e0 && c->relmse[k] > 0 && c->relmse[k + 1] > 0) {
      const double s = (log(budget) - log(e0)) / (log(e1) - log(e0));
      return exp(log(c->relmse[k]) + s * (log(c->relmse[k + 1]) - log(c->relmse[k])));
    }
  }
  return NAN;
}

typedef struct files {
  FILE *relmse, *discovery, *bias;
} files;

/* Runs one method on one medium; fills its curve and, for the progressive
 * methods, writes the discovery (and for M_PROG the bias) rows. */
static void run_method(const config *cfg, const pnt_medium *m, int method, const ray *rays,
                       const float *cell_max, float global_max, files *f, curve *out) {
  pnt_grid *g = new_grid(cfg->res, 0.01f);
  const uint32_t n_cells = pnt_grid_cell_count(g);
  const int progressive = method >= M_PROG;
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
  const pnt_transmittance_estimator est =
      method == M_PROG_ADAPT ? PNT_ESTIMATOR_ADAPTIVE_RATIO : PNT_ESTIMATOR_RATIO;

  double *sum = calloc((size_t)cfg->rays, sizeof(double));
  bias_ray *br = NULL;
  double bias_sum = 0.0;
  if (method == M_PROG) {
    br = calloc((size_t)cfg->bias_rays, sizeof(bias_ray));
    for (int i = 0; i < cfg->bias_rays; ++i) bias_ray_init(&br[i], g, &rays[i]);
  }
  out->n = 0;
  for (int p = 0; p < cfg->passes; ++p) {
    if (br) /* E[this pass] per ray, before the pass changes the grid */
      for (int i = 0; i < cfg->bias_rays; ++i)
        bias_sum += (bias_ray_Tc(&br[i], m, g, &rays[i]) - rays[i].T) / rays[i].T;
    const uint64_t evals_before = tr.counts.evaluations;
    for (int i = 0; i < cfg->rays; ++i) {
      pnt_rng rng;
      pnt_rng_init(&rng, (uint64_t)method + 1u, (uint32_t)i, (uint32_t)p, 0);
      float x = 0.0f;
      pnt_estimate_transmittance(&tr, est, rays[i].o, rays[i].d, 0.0f, 1.0f, &rng, &x);
      sum[i] += x;
    }
    pnt_pass_stats st;
    memset(&st, 0, sizeof st);
    uint32_t nonbounding = 0;
    if (progressive) {
      for (uint32_t c = 0; c < n_cells; ++c)
        nonbounding += pnt_grid_majorant(g, c) < cell_max[c];
      pnt_grid_end_pass(g, &rec, 1, &st);
    }
    const int n_done = p + 1;
    if ((n_done & (n_done - 1)) == 0) { /* pass count is a power of two */
      double rel = 0.0, err = 0.0;
      for (int i = 0; i < cfg->rays; ++i) {
        const double e = (sum[i] / n_done - rays[i].T) / rays[i].T;
        rel += e * e / cfg->rays;
      }
      for (int i = 0; i < cfg->bias_rays; ++i)
        err += (sum[i] / n_done - rays[i].T) / rays[i].T / cfg->bias_rays;
      out->evals[out->n] = (double)tr.counts.evaluations / cfg->rays;
      out->relmse[out->n] = rel;
      const double pass_evals = (double)(tr.counts.evaluations - evals_before);
      out->nonbounding[out->n] = (double)nonbounding / n_cells;
      out->clamp_rate[out->n] = pass_evals > 0 ? (double)st.clamps / pass_evals : 0.0;
      out->bias[out->n] = br ? bias_sum / cfg->bias_rays / n_done : NAN;
      out->error[out->n] = err;
      out->n++;
      fprintf(f->relmse, "%s,%s,%d,%.6g,%.6g\n", pnt_medium_kind_name(m->kind),
              method_name[method], n_done, (double)tr.counts.evaluations / cfg->rays, rel);
      if (br)
        fprintf(f->bias, "%s,%d,%.6g,%.6g\n", pnt_medium_kind_name(m->kind), n_done,
                bias_sum / cfg->bias_rays / n_done, err);
    }
    if (progressive) {
      const double pass_evals = (double)(tr.counts.evaluations - evals_before);
      fprintf(f->discovery, "%s,%s,%d,%u,%.6g,%.6g,%.6g\n", pnt_medium_kind_name(m->kind),
              method_name[method], p + 1, nonbounding, (double)nonbounding / n_cells,
              pass_evals > 0 ? (double)st.clamps / pass_evals : 0.0, pass_evals / cfg->rays);
    }
  }
  if (br) {
    for (int i = 0; i < cfg->bias_rays; ++i) {
      free(br[i].cells);
      free(br[i].majorants);
    }
    free(br);
  }
  free(sum);
  pnt_recorder_destroy(rec);
  pnt_grid_destroy(g);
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

static void usage(void) {
  fprintf(stderr, "usage: pnt-experiments [--out DIR] [--rays R] [--passes P (power of 2)] "
                  "[--res N] [--delta-abs A (0.2)] [--delta-rel R (0)]\n");
}

int main(int argc, char **argv) {
  config cfg = {"out/experiments", 4096, 256, 8, 32};
  for (int i = 1; i < argc; ++i) {
    if (!strcmp(argv[i], "--out") && i + 1 < argc) cfg.out = argv[++i];
    else if (!strcmp(argv[i], "--rays") && i + 1 < argc) cfg.rays = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--passes") && i + 1 < argc) cfg.passes = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--res") && i + 1 < argc) cfg.res = (unsigned)atoi(argv[++i]);
    else if (!strcmp(argv[i], "--delta-abs") && i + 1 < argc)
      g_delta_absolute = (float)atof(argv[++i]);
    else if (!strcmp(argv[i], "--delta-rel") && i + 1 < argc)
      g_delta_relative = (float)atof(argv[++i]);
    else {
      usage();
      return 2;
    }
  }
  if (cfg.rays < 1 || cfg.passes < 1 || (cfg.passes & (cfg.passes - 1)) ||
      cfg.passes >= (1 << (MAX_LOG - 1)) || cfg.res < 1 || cfg.res > 256) {
    usage();
    return 2;
  }
  if (cfg.bias_rays > cfg.rays) cfg.bias_rays = cfg.rays;
  files f;
  f.relmse = open_csv(cfg.out, "relmse.csv", "medium,method,passes,evals_per_ray,relmse");
  f.discovery = open_csv(cfg.out, "discovery.csv",
                         "medium,method,pass,nonbounding_cells,nonbounding_fraction,"
                         "clamp_rate,evals_per_ray");
  f.bias = open_csv(cfg.out, "bias.csv", "medium,passes,exact_relative_bias,measured_relative_error");
  printf("pnt-experiments: %d rays x %d passes, %u^3 grid, progressive from 0.01 with "
         "delta %g + %g x density\n",
         cfg.rays, cfg.passes, cfg.res, g_delta_absolute, g_delta_relative);

  static curve curves[PNT_MEDIA_STANDARD_COUNT][M_COUNT];
  static float voxels[PNT_MEDIA_STANDARD_VOXEL_COUNT];
  ray *rays = malloc(sizeof(ray) * (size_t)cfg.rays);
  for (uint32_t mi = 0; mi < PNT_MEDIA_STANDARD_COUNT; ++mi) {
    const double t0 = now();
    pnt_medium m;
    pnt_media_standard(mi, &m, voxels);
    make_rays(&m, rays, cfg.rays, 1234 + mi);
    /* true per-cell maxima (the cloud: dense-sampled estimate) */
    pnt_grid *g = new_grid(cfg.res, 0.01f);
    const uint32_t n_cells = pnt_grid_cell_count(g);
    float *cell_max = malloc(sizeof(float) * n_cells);
    float global_max = 0.0f;
    pnt_media_accuracy how = PNT_MEDIA_EXACT;
    for (uint32_t c = 0; c < n_cells; ++c) {
      float lo[3], hi[3];
      pnt_grid_cell_bounds(g, c, lo, hi);
      pnt_medium_box_max(&m, lo, hi, &cell_max[c], &how);
      if (cell_max[c] > global_max) global_max = cell_max[c];
    }
    pnt_grid_destroy(g);
    for (int method = 0; method < M_COUNT; ++method)
      run_method(&cfg, &m, method, rays, cell_max, global_max, &f, &curves[mi][method]);
    free(cell_max);
    fprintf(stderr, "  %s done in %.1f s%s\n", pnt_medium_kind_name(m.kind), now() - t0,
            how == PNT_MEDIA_ESTIMATE ? " (oracle = sampled maxima, not a proven bound)" : "");
  }
  free(rays);
  fclose(f.relmse);
  fclose(f.discovery);
  fclose(f.bias);

  /* Table 1: relMSE at equal evaluations per ray. */
  printf("\nTable 1. relMSE of ratio tracking at equal density evaluations per ray\n");
  printf("%-10s %7s", "medium", "evals");
  for (int k = 0; k < M_COUNT; ++k) printf(" %11s", method_name[k]);
  printf(" %11s\n", "prog/oracle");
  for (uint32_t mi = 0; mi < PNT_MEDIA_STANDARD_COUNT; ++mi) {
    pnt_medium m;
    pnt_media_standard(mi, &m, voxels);
    for (int b = 0; b < N_BUDGETS; ++b) {
      printf("%-10s %7.0f", pnt_medium_kind_name(m.kind), budgets[b]);
      for (int k = 0; k < M_COUNT; ++k) {
        const double v = relmse_at(&curves[mi][k], budgets[b]);
        if (isnan(v)) printf(" %11s", "-");
        else printf(" %11.3e", v);
      }
      const double ratio =
          relmse_at(&curves[mi][M_PROG], budgets[b]) / relmse_at(&curves[mi][M_ORACLE], budgets[b]);
      if (isnan(ratio)) printf(" %11s\n", "-");
      else printf(" %11.2f\n", ratio);
    }
  }
  printf("('-': that budget is outside the method's range of evaluations for %d passes;\n"
         " lowfixed is unbiased but its variance explodes; cloud oracle = sampled maxima)\n",
         cfg.passes);
  printf("\nEvaluations per ray per pass (after %d passes):\n%-10s", cfg.passes, "medium");
  for (int k = 0; k < M_COUNT; ++k) printf(" %11s", method_name[k]);
  printf("\n");
  for (uint32_t mi = 0; mi < PNT_MEDIA_STANDARD_COUNT; ++mi) {
    pnt_medium m;
    pnt_media_standard(mi, &m, voxels);
    printf("%-10s", pnt_medium_kind_name(m.kind));
    for (int k = 0; k < M_COUNT; ++k) {
      const curve *c = &curves[mi][k];
      printf(" %11.2f", c->evals[c->n - 1] / cfg.passes);
    }
    printf("\n");
  }
  printf("\nTable 2. Majorant discovery from 0.01 (prog = walk on, prog-stop = stop at weight 0):\n"
         "fraction of non-bounding cells at the start of pass N / clamp rate in pass N\n");
  printf("%-10s %-10s", "medium", "method");
  for (int k = 0; (1 << k) <= cfg.passes; k += 2) printf(" %17d", 1 << k);
  printf("\n");
  for (uint32_t mi = 0; mi < PNT_MEDIA_STANDARD_COUNT; ++mi) {
    pnt_medium m;
    pnt_media_standard(mi, &m, voxels);
    for (int method = M_PROG; method <= M_PROG_STOP; ++method) {
      const curve *c = &curves[mi][method];
      printf("%-10s %-10s", pnt_medium_kind_name(m.kind), method_name[method]);
      for (int k = 0; k < c->n; k += 2) printf("   %6.4f/%8.2e", c->nonbounding[k], c->clamp_rate[k]);
      printf("\n");
    }
  }
  printf("\nTable 3. Progressive (walk on) running average: exact relative bias (from the\n"
         "clamped media) and measured relative error over %d rays, at N passes\n",
         cfg.bias_rays);
  printf("%-10s %-8s", "medium", "");
  for (int k = 0; (1 << k) <= cfg.passes; k += 2) printf(" %10d", 1 << k);
  printf("\n");
  for (uint32_t mi = 0; mi < PNT_MEDIA_STANDARD_COUNT; ++mi) {
    pnt_medium m;
    pnt_media_standard(mi, &m, voxels);
    const curve *c = &curves[mi][M_PROG];
    printf("%-10s %-8s", pnt_medium_kind_name(m.kind), "bias");
    for (int k = 0; k < c->n; k += 2) printf(" %10.3e", c->bias[k]);
    printf("\n%-10s %-8s", "", "error");
    for (int k = 0; k < c->n; k += 2) printf(" %10.3e", c->error[k]);
    printf("\n");
  }
  printf("\nCSV files in %s: relmse.csv discovery.csv bias.csv "
         "(plots: bench/experiments/plot_experiments.py)\n",
         cfg.out);
  return 0;
}
