// SPDX-License-Identifier: Apache-2.0
// progressive_medium.hpp — one progressive medium of a render: its majorant
// grid, the recorders of the threads that render it, the probe policy and
// the per-pass history. pnt::ProgressiveDriver (progressive_driver.hpp)
// holds one per medium and ends their passes together.
//
// Recorders, two ways (both may be used; the boundary merges all of them,
// per-thread ones first, in creation order):
//   LocalRecorder()       the calling thread's, created on first use
//                         (ThreadRecorders: pools such as pbrt's ParallelFor)
//   WorkerRecorder(i)     a fixed recorder per worker index, made by
//                         ReserveWorkers(n) (renderers with their own pool)
//
// Threading: LocalRecorder, WorkerRecorder(i) (one thread per i),
// probe_probability, discovery_points, initial_majorant and CountProbe are
// for workers during a pass; everything else is a pass-boundary call (one
// thread, workers stopped, a happens-before edge from their work: the
// pnt_pass.h contract). Errors: the core's pnt_status with its message in
// pnt_last_error_message() (pnt_set_error for the driver's own checks);
// nothing throws; a failing call changes nothing.
#ifndef PNT_CPP_PROGRESSIVE_MEDIUM_HPP
#define PNT_CPP_PROGRESSIVE_MEDIUM_HPP

#include "handles.hpp"
#include "pass_plan.hpp"
#include "thread_recorders.hpp"

#include <pnt/pnt.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

namespace pnt {

// The default cap of a learned majorant (MediumSettings::max_majorant): far
// above any physical medium; an absurd density (a shader bug returning
// 1e30) would otherwise become its cell's majorant for good.
constexpr float kDefaultMaxMajorant = 1e6f;

// The probability that a segment still at the initial majorant is probed in
// a pass after `passes` ended passes: min(1, rate / (1 + passes)^decay);
// 0 = off. The trackers' rule (pnt_tracker.probe_rate / probe_decay).
inline float ProbeProbability(float rate, float decay, uint64_t passes) {
  const double p = double(rate) / std::pow(1.0 + double(passes), double(decay));
  return float(std::min(1.0, p));
}

// Per-medium settings, named for what they do (adapters map their own
// parameter names onto them). Defaults are the core's (PNT_DEFAULT_*).
struct MediumSettings {
  float initial_majorant = PNT_DEFAULT_INITIAL_MAJORANT;
  uint32_t resolution[3] = {16, 16, 16};
  float delta_absolute = PNT_DEFAULT_DELTA_ABSOLUTE;
  float delta_relative = PNT_DEFAULT_DELTA_RELATIVE;
  float max_majorant = kDefaultMaxMajorant;
  pnt_learn_desc learning_rule;            // pnt_grid_set_learning's; flags
                                           // PAPER (default): the paper's rule
  std::string load_path;                   // warm start (pnt_grid_load_majorants)
  float probe_rate = 0.f;                  // random probes (0: off)
  float probe_decay = 1.f;
  bool learning_phase = true;              // discovery and warm-up (pass_plan.hpp)
  float discovery_budget = 16.f;           // evaluations per grid cell, all rounds
  int discovery_points = 1;                // per segment per round (0: 2^r)
  MediumSettings() {
    pnt_learn_desc_init(&learning_rule);  // the core's tighten/inherit defaults
    learning_rule.flags = PNT_LEARN_PAPER;
  }
};

// One pass as it ended: the merge's statistics and the grid afterwards.
struct PassRecord {
  pnt_pass_stats stats;
  pnt_grid_summary after;
  uint64_t probes;        // discovery-probe density evaluations (not in stats)
  uint64_t probe_excess;  // of them, above their cell's majorant
  PassKind kind;          // what the pass was for
  double weight;          // its weight in the image (0: dropped)
};

class ProgressiveMedium {
 public:
  // pnt_grid_end_pass's signature: a hook that merges the recorders another
  // way (pnt-render's MPI exchange merges over every process).
  using MergeFn = std::function<pnt_status(pnt_grid *, pnt_recorder *const *, size_t,
                                           pnt_pass_stats *)>;

  virtual ~ProgressiveMedium() = default;
  ProgressiveMedium(const ProgressiveMedium &) = delete;
  ProgressiveMedium &operator=(const ProgressiveMedium &) = delete;

