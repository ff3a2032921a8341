/* SPDX-License-Identifier: Apache-2.0 */
// render_worker.h — Renderer::Worker, shared by render.cpp, the pass
// driver and the checkpoints.
#ifndef PNT_RENDER_RENDER_WORKER_H
#define PNT_RENDER_RENDER_WORKER_H

#include "render.h"
#include "render_simd.h"
#include "render_tracker.h"

#include <memory>
#include <vector>

namespace pntr {

// One worker thread's private state: its tracker (with the thread's pnt
// recorder) — never shared, so the hot path has no shared writes.
struct Renderer::Worker {
  pnt_tracker tracker;
  pnt::Recorder recorder;  // bound to grid_, which outlives the workers
  std::unique_ptr<SimdPath> simd;  // the SIMD batch tracker, when used (freed first)
  std::unique_ptr<ScalarBatch> scalar;  // the scalar tracker as a batch of one
  // the bounce loop's buffers, reused from block to block
  RayQueue queue;
  std::vector<PathState> paths;
  std::vector<pnt_rng> rngs;
  std::vector<PathState> slot_paths;  // lane refill's slots (render_bounce.cpp)
  std::vector<pnt_rng> slot_rngs;
  std::vector<size_t> slot_owner;
  // tracker calls that returned TOO_LARGE (the work bound) in this pass
  uint64_t too_large = 0;

  BatchTracker &batch() { return simd ? static_cast<BatchTracker &>(*simd) : *scalar; }
};

}  // namespace pntr

#endif
