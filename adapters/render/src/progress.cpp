// SPDX-License-Identifier: Apache-2.0
// progress.cpp — see progress.h.
#include "progress.h"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <unistd.h>

namespace pntr {

Progress::Progress(bool enabled, uint64_t pass_target, double time_budget, uint64_t eval_budget)
    : enabled_(enabled), tty_(isatty(2) != 0), pass_target_(pass_target),
      eval_budget_(eval_budget), time_budget_(time_budget) {}

void Progress::start(uint64_t passes_done, uint64_t evals_done) {
  passes0_ = passes_done;
  evals0_ = evals_done;
  t0_ = std::chrono::steady_clock::now();
}

static void human(double v, char *out, size_t n) {
  const char *unit[] = {"", "k", "M", "G", "T"};
  int u = 0;
  while (v >= 1000 && u < 4) { v /= 1000; ++u; }
  std::snprintf(out, n, "%.3g%s", v, unit[u]);
}

void Progress::update(uint64_t passes_done, uint64_t evals_done, const PassReport &last) {
  if (!enabled_) return;
  double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  uint64_t dp = passes_done - passes0_;
  double rate = el > 0 ? double(evals_done - evals0_) / el : 0;
  // The fraction done by whichever budget ends first.
  double frac = 0;
  if (pass_target_) frac = std::max(frac, double(passes_done) / double(pass_target_));
  if (time_budget_ > 0) frac = std::max(frac, el / time_budget_);
  if (eval_budget_) frac = std::max(frac, double(evals_done) / double(eval_budget_));
  frac = std::min(frac, 1.0);
  double done_here = pass_target_ ? double(dp) / double(pass_target_ - std::min(pass_target_, passes0_)) : frac;
  double eta = done_here > 0 ? el * (1 - frac) / std::max(1e-9, frac - (pass_target_ ? double(passes0_) / double(pass_target_) : 0.0)) : 0;
  if (time_budget_ > 0) eta = std::min(eta, std::max(0.0, time_budget_ - el));
  char ev[16], rt[16];
  human(double(evals_done), ev, sizeof ev);
  human(rate, rt, sizeof rt);
  const int width = 24;
  int fill = int(frac * width + 0.5);
  char bar[width + 1];
  for (int i = 0; i < width; ++i) bar[i] = i < fill ? '#' : '.';
  bar[width] = 0;
  double clamp = last.evaluations ? 100.0 * double(last.exceeded) / double(last.evaluations) : 0;
  // the bias indicator: share of walked majorant path in cells still at the
  // initial majorant; "(warm-up)": the pass stayed out of the image
  const double initial = 100.0 * last.initial_path_fraction;
  char warm[40] = "";
  if (!(last.weight > 0))
    std::snprintf(warm, sizeof warm, " (warm-up pass %" PRIu64 ")", last.pass + 1);
  char target[24] = "";
  if (pass_target_) std::snprintf(target, sizeof target, "/%" PRIu64, pass_target_);
  if (tty_) {
    std::fprintf(stderr, "\r[%s] pass %" PRIu64 "%s%s  ETA %5.1fs  %s evals (%s/s)  clamp %.3f%%  "
                 "init-path %.2f%%  raised %u   ",
                 bar, passes_done, target, warm, eta, ev, rt, clamp, initial, last.cells_raised);
    drawn_ = true;
  } else if (((passes_done & (passes_done - 1)) == 0 && (last.weight > 0 || passes_done == 0)) ||
             (pass_target_ && passes_done == pass_target_)) {
    std::fprintf(stderr, "pass %" PRIu64 "%s%s  %.1fs  ETA %.1fs  %s evals (%s/s)  clamp %.3f%%  "
                 "init-path %.2f%%  raised %u\n",
                 passes_done, target, warm, el, eta, ev, rt, clamp, initial, last.cells_raised);
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (enabled_ && tty_ && drawn_) std::fprintf(stderr, "\n");
}

}  // namespace pntr