  // A grid over [box_min, box_max] (the medium's own space) at the
  // settings' initial majorant, with their learning rule, warm-started from
  // load_path if given. Errors: the core's (message set); *out untouched.
  static pnt_status Create(std::string name, const float box_min[3], const float box_max[3],
                           const MediumSettings &settings,
                           std::unique_ptr<ProgressiveMedium> *out) {
    Grid grid;
    pnt_status status = MakeGrid(box_min, box_max, settings, &grid);
    if (status != PNT_OK) return status;
    return Adopt(std::move(name), std::move(grid), settings, out);
  }
  // Takes a grid the renderer made (oracle majorants, a prior...). The
  // settings' grid fields are not used, its probe and discovery ones are.
  static pnt_status Adopt(std::string name, Grid grid, const MediumSettings &settings,
                          std::unique_ptr<ProgressiveMedium> *out) {
    if (!grid) return pnt_set_error(PNT_ERROR_INVALID_ARGUMENT, "progressive medium: no grid");
    ProgressiveMedium *m = new (std::nothrow) ProgressiveMedium(std::move(name), std::move(grid), settings);
    if (m == nullptr || !m->recorders_)
      return delete m, pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "progressive medium: out of memory");
    out->reset(m);
    return PNT_OK;
  }
  // The grid Create makes (adapters that build the grid themselves).
  static pnt_status MakeGrid(const float box_min[3], const float box_max[3],
                             const MediumSettings &settings, Grid *out) {
    pnt_grid_desc desc;
    pnt_grid_desc_init_box(&desc, box_min, box_max, settings.resolution[0]);
    for (int a = 1; a < 3; ++a) desc.resolution[a] = settings.resolution[a];
    desc.initial_majorant = settings.initial_majorant;
    desc.delta_absolute = settings.delta_absolute;
    desc.delta_relative = settings.delta_relative;
    desc.max_majorant = settings.max_majorant;
    Grid grid;
    pnt_status status = Grid::Create(desc, &grid);
    if (status == PNT_OK && settings.learning_rule.flags != PNT_LEARN_PAPER)
      status = pnt_grid_set_learning(grid.get(), &settings.learning_rule);
    if (status == PNT_OK && !settings.load_path.empty()) status = grid.LoadMajorants(settings.load_path);
    if (status == PNT_OK) *out = std::move(grid);
    return status;
  }

  const std::string &name() const { return name_; }
  const MediumSettings &medium_settings() const { return settings_; }
  const Grid &grid() const { return grid_; }

  // ---- workers, during a pass ----
  pnt_recorder *LocalRecorder() { return recorders_->Local(); }
  pnt_recorder *WorkerRecorder(size_t worker) const { return workers_[worker].get(); }
  float probe_probability() const { return probe_probability_; }
  float initial_majorant() const { return initial_majorant_; }
  uint32_t discovery_points() const { return discovery_points_; }
  // Counts one discovery probe (a density evaluation outside the estimate).
  void CountProbe(bool exceeded = false) {
    probes_.fetch_add(1, std::memory_order_relaxed);
    if (exceeded) probe_excess_.fetch_add(1, std::memory_order_relaxed);
  }
  uint64_t probes() const { return probes_.load(std::memory_order_relaxed); }

