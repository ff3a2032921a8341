/* SPDX-License-Identifier: Apache-2.0 */
/* schedule.c — discovery rounds, the warm-up rule and pass weights
 * (pnt_schedule.h). */
#include "schedule_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void pnt_schedule_desc_init(pnt_schedule_desc *desc) {
  if (!desc) return;
  memset(desc, 0, sizeof *desc);
  desc->discovery_rounds = 4;
  desc->discovery_budget = 0.0;
  desc->warmup = 1;
  desc->warmup_max_share = 0.125;
  desc->settle_clamp_rate = 1e-2;
  desc->settle_fraction_change = 0.1;
}

static int finite_nonneg(double v) { return v >= 0.0 && v < INFINITY; }

pnt_status pnt_schedule_check_desc(const pnt_schedule_desc *desc) {
  if (!finite_nonneg(desc->discovery_budget) || !finite_nonneg(desc->settle_clamp_rate) ||
      !finite_nonneg(desc->settle_fraction_change) ||
      !(desc->warmup_max_share >= 0.0 && desc->warmup_max_share <= 1.0) ||
      (desc->warmup != 0 && desc->warmup != 1))
    return pnt_set_error(PNT_ERROR_INVALID_ARGUMENT,
                         "schedule: budget, rates and changes must be finite and >= 0, "
                         "warmup_max_share in [0, 1], warmup 0 or 1");
  return PNT_OK;
}

pnt_status pnt_schedule_create(const pnt_schedule_desc *desc, uint64_t image_passes,
                               pnt_schedule **out) {
  if (!desc || !out) return pnt_set_error(PNT_ERROR_INVALID_ARGUMENT, "schedule: NULL argument");
  const pnt_status st = pnt_schedule_check_desc(desc);
  if (st != PNT_OK) return st;
  pnt_schedule *s = (pnt_schedule *)calloc(1, sizeof *s);
  if (!s) return pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "schedule: out of memory");
  s->desc = *desc;
  s->image_passes = image_passes;
  s->warming = desc->warmup;
  *out = s;
  return PNT_OK;
}

void pnt_schedule_destroy(pnt_schedule *s) { free(s); }

/* The settling test of one record against the previous one (header). */
static void observe(pnt_schedule *s, const pnt_pass_stats *st) {
  const double evals = (double)st->evaluations;
  const int clamps_ok = (double)st->clamps <= s->desc.settle_clamp_rate * evals;
  const double f = st->initial_path_fraction;
  /* Settled needs the indicator flat AND at most half of the path in cells
   * nothing has observed: a flat indicator alone is what an unobserved
   * fine grid shows too (its cells get almost no tentative points). */
  const int fraction_ok =
      s->have_fraction && f <= PNT_SCHEDULE_MAX_UNOBSERVED_FRACTION &&
      s->last_fraction - f <= s->desc.settle_fraction_change * s->last_fraction + 1e-3;
  s->last_settled = clamps_ok && fraction_ok;
  s->last_clamps = st->clamps;
  s->last_fraction = f;
  s->have_fraction = 1;
}

/* The most warm-up passes of a render of n image passes. */
uint64_t pnt_schedule_cap_for(const pnt_schedule *s, uint64_t n) {
  if (n == 0) return 8;
  /* share <= 1: the cap never exceeds n; comparing in double first keeps
   * (uint64_t) in range (2^64 - 1 rounds up to 2^64) */
  const double cap = floor(s->desc.warmup_max_share * (double)n);
  return cap >= (double)n ? n : (uint64_t)cap;
}

static uint64_t warmup_cap(const pnt_schedule *s) { return pnt_schedule_cap_for(s, s->image_passes); }

int pnt_schedule_discovering(const pnt_schedule *s) {
  if (!s || s->passes > 0 || s->rounds >= s->desc.discovery_rounds) return 0;
  if (s->rounds == 0) return 1;
  if (s->last_clamps == 0 || s->last_settled) return 0; /* nothing (much) new */
  const double budget = s->desc.discovery_budget;
  return budget <= 0.0 || s->discovery_evaluations + 2.0 * s->last_round_evaluations <= budget;
}

uint32_t pnt_schedule_discovery_points(const pnt_schedule *s) {
  if (!s) return 1u;
  return s->rounds >= 16u ? 65536u : (1u << s->rounds);
}

void pnt_schedule_end_round(pnt_schedule *s, const pnt_pass_stats *st) {
  if (!s || !st) return;
  s->rounds += 1;
  s->last_round_evaluations = (double)st->evaluations;
  s->discovery_evaluations += (double)st->evaluations;
  observe(s, st);
  /* a settled grid needs no warm-up pass */
  if (s->last_settled && s->warming) s->warming = 0, s->warmup_settled = 1;
}

