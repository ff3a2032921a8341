/* SPDX-License-Identifier: Apache-2.0 */
/*
 * What pnt-experiments and pnt-experiments-residual share: the ray
 * placement stream, the log-log reading of a relMSE curve, the --methods /
 * --media list parser and the thread pool that runs their work items.
 */
#ifndef PNT_BENCH_EXPERIMENTS_COMMON_H
#define PNT_BENCH_EXPERIMENTS_COMMON_H

#include <stdint.h>

/* SplitMix64 as a uniform double in [0, 1) (ray placement, bootstrap). */
double bench_uniform(uint64_t *state);

/* Log-log interpolation of the curve (evals[k], relmse[k]), k < n, at
 * `budget` evaluations; NAN outside it (or where a value is not > 0). */
double bench_relmse_at(const double *evals, const double *relmse, int n, double budget);

/* A comma-separated list of names: on[k] = 1 for each names[k] listed, 0
 * for the others; returns 0 on a name not among the `count`. */
int bench_parse_names(const char *list, const char *const *names, int count, int *on);

/* Runs item(context, i) for i = 0 .. n-1, each once, handed out in that
 * order on `threads` threads (the caller's included; 1 to 16). */
void bench_parallel_for(int n, int threads, void (*item)(void *context, int i), void *context);

#endif
