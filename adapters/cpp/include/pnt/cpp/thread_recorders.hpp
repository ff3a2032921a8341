// SPDX-License-Identifier: Apache-2.0
// thread_recorders.hpp — one pnt_recorder per thread, without the caller
// managing them.
//
// A renderer's worker threads (pbrt's ParallelFor pool, std::thread, TBB...)
// call Local() whenever they need their recorder: the first call on a thread
// creates one under a mutex and caches it in a thread_local table; later
// calls are a lock-free lookup in that table. The pass-boundary call
// EndPass() merges every recorder the pool ever handed out.
//
// Threading contract (the pnt_pass.h contract, restated):
//   - Local() and clamping with the returned recorder: any number of threads
//     at once, each on its own recorder;
//   - EndPass(): one thread, after every worker stopped clamping for this
//     pass and with a happens-before edge from their work to this call (the
//     join of pbrt's ParallelFor, std::thread::join, a barrier). The next
//     pass's work must likewise start after EndPass() returns.
// The pool is then data-race free (ThreadSanitizer-clean): a recorder is
// touched only by its thread during a pass and only by the merging thread
// between passes.
//
// Pools get ids that are never reused, so a thread's cache entry for a
// destroyed pool can never be mistaken for a live one; such stale entries
// cost a few bytes per (thread, destroyed pool) until the thread exits.
#ifndef PNT_CPP_THREAD_RECORDERS_HPP
#define PNT_CPP_THREAD_RECORDERS_HPP

#include "handles.hpp"

#include <atomic>
#include <cstdint>
#include <mutex>
#include <utility>
#include <vector>

namespace pnt {

class ThreadRecorders {
 public:
  // The pool's recorders are bound to `grid`, which must outlive the pool.
  explicit ThreadRecorders(const pnt_grid *grid) : grid_(grid), id_(NextId()) {}
  ~ThreadRecorders() { ForgetInThisThread(); }
  ThreadRecorders(const ThreadRecorders &) = delete;
  ThreadRecorders &operator=(const ThreadRecorders &) = delete;

  // The calling thread's recorder, created on first use. nullptr only if it
  // could not be created (out of memory): then clamp without recording
  // (ClampScattering accepts a null recorder) and the excess is found later.
  pnt_recorder *Local() {
    std::vector<Entry> &cache = ThreadCache();
    for (const Entry &entry : cache)
      if (entry.pool_id == id_) return entry.recorder;
    Recorder recorder;
    if (Recorder::Create(grid_, &recorder) != PNT_OK) return nullptr;
    pnt_recorder *raw = recorder.get();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      recorders_.push_back(std::move(recorder));
    }
    cache.push_back(Entry{id_, raw});
    return raw;
  }

  // Pass boundary: merges all recorders into `grid` (the pool's grid) and
  // resets them. See the contract above.
  pnt_status EndPass(pnt_grid *grid, pnt_pass_stats *stats) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<pnt_recorder *> raw;
    raw.reserve(recorders_.size());
    for (const Recorder &r : recorders_) raw.push_back(r.get());
    return pnt_grid_end_pass(grid, raw.data(), raw.size(), stats);
  }

  // Appends the pool's recorders, in creation order, to *out (for a merge
  // that is not pnt_grid_end_pass; same contract as EndPass). May throw
  // std::bad_alloc.
  void Collect(std::vector<pnt_recorder *> *out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Recorder &r : recorders_) out->push_back(r.get());
  }

  // How many threads have a recorder in this pool.
  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return recorders_.size();
  }

 private:
  struct Entry {
    uint64_t pool_id;
    pnt_recorder *recorder;
  };
  // One table per thread, shared by all pools (an inline function's static:
  // one instance in the whole program).
  static std::vector<Entry> &ThreadCache() {
    thread_local std::vector<Entry> cache;
    return cache;
  }
  static uint64_t NextId() {
    static std::atomic<uint64_t> next{1};
    return next.fetch_add(1, std::memory_order_relaxed);
  }
  void ForgetInThisThread() {
    std::vector<Entry> &cache = ThreadCache();
    for (size_t i = 0; i < cache.size(); ++i)
      if (cache[i].pool_id == id_) {
        cache.erase(cache.begin() + static_cast<std::ptrdiff_t>(i));
        return;
      }
  }

  const pnt_grid *grid_;
  const uint64_t id_;
  mutable std::mutex mutex_;
  std::vector<Recorder> recorders_;
};

}  // namespace pnt

#endif  // PNT_CPP_THREAD_RECORDERS_HPP
