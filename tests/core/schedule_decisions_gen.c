/* SPDX-License-Identifier: Apache-2.0 */
/* schedule_decisions_gen.c — records the schedule's decisions on fixed pass
 * statistics: tests/core/data/schedule_decisions.txt, replayed by
 * Schedule.DecisionsEqualTheRecordedOnes (test_schedule.cpp) and by the
 * Mitsuba helper's test (python/tests/test_schedule_decisions.py).
 *
 * The file was first written by this program on the schedule as it was
 * before it became opaque; rewrite it only for a deliberate change of the
 * rule (and say so in the commit): `pnt_schedule_decisions_gen > file`.
 *
 * Each case: the driver every renderer runs (discovery rounds while
 * pnt_schedule_discovering, then passes until pnt_schedule_done, at most
 * 40 for an open-ended render) on statistics made by a fixed LCG. Lines:
 *   case NAME rounds budget warmup share clamp_rate fraction_change N
 *   step R|P evaluations clamps fraction samples
 *        | discovering points weight done      (asked before the step)
 *        | rounds passes warmup entered entered_samples warming (after)
 *   end
 * Doubles are printed with %.17g (exact round trip). */
#include <pnt/pnt.h>

#include <inttypes.h>
#include <math.h>
#include <stdio.h>

typedef struct lcg { uint64_t s; } lcg;
static double uniform(lcg *r) {
  r->s = r->s * 6364136223846793005ull + 1442695040888963407ull;
  return (double)(r->s >> 11) * (1.0 / 9007199254740992.0);
}

/* How the statistics of a made-up render evolve. */
typedef struct shape {
  double evals;        /* evaluations of an image pass                     */
  double round_evals;  /* of discovery round 0 (doubles per round)         */
  double rate0, rate_decay, rate_floor; /* clamp rate per pass            */
  double f0, f_decay, f_floor, f_noise; /* the indicator                   */
  int zero_clamps_at;  /* this record (0-based) has no clamps; -1: never  */
} shape;

typedef struct sched {
  pnt_schedule *s;
} sched;

/* The schedule under test, behind the calls this program needs. */
static int open_schedule(sched *out, const pnt_schedule_desc *d, uint64_t n) {
  return pnt_schedule_create(d, n, &out->s) == PNT_OK;
}
static void close_schedule(sched *s) { pnt_schedule_destroy(s->s); }
static uint32_t rounds_of(const sched *s) { return pnt_schedule_rounds(s->s); }
static uint64_t passes_of(const sched *s) { return pnt_schedule_passes(s->s); }
static uint64_t warmup_of(const sched *s) { return pnt_schedule_warmup_passes(s->s); }
static uint64_t entered_of(const sched *s) { return pnt_schedule_entered_passes(s->s); }
static double samples_of(const sched *s) { return pnt_schedule_entered_samples(s->s); }
static int warming_of(const sched *s) { return pnt_schedule_warming(s->s); }

static pnt_pass_stats make(const shape *sh, lcg *r, int record, double evals) {
  pnt_pass_stats st = {0};
  st.evaluations = (uint64_t)floor(evals * (0.9 + 0.2 * uniform(r)));
  double rate = sh->rate0 * pow(sh->rate_decay, record);
  if (rate < sh->rate_floor) rate = sh->rate_floor;
  st.clamps = record == sh->zero_clamps_at
                  ? 0
                  : (uint64_t)floor((double)st.evaluations * rate * (0.5 + uniform(r)));
  double f = sh->f_floor + (sh->f0 - sh->f_floor) * pow(sh->f_decay, record) +
             sh->f_noise * (uniform(r) - 0.5);
  f = f < 0 ? 0 : f > 1 ? 1 : f;
  st.path_length = 1000.0;
  st.initial_path_length = f * 1000.0;
  st.initial_path_fraction = f;
  return st;
}

