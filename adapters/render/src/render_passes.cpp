// SPDX-License-Identifier: Apache-2.0
// render_passes.cpp — pnt-render's pass driver: discovery rounds, passes, their end on the
// grid and the image's weights, run on the worker threads (row_pool.h).
#include "render.h"
#include "render_worker.h"
#include "row_pool.h"
#include "render_dist.h"
#include "pnt_fail.h"

#include <chrono>
#include <cinttypes>
#include <thread>

namespace pntr {

// Runs rows(worker, next_row, cancel, cancelled) on every worker thread;
// false when cancelled (the recorders are then reset: nothing of it stays).
template <class Rows>
bool Renderer::run_rows(Rows rows, const std::atomic<bool> *cancel) {
  std::atomic<int> next_row{0};
  std::atomic<bool> cancelled{false};
  std::vector<std::thread> pool;
  for (size_t t = 1; t < workers_.size(); ++t)
    pool.emplace_back([&, t] { rows(*workers_[t], next_row, cancel, cancelled); });
  rows(*workers_[0], next_row, cancel, cancelled);
  for (std::thread &t : pool) t.join();
  if (cancelled)
    for (auto &w : workers_) pnt_recorder_reset(w->recorder.get());
  return !cancelled;
}

// The tracker calls of the pass (or round) just run that stopped at the
// trackers' work bound, zeroed for the next one. Such a call returns "0" /
// "escaped with weight 0": its pixel would be black, silently, so a pass
// with any is an error (render_pass) rather than a wrong image.
uint64_t Renderer::take_too_large() {
  uint64_t n = 0;
  for (auto &w : workers_) {
    n += w->too_large;
    w->too_large = 0;
    BatchTracker &bt = w->batch();
    n += bt.too_large;
    bt.too_large = 0;
  }
  return n;
}

pnt_status Renderer::too_large_error(uint64_t calls, const char *what) {
  if (calls == 0) return PNT_OK;
  for (auto &w : workers_) pnt_recorder_reset(w->recorder.get());  // the pass leaves no trace
  return pnt_fail(PNT_ERROR_TOO_LARGE,
                  "%s %" PRIu64 ": %" PRIu64
                  " tracker call(s) passed the trackers' work bound (2^24 expected steps per ray, "
                  "PNT_TRACKER_MAX_EXPECTED_STEPS) and returned TOO_LARGE: the majorant is too large "
                  "for this medium (--mode constant:X, --initial or --max-majorant); the medium would "
                  "render black",
                  what, passes_ + 1, calls);
}

// The same over every process (a collective sum under mpirun, so that all
// ranks fail the pass together and none waits in end_pass for the others).
pnt_status Renderer::too_large_failure(const char *what) {
  uint64_t n = take_too_large();
  pnt_status st;
  if (exchange_ && (st = exchange_->sum(&n, 1)) != PNT_OK) return st;
  return too_large_error(n, what);
}

pnt_status Renderer::end_pass(pnt_pass_stats *st) {
  std::vector<pnt_recorder *> recs;
  for (auto &w : workers_) recs.push_back(w->recorder.get());
  if (exchange_) return exchange_->end_pass(grid_.get(), recs.data(), recs.size(), st);
  const pnt_status s = pnt_grid_end_pass(grid_.get(), recs.data(), recs.size(), st);
  if (s != PNT_OK) return pnt_fail(s, "end of pass: %s", pnt_last_error_message());
  return PNT_OK;
}

pnt_status Renderer::set_image_passes(uint64_t n) {
  pnt_schedule *s = schedule_.get();
  const uint64_t old = pnt_schedule_image_passes(s);
  if (passes_ == 0 || n == old) {
    pnt_schedule_set_image_passes(s, n);  // cannot fail before passes
    return PNT_OK;
  }
  // Passes were rendered for another N (a resumed checkpoint): the new N is
  // taken only if the passes so far are exactly what a render of N from
  // the start would have done (the schedule checks its warm-up cap). Else
  // the image would differ from an uninterrupted render.
  std::string why;
  if (n && image_passes_ > n) {
    why = std::to_string(image_passes_) + " passes are in the image already";
  } else if (pnt_schedule_set_image_passes(s, n) != PNT_OK) {
    why = pnt_last_error_message();
    if (why.rfind("schedule: ", 0) == 0) why.erase(0, 10);
  }
  if (!why.empty())
    return pnt_fail(PNT_ERROR_MISMATCH,
                    "--passes %" PRIu64 " differs from the checkpoint's %" PRIu64
                    " and %s: the image would not be that of an uninterrupted render; resume "
                    "with --passes %" PRIu64 " (or render anew)",
                    n, old, why.c_str(), old);
  return PNT_OK;
}

pnt_status Renderer::discover(const std::atomic<bool> *cancel) {
  if (!discovered_) {
    // Round 1 at most a third of the budget: on large images only a share
    // of the camera samples takes part (16 evaluations per cell stay 16).
    // It depends on the geometry only (segments, not majorants), so a
    // resumed discovery computes the same share.
    const double cost = discovery_round_cost();
    const double third = schedule_.desc().discovery_budget / 3.0;
    discovery_share_ = cost > third && third > 0 ? third / cost : 1.0;
  }
  while (!discovered_ && pnt_schedule_discovering(schedule_.get())) {
    const uint32_t points = pnt_schedule_discovery_points(schedule_.get());
    for (auto &w : workers_) pnt_tracker_reset_counts(&w->tracker);
    auto rows = [&](Worker &w, std::atomic<int> &next, const std::atomic<bool> *c,
                    std::atomic<bool> &cancelled) { discover_rows(w, next, points, c, cancelled); };
    take_too_large();
    if (!run_rows(rows, cancel)) return pnt_fail(PNT_ERROR_CANCELLED, "cancelled");
    pnt_status s;
    if ((s = too_large_failure("discovery round of pass")) != PNT_OK) return s;
    pnt_pass_stats st;
    if ((s = end_pass(&st)) != PNT_OK) return s;
    pnt_schedule_end_round(schedule_.get(), &st);
    discovery_evals_ += st.evaluations;
    total_evals_ += st.evaluations;
    total_probes_ += st.evaluations;
    indicator_.push_back(st.initial_path_fraction);
  }
  discovered_ = true;
  return PNT_OK;
}

pnt_status Renderer::render_pass(PassReport *report, const std::atomic<bool> *cancel) {
  auto start = std::chrono::steady_clock::now();
  pnt_status s;
  if (!discovered_ && (s = discover(cancel)) != PNT_OK) return s;
  const bool progressive = tracker_mode_ == PNT_MAJORANT_PROGRESSIVE;
  // the weight is fixed before the pass: it never depends on its outcome
  double weight = progressive ? pnt_schedule_pass_weight(schedule_.get(), double(settings_.spp))
                              : double(settings_.spp);
  if (settings_.skip_first_pass && passes_ == 0) weight = 0;
  for (auto &w : workers_) pnt_tracker_reset_counts(&w->tracker);
  pass_rgb_.resize(last_.size());
  pass_evals_.resize(last_evals_.size());
  pass_exceeded_.resize(last_exceeded_.size());
  pass_initial_.resize(last_initial_.size());
  auto rows = [&](Worker &w, std::atomic<int> &next, const std::atomic<bool> *c,
                  std::atomic<bool> &cancelled) { render_rows(w, next, c, cancelled); };
  take_too_large();
  if (!run_rows(rows, cancel))  // the partial pass is dropped
    return pnt_fail(PNT_ERROR_CANCELLED, "cancelled");
  if ((s = too_large_failure("pass")) != PNT_OK) return s;
  PassReport r;
  r.pass = passes_;
  r.weight = weight;
  for (auto &w : workers_) {
    r.evaluations += w->tracker.counts.evaluations;
    r.exceeded += w->tracker.counts.exceeded;
    r.invalid += w->tracker.counts.invalid;
    r.probes += w->tracker.counts.probes;
  }
  if (exchange_) {  // the pass's counters over every process's rows
    uint64_t c[4] = {r.evaluations, r.exceeded, r.invalid, r.probes};
    if ((s = exchange_->sum(c, 4)) != PNT_OK) return s;
    r.evaluations = c[0], r.exceeded = c[1], r.invalid = c[2], r.probes = c[3];
  }
  if (progressive) {
    pnt_pass_stats st;
    if ((s = end_pass(&st)) != PNT_OK) return s;
    r.cells_exceeded = st.cells_exceeded;
    r.cells_raised = st.cells_raised;
    r.initial_path_fraction = st.initial_path_fraction;
    pnt_schedule_end_pass(schedule_.get(), &st, double(settings_.spp));
    indicator_.push_back(st.initial_path_fraction);
  }
  last_.swap(pass_rgb_);
  last_evals_.swap(pass_evals_);
  last_exceeded_.swap(pass_exceeded_);
  last_initial_.swap(pass_initial_);
  // sum_ holds samples-weighted radiance: last_ is the pass's spp average.
  // Only this process's rows (the others' come with gather_film).
  for (int y : rows_)
    for (size_t i = size_t(y) * size_t(width_), e = i + size_t(width_); i < e; ++i) {
      if (weight > 0)
        for (int c = 0; c < 3; ++c) sum_[3 * i + size_t(c)] += weight * double(last_[3 * i + size_t(c)]);
      evals_[i] += last_evals_[i];
      exceeded_[i] += last_exceeded_[i];
    }
  weight_sum_ += weight;
  if (weight > 0) ++image_passes_;
  ++passes_;
  total_evals_ += r.evaluations;
  total_exceeded_ += r.exceeded;
  total_probes_ += r.probes;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = r;
  return PNT_OK;
}

}  // namespace pntr
