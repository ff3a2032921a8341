/* SPDX-License-Identifier: Apache-2.0 */
// progress.h — the terminal progress bar: passes done, ETA, density
// evaluations per second, clamp (exceeded) rate and cells raised in the last
// pass. On a terminal it redraws one line; otherwise it prints a line at
// power-of-two pass counts.
#ifndef PNT_RENDER_PROGRESS_H
#define PNT_RENDER_PROGRESS_H

#include "render.h"

#include <chrono>
#include <cstdint>

namespace pntr {

class Progress {
 public:
  Progress(bool enabled, uint64_t pass_target, double time_budget, uint64_t eval_budget);
  void start(uint64_t passes_done, uint64_t evals_done);
  void update(uint64_t passes_done, uint64_t evals_done, const PassReport &last);
  void finish();

 private:
  bool enabled_, tty_;
  uint64_t pass_target_, eval_budget_;
  double time_budget_;
  uint64_t passes0_ = 0, evals0_ = 0;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace pntr

#endif