static void run_case(const char *name, const pnt_schedule_desc *d, uint64_t n,
                     double samples, const shape *sh, uint64_t seed) {
  sched s;
  if (!open_schedule(&s, d, n)) {
    fprintf(stderr, "%s: %s\n", name, pnt_last_error_message());
    return;
  }
  lcg r = {seed};
  printf("case %s %" PRIu32 " %.17g %d %.17g %.17g %.17g %" PRIu64 "\n", name,
         d->discovery_rounds, d->discovery_budget, d->warmup, d->warmup_max_share,
         d->settle_clamp_rate, d->settle_fraction_change, n);
  int record = 0;
  uint64_t passes = 0;
  for (;;) {
    const int disc = pnt_schedule_discovering(s.s);
    const int done = pnt_schedule_done(s.s);
    if (!disc && (done || (n == 0 && passes >= 40))) break;
    const uint32_t points = pnt_schedule_discovery_points(s.s);
    const double weight = pnt_schedule_pass_weight(s.s, samples);
    const double evals = disc ? sh->round_evals * (double)points : sh->evals;
    const pnt_pass_stats st = make(sh, &r, record++, evals);
    if (disc) {
      pnt_schedule_end_round(s.s, &st);
    } else {
      pnt_schedule_end_pass(s.s, &st, samples);
      ++passes;
    }
    printf("step %c %" PRIu64 " %" PRIu64 " %.17g %.17g | %d %" PRIu32 " %.17g %d | %" PRIu32
           " %" PRIu64 " %" PRIu64 " %" PRIu64 " %.17g %d\n",
           disc ? 'R' : 'P', st.evaluations, st.clamps, st.initial_path_fraction, samples, disc,
           points, weight, done, rounds_of(&s), passes_of(&s), warmup_of(&s), entered_of(&s),
           samples_of(&s), warming_of(&s));
  }
  printf("end\n");
  close_schedule(&s);
}