/* The next pass is warm-up: the rule says so and the cap is not reached. */
static int next_is_warmup(const pnt_schedule *s) {
  return s->warming && s->warmup_passes < warmup_cap(s);
}

double pnt_schedule_pass_weight(const pnt_schedule *s, double samples) {
  if (!finite_nonneg(samples)) {
    pnt_set_error(PNT_ERROR_INVALID_ARGUMENT, "schedule: samples must be finite and >= 0");
    return 0.0;
  }
  if (!s) return samples;
  return next_is_warmup(s) ? 0.0 : samples;
}

pnt_status pnt_schedule_end_pass(pnt_schedule *s, const pnt_pass_stats *st, double samples) {
  if (!s) return pnt_set_error(PNT_ERROR_INVALID_ARGUMENT, "schedule: NULL schedule");
  if (!finite_nonneg(samples))
    return pnt_set_error(PNT_ERROR_INVALID_ARGUMENT,
                         "schedule: samples must be finite and >= 0 (nothing changed)");
  const int warmup_pass = next_is_warmup(s);
  if (warmup_pass) {
    s->warmup_passes += 1;
  } else {
    s->entered_passes += 1;
    s->entered_samples += samples;
  }
  s->passes += 1;
  if (st) observe(s, st);
  if (s->warming && ((st && s->last_settled) || s->warmup_passes >= warmup_cap(s))) {
    s->warming = 0; /* for good: warm-up is a prefix of the passes */
    /* a pass that entered at the cap, settled or not, is the cap's doing */
    s->warmup_settled = warmup_pass && st && s->last_settled;
  }
  return PNT_OK;
}

int pnt_schedule_done(const pnt_schedule *s) {
  return s && s->image_passes > 0 && s->entered_passes >= s->image_passes;
}

pnt_status pnt_schedule_set_image_passes(pnt_schedule *s, uint64_t n) {
  if (!s) return pnt_set_error(PNT_ERROR_INVALID_ARGUMENT, "schedule: NULL schedule");
  if (n == s->image_passes || s->passes == 0 || !s->desc.warmup) {
    s->image_passes = n;
    return PNT_OK;
  }
  /* Passes were decided under another N: the new one is taken only if its
   * cap would have decided every one of them the same way. */
  const uint64_t w = s->warmup_passes, cap_old = warmup_cap(s), cap_new = pnt_schedule_cap_for(s, n);
  int same;
  if (s->warming)               /* every pass so far was warm-up (w < cap_old) */
    same = w <= cap_new;
  else if (s->warmup_settled)   /* it ended because a record settled */
    same = w <= cap_new;
  else                          /* it ended at its cap */
    same = cap_new == cap_old;
  if (!same)
    return pnt_set_error(
        PNT_ERROR_MISMATCH,
        "schedule: its warm-up (%llu passes, %s under the cap of %llu for %llu passes) would "
        "have run differently with the cap of %llu for %llu passes",
        (unsigned long long)w,
        s->warming ? "still running" : s->warmup_settled ? "settled" : "stopped at its cap",
        (unsigned long long)cap_old, (unsigned long long)s->image_passes,
        (unsigned long long)cap_new, (unsigned long long)n);
  if (s->warming && w == cap_new) { /* what the new cap does after pass w */
    s->warming = 0;
    s->warmup_settled = s->last_settled;
  }
  s->image_passes = n;
  return PNT_OK;
}

/* Accessors (pnt_schedule.h). */
void pnt_schedule_get_desc(const pnt_schedule *s, pnt_schedule_desc *desc) {
  if (!desc) return;
  if (s) *desc = s->desc;
  else memset(desc, 0, sizeof *desc);
}
uint64_t pnt_schedule_image_passes(const pnt_schedule *s) { return s ? s->image_passes : 0; }
uint32_t pnt_schedule_rounds(const pnt_schedule *s) { return s ? s->rounds : 0; }
double pnt_schedule_discovery_evaluations(const pnt_schedule *s) {
  return s ? s->discovery_evaluations : 0.0;
}
uint64_t pnt_schedule_passes(const pnt_schedule *s) { return s ? s->passes : 0; }
uint64_t pnt_schedule_warmup_passes(const pnt_schedule *s) { return s ? s->warmup_passes : 0; }
uint64_t pnt_schedule_entered_passes(const pnt_schedule *s) { return s ? s->entered_passes : 0; }
double pnt_schedule_entered_samples(const pnt_schedule *s) { return s ? s->entered_samples : 0.0; }
int pnt_schedule_warming(const pnt_schedule *s) { return s ? s->warming : 0; }