  // ---- pass boundaries ----
  // n fixed recorders, WorkerRecorder(0 .. n-1), replacing earlier ones.
  pnt_status ReserveWorkers(size_t n) {
    std::vector<Recorder> fresh;
    if (!MakeRecorders(grid_.get(), n, &fresh))
      return pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "%s: out of memory for recorders", name_.c_str());
    workers_.swap(fresh);
    return PNT_OK;
  }
  size_t worker_count() const { return workers_.size(); }
  void SetMerge(MergeFn merge) { merge_ = std::move(merge); }
  void SetDiscoveryPoints(uint32_t points) { discovery_points_ = points; }

  // Ends this medium's pass (the kind and weight go into the history).
  // Errors: the merge's (nothing recorded; the pass can be ended again).
  pnt_status EndPass(PassRecord *record = nullptr, PassKind kind = PassKind::kNone,
                     double weight = 0.0) {
    PassRecord r{};
    r.kind = kind;
    r.weight = weight;
    std::vector<pnt_recorder *> raw;
    if (!Collect(&raw))
      return pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "end of pass: out of memory");
    pnt_status status = merge_ ? merge_(grid_.get(), raw.data(), raw.size(), &r.stats)
                               : pnt_grid_end_pass(grid_.get(), raw.data(), raw.size(), &r.stats);
    if (status != PNT_OK) return status;
    r.probes = probes_.exchange(0, std::memory_order_relaxed);
    r.probe_excess = probe_excess_.exchange(0, std::memory_order_relaxed);
    UpdateProbeProbability();
    r.after = grid_.summary();
    try {
      history_.push_back(r);
    } catch (const std::bad_alloc &) {  // the grid has moved on; only the record is lost
      return pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "end of pass: out of memory for the history");
    }
    if (record) *record = r;
    return PNT_OK;
  }
  // Drops what the recorders hold (a cancelled pass leaves no trace).
  void ResetRecorders() {
    std::vector<pnt_recorder *> raw;
    if (Collect(&raw))
      for (pnt_recorder *r : raw) pnt_recorder_reset(r);
    probes_.store(0, std::memory_order_relaxed);
    probe_excess_.store(0, std::memory_order_relaxed);
  }

  const std::vector<PassRecord> &history() const { return history_; }

  // ---- checkpoints (pass boundaries) ----
  // The grid (pnt_grid_serialize) and its learning state
  // (pnt_grid_save_learning_state; "" when the grid does not learn).
  pnt_status SaveGrid(std::string *grid, std::string *learning) const {
    std::string g(size_t(pnt_grid_serialized_size(grid_.get())), '\0');
    uint64_t written = 0;
    pnt_status status = pnt_grid_serialize(grid_.get(), &g[0], g.size(), &written);
    if (status != PNT_OK) return status;
    g.resize(size_t(written));
    std::string l(size_t(pnt_grid_learning_state_size(grid_.get())), '\0');
    if (!l.empty()) {
      status = pnt_grid_save_learning_state(grid_.get(), &l[0], l.size(), &written);
      if (status != PNT_OK) return status;
    }
    grid->swap(g);
    learning->swap(l);
    return PNT_OK;
  }
  // Replaces the grid with a saved one of the same descriptor: `prepare`
  // (may be empty) runs on the new grid first (priors are not in the
  // state), then this grid's learning rule and the saved learning state;
  // every recorder is recreated on the new grid (trackers holding the old
  // grid or recorders must be rebound), the probe probability follows its
  // pass count, the history becomes `history`. Errors: CORRUPT_DATA and
  // friends from the core, MISMATCH (another descriptor or learning
  // state); nothing changes on error.
  pnt_status RestoreGrid(const std::string &grid, const std::string &learning,
                         std::vector<PassRecord> history,
                         const std::function<pnt_status(pnt_grid *)> &prepare = {}) {
    pnt_grid *raw = nullptr;
    pnt_status status = pnt_grid_deserialize(grid.data(), grid.size(), &raw);
    if (status != PNT_OK) return status;
    Grid g(raw);
    pnt_grid_desc a = g.desc(), b = grid_.desc();
    if (std::memcmp(&a, &b, sizeof a) != 0)  // all 4-byte fields: no padding
      return pnt_set_error(PNT_ERROR_MISMATCH, "%s: the saved grid is not this run's", name_.c_str());
    if (learning.size() != pnt_grid_learning_state_size(grid_.get()))
      return pnt_set_error(PNT_ERROR_MISMATCH, "%s: the saved learning state is not this run's",
                           name_.c_str());
    if (prepare && (status = prepare(g.get())) != PNT_OK) return status;
    pnt_learn_desc ld;
    pnt_grid_get_learning(grid_.get(), &ld);
    if (ld.flags && ((status = pnt_grid_set_learning(g.get(), &ld)) != PNT_OK ||
                     (status = pnt_grid_load_learning_state(g.get(), learning.data(),
                                                            learning.size())) != PNT_OK))
      return status;
    std::unique_ptr<ThreadRecorders> pool(new (std::nothrow) ThreadRecorders(g.get()));
    std::vector<Recorder> fresh;
    if (!pool || !MakeRecorders(g.get(), workers_.size(), &fresh))
      return pnt_set_error(PNT_ERROR_OUT_OF_MEMORY, "%s: out of memory", name_.c_str());
    workers_.swap(fresh);  // recorders before their grid
    recorders_.swap(pool);
    fresh.clear();
    pool.reset();
    grid_ = std::move(g);
    history_.swap(history);
    probes_.store(0, std::memory_order_relaxed);
    probe_excess_.store(0, std::memory_order_relaxed);
    UpdateProbeProbability();
    return PNT_OK;
  }

 protected:
  ProgressiveMedium(std::string name, Grid grid, const MediumSettings &settings)
      : name_(std::move(name)),
        settings_(settings),
        grid_(std::move(grid)),
        recorders_(new (std::nothrow) ThreadRecorders(grid_.get())) {
    initial_majorant_ = grid_.desc().initial_majorant;
    UpdateProbeProbability();
  }

 private:
  static bool MakeRecorders(const pnt_grid *grid, size_t n, std::vector<Recorder> *out) {
    try {
      out->resize(n);
    } catch (const std::bad_alloc &) {
      return false;
    }
    for (Recorder &r : *out)
      if (Recorder::Create(grid, &r) != PNT_OK) return false;
    return true;
  }
  bool Collect(std::vector<pnt_recorder *> *raw) const {
    try {
      recorders_->Collect(raw);
      for (const Recorder &r : workers_) raw->push_back(r.get());
    } catch (const std::bad_alloc &) {
      return false;
    }
    return true;
  }
  void UpdateProbeProbability() {
    probe_probability_ =
        ProbeProbability(settings_.probe_rate, settings_.probe_decay, grid_.pass_count());
  }

  std::string name_;
  MediumSettings settings_;
  Grid grid_;
  std::unique_ptr<ThreadRecorders> recorders_;  // stable address
  std::vector<Recorder> workers_;
  MergeFn merge_;
  std::vector<PassRecord> history_;
  float initial_majorant_ = 0.f;
  float probe_probability_ = 0.f;
  std::atomic<uint64_t> probes_{0};
  std::atomic<uint64_t> probe_excess_{0};
  uint32_t discovery_points_ = 0;
};

}  // namespace pnt

#endif  // PNT_CPP_PROGRESSIVE_MEDIUM_HPP