int main(void) {
  pnt_schedule_desc base;
  pnt_schedule_desc_init(&base);
  base.discovery_budget = 1e6;
  /* a grid that settles in the warm-up */
  const shape settles = {1e5, 2e4, 0.2, 0.5, 1e-3, 0.9, 0.6, 0.2, 0.01, -1};
  /* never settled: the indicator keeps falling fast */
  const shape falling = {1e5, 2e4, 0.05, 0.97, 0.0, 0.95, 0.7, 0.0, 0.0, -1};
  /* settled at once: few clamps, flat low indicator */
  const shape flat = {1e5, 2e4, 1e-3, 1.0, 0.0, 0.3, 1.0, 0.3, 1e-4, -1};
  /* flat but mostly unobserved (f > 1/2): never settled */
  const shape unobserved = {1e5, 2e4, 1e-3, 1.0, 0.0, 0.8, 1.0, 0.8, 1e-4, -1};
  /* the second record finds no excess */
  const shape quiet = {1e5, 2e4, 0.1, 0.5, 0.0, 0.9, 0.6, 0.2, 0.01, 1};

  run_case("settles", &base, 64, 4.0, &settles, 1);
  run_case("never_settles_cap", &base, 64, 4.0, &falling, 2);
  run_case("settled_in_discovery", &base, 64, 1.0, &flat, 3);
  run_case("mostly_unobserved", &base, 32, 2.0, &unobserved, 4);
  run_case("round_finds_nothing", &base, 16, 1.0, &quiet, 5);
  run_case("cap_zero", &base, 4, 1.0, &falling, 6);
  run_case("open_ended", &base, 0, 1.0, &falling, 7);
  run_case("open_ended_settles", &base, 0, 1.0, &settles, 8);
  pnt_schedule_desc d = base;
  d.discovery_budget = 1e5; /* stops after two rounds */
  run_case("budget_stops_discovery", &d, 64, 1.0, &settles, 9);
  d.discovery_budget = 0.0; /* unlimited */
  run_case("unlimited_budget", &d, 64, 1.0, &falling, 10);
  d = base;
  d.warmup = 0;
  run_case("no_warmup", &d, 16, 1.0, &settles, 11);
  d = base;
  d.discovery_rounds = 0;
  run_case("no_discovery", &d, 32, 1.0, &settles, 12);
  d.warmup = 0;
  run_case("paper_method", &d, 8, 1.0, &settles, 13);
  d = base;
  d.warmup_max_share = 1.0;
  run_case("share_one", &d, 10, 1.0, &falling, 14);
  d = base;
  d.discovery_rounds = 20;
  d.discovery_budget = 1e12;
  run_case("many_rounds", &d, 8, 1.0, &falling, 15);

  /* the settling test at its edges: few clamps, the indicator falling by
   * about settle_fraction_change per record, noise of the order of the
   * absolute margin (1e-3) and of the relative term */
  d = base;
  d.warmup_max_share = 0.5;
  const shape edge_fine = {1e5, 2e4, 1e-3, 1.0, 0.0, 0.5, 0.9, 0.0, 0.004, -1};
  const shape edge_coarse = {1e5, 2e4, 1e-3, 1.0, 0.0, 0.5, 0.9, 0.0, 0.02, -1};
  const shape edge_clamps = {1e5, 2e4, 0.0101, 1.0, 0.0, 0.3, 1.0, 0.3, 1e-4, -1};
  for (int k = 0; k < 4; ++k) {
    d.discovery_rounds = k % 2 ? 4u : 0u; /* without discovery the passes decide */
    char name[32];
    snprintf(name, sizeof name, "edge_fraction_fine_%d", k);
    run_case(name, &d, 64, 1.0, &edge_fine, 200u + (uint64_t)k);
    snprintf(name, sizeof name, "edge_fraction_coarse_%d", k);
    run_case(name, &d, 64, 1.0, &edge_coarse, 300u + (uint64_t)k);
    snprintf(name, sizeof name, "edge_clamp_rate_%d", k);
    run_case(name, &d, 64, 1.0, &edge_clamps, 400u + (uint64_t)k);
  }

  /* random settings and shapes */
  lcg r = {2026};
  for (int k = 0; k < 24; ++k) {
    pnt_schedule_desc rd;
    pnt_schedule_desc_init(&rd);
    rd.discovery_rounds = (uint32_t)(uniform(&r) * 7.0);
    rd.discovery_budget = uniform(&r) < 0.2 ? 0.0 : 1e4 * pow(10.0, 3.0 * uniform(&r));
    rd.warmup = uniform(&r) < 0.85;
    rd.warmup_max_share = uniform(&r) < 0.1 ? 1.0 : 0.5 * uniform(&r);
    rd.settle_clamp_rate = 0.03 * uniform(&r);
    rd.settle_fraction_change = 0.3 * uniform(&r);
    const uint64_t n = uniform(&r) < 0.15 ? 0 : 1 + (uint64_t)(uniform(&r) * 80.0);
    const double samples = 1.0 + floor(uniform(&r) * 8.0);
    shape sh;
    sh.evals = 1e4 * (1.0 + 9.0 * uniform(&r));
    sh.round_evals = sh.evals * 0.2 * (1.0 + uniform(&r));
    sh.rate0 = 0.3 * uniform(&r);
    sh.rate_decay = 0.3 + 0.7 * uniform(&r);
    sh.rate_floor = 0.01 * uniform(&r);
    sh.f0 = 0.3 + 0.7 * uniform(&r);
    sh.f_decay = 0.4 + 0.6 * uniform(&r);
    sh.f_floor = 0.6 * uniform(&r);
    sh.f_noise = 0.05 * uniform(&r);
    sh.zero_clamps_at = uniform(&r) < 0.2 ? (int)(uniform(&r) * 4.0) : -1;
    char name[32];
    snprintf(name, sizeof name, "random_%02d", k);
    run_case(name, &rd, n, samples, &sh, 100u + (uint64_t)k);
  }
  return 0;
}
