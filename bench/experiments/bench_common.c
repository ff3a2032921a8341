/* SPDX-License-Identifier: Apache-2.0 */
#include "bench_common.h"

#include <math.h>
#include <pthread.h>
#include <string.h>

double bench_uniform(uint64_t *state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

double bench_relmse_at(const double *evals, const double *relmse, int n, double budget) {
  for (int k = 0; k + 1 < n; ++k) {
    const double e0 = evals[k], e1 = evals[k + 1];
    if (budget >= e0 && budget <= e1 && e1 > e0 && relmse[k] > 0 && relmse[k + 1] > 0) {
      const double s = (log(budget) - log(e0)) / (log(e1) - log(e0));
      return exp(log(relmse[k]) + s * (log(relmse[k + 1]) - log(relmse[k])));
    }
  }
  return NAN;
}

int bench_parse_names(const char *list, const char *const *names, int count, int *on) {
  for (int k = 0; k < count; ++k) on[k] = 0;
  for (const char *p = list; *p;) {
    const char *e = strchr(p, ',');
    const size_t len = e ? (size_t)(e - p) : strlen(p);
    int found = 0;
    for (int k = 0; k < count; ++k)
      if (strlen(names[k]) == len && !strncmp(p, names[k], len)) on[k] = found = 1;
    if (!found) return 0;
    p += len + (e ? 1 : 0);
  }
  return 1;
}

typedef struct pool {
  void (*item)(void *context, int i);
  void *context;
  int n, next;
  pthread_mutex_t lock;
} pool;

static void *pool_worker(void *arg) {
  pool *p = arg;
  for (;;) {
    pthread_mutex_lock(&p->lock);
    const int i = p->next < p->n ? p->next++ : -1;
    pthread_mutex_unlock(&p->lock);
    if (i < 0) return NULL;
    p->item(p->context, i);
  }
}

void bench_parallel_for(int n, int threads, void (*item)(void *context, int i), void *context) {
  pool p = {item, context, n, 0, PTHREAD_MUTEX_INITIALIZER};
  pthread_t tid[16];
  const int count = threads < 1 ? 1 : threads > 16 ? 16 : threads;
  int started = 0;
  for (; started < count - 1; ++started)
    if (pthread_create(&tid[started], NULL, pool_worker, &p) != 0) break;
  pool_worker(&p);
  for (int i = 0; i < started; ++i) pthread_join(tid[i], NULL);
}
