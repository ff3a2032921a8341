// SPDX-License-Identifier: Apache-2.0
// render_checkpoint.cpp — pnt-render's checkpoints: the fingerprint a resume must match and
// the renderer's state to and from CheckpointData (the bytes: checkpoint_io.h).
#include "render.h"
#include "render_worker.h"
#include "checkpoint_io.h"
#include "fingerprint.h"
#include "text_file.h"
#include "pnt_fail.h"

#include <cstring>
#include <sstream>
#include <utility>

namespace pntr {

// Settings and scene through the by-construction hashers (fingerprint.h),
// the renderer's resolved values, and the medium's content (computed once:
// a 32^3 sampling). The readable head says what differs at a glance.
std::string Renderer::fingerprint() const {
  if (medium_hash_.empty()) {
    Hasher m;
    medium_->hash_content(m);
    medium_hash_ = hex64(m.value());
  }
  Hasher st, sc;
  hash_settings(st, settings_);
  hash_scene(sc, scene_);
  // resolved here: the depth, the majorant mode the trackers run, and the
  // backend (the SIMD path is not bit-identical to the scalar one)
  st.add(max_depth_), st.add(tracker_mode_), st.add(backend_);
  std::ostringstream s;
  s << "v" << kCheckpointVersion << " " << width_ << "x" << height_ << " spp" << settings_.spp
    << " " << mode_name(settings_.mode) << " " << backend_ << " settings " << hex64(st.value())
    << " scene " << hex64(sc.value()) << " medium " << medium_hash_;
  return s.str();
}

// Every file pnt-render writes goes through the core's atomic writer, so
// they share the grid files' policies (pnt_io.h): temporary + fsync +
// rename, symlinks write their target, non-regular targets are refused,
// temporaries of a killed run are removed by the next write.
pnt_status write_file_atomic(const std::string &path, const std::string &data) {
  return pnt_file_write_atomic(path.c_str(), data.data(), data.size());
}

// The renderer's checkpointed state, one CheckpointData field per member,
// visited as f(field, member) by save (copy out) and load (move in). All
// of CheckpointData is bound here: a field added there stops the build
// until it is paired with its member or listed as handled apart.
template <class R, class F>
void Renderer::each_checkpointed(R &r, CheckpointData &c, F f) {
  auto &[fingerprint, width, height, passes, total_evals, total_exceeded, total_probes,
         weight_sum, image_passes, discovery_evals, discovered, schedule, indicator, sum, evals,
         exceeded, last_evals, last_exceeded, last, last_initial, grid, learning] = c;
  f(passes, r.passes_), f(total_evals, r.total_evals_), f(total_exceeded, r.total_exceeded_);
  f(total_probes, r.total_probes_), f(weight_sum, r.weight_sum_), f(image_passes, r.image_passes_);
  f(discovery_evals, r.discovery_evals_), f(discovered, r.discovered_), f(indicator, r.indicator_);
  f(sum, r.sum_), f(evals, r.evals_), f(exceeded, r.exceeded_), f(last_evals, r.last_evals_);
  f(last_exceeded, r.last_exceeded_), f(last, r.last_), f(last_initial, r.last_initial_);
  // Apart: fingerprint, width and height (this run's, checked on load), and
  // the schedule, grid and learning state (the core's own checked formats).
  (void)fingerprint, (void)width, (void)height, (void)schedule, (void)grid, (void)learning;
}

pnt_status Renderer::save_checkpoint(const std::string &path) const {
  CheckpointData c;
  c.fingerprint = fingerprint();
  c.width = uint32_t(width_);
  c.height = uint32_t(height_);
  c.schedule = schedule_.Save();  // pnt_schedule_save's versioned bytes
  each_checkpointed(*this, c, [](auto &field, const auto &member) { field = member; });
  uint64_t gsize = pnt_grid_serialized_size(grid_.get());
  c.grid.assign(size_t(gsize), '\0');
  uint64_t written = 0;
  pnt_status st = pnt_grid_serialize(grid_.get(), &c.grid[0], gsize, &written);
  if (st != PNT_OK) return pnt_fail(st, "checkpoint: %s", pnt_last_error_message());
  c.grid.resize(size_t(written));
  // The grid's learning state (observations, tightening) after the grid.
  const uint64_t lsize = pnt_grid_learning_state_size(grid_.get());
  c.learning.assign(size_t(lsize), '\0');
  if (lsize &&
      (st = pnt_grid_save_learning_state(grid_.get(), &c.learning[0], lsize, &written)) != PNT_OK)
    return pnt_fail(st, "checkpoint: %s", pnt_last_error_message());
  return write_file_atomic(path, encode_checkpoint(c));
}

// The checkpoint's learning state onto the adopted grid g: the same rule as
// this run's grid, then the observations.
pnt_status Renderer::restore_learning(pnt_grid *g, const std::string &state) const {
  const uint64_t lsize = state.size();
  if (lsize != pnt_grid_learning_state_size(grid_.get()))
    return pnt_fail(PNT_ERROR_MISMATCH, "learning state does not match this run");
  pnt_learn_desc ld;
  pnt_grid_get_learning(grid_.get(), &ld);
  pnt_grid_desc gd;
  pnt_grid_get_desc(g, &gd);
  pnt_status st;
  if (settings_.prior && (st = set_prior(g, gd)) != PNT_OK) return st;  // priors are not in the state
  const bool control = pnt_grid_has_control(grid_.get());  // its evidence is in the state
  if ((control && (st = pnt_grid_enable_control(g)) != PNT_OK) ||
      (ld.flags && (st = pnt_grid_set_learning(g, &ld)) != PNT_OK) ||
      (lsize && (st = pnt_grid_load_learning_state(g, state.data(), lsize)) != PNT_OK))
    return pnt_fail(st, "learning state: %s", pnt_last_error_message());
  return PNT_OK;
}

pnt_status Renderer::load_checkpoint(const std::string &path) {
  // A checkpoint is read like every user-named input: never a blocking read
  // of a FIFO or device, never more than a checkpoint can hold.
  // Bound: this render's film plus the largest grid the core allows.
  const uint64_t max_bytes = uint64_t(width_) * uint64_t(height_) * kFilmBytesPerPixel +
                             uint64_t(PNT_MAX_CELLS) * 33u +  // majorants, learning state, control
                             (uint64_t(1) << 20);
  std::string data;
  pnt_status st = read_regular_file(path, max_bytes, &data);
  if (st != PNT_OK) return st;
  CheckpointExpect expect;
  expect.width = uint32_t(width_);
  expect.height = uint32_t(height_);
  expect.grid_cells = grid_.cell_count();
  expect.spp = settings_.spp;
  CheckpointData c;
  if ((st = decode_checkpoint(data, path, expect, &c)) != PNT_OK) return st;
  if (c.fingerprint != fingerprint())
    return pnt_fail(PNT_ERROR_MISMATCH,
                    "%s: checkpoint is of another scene or settings\n  checkpoint: %s\n  this run:   %s",
                    path.c_str(), c.fingerprint.c_str(), fingerprint().c_str());
  // What this run's settings fix must be what the file holds (a crafted
  // file with the right fingerprint is still refused).
  pnt::Schedule schedule;
  if ((st = pnt::Schedule::Load(c.schedule, &schedule)) != PNT_OK)  // decode checked it
    return pnt_fail(st, "%s: schedule: %s", path.c_str(), pnt_last_error_message());
  const pnt_schedule_desc a = schedule.desc(), b = schedule_.desc();
  if (a.discovery_rounds != b.discovery_rounds || a.discovery_budget != b.discovery_budget ||
      a.warmup != b.warmup || a.warmup_max_share != b.warmup_max_share ||
      a.settle_clamp_rate != b.settle_clamp_rate ||
      a.settle_fraction_change != b.settle_fraction_change ||
      (tracker_mode_ != PNT_MAJORANT_PROGRESSIVE &&
       (pnt_schedule_passes(schedule.get()) || c.indicator.size())))
    return pnt_fail(PNT_ERROR_MISMATCH, "%s: schedule does not match this run", path.c_str());
  pnt_grid *raw = nullptr;
  st = pnt_grid_deserialize(c.grid.data(), c.grid.size(), &raw);
  if (st != PNT_OK) return pnt_fail(st, "%s: grid: %s", path.c_str(), pnt_last_error_message());
  pnt::Grid g(raw);
  pnt_grid_desc gd_file, gd_run;
  pnt_grid_get_desc(g.get(), &gd_file);
  pnt_grid_get_desc(grid_.get(), &gd_run);
  if (std::memcmp(&gd_file, &gd_run, sizeof gd_file) != 0)  // all 4-byte fields: no padding
    return pnt_fail(PNT_ERROR_MISMATCH, "%s: grid does not match this run", path.c_str());
  if ((st = restore_learning(g.get(), c.learning)) != PNT_OK)
    return pnt_fail(st, "%s: %s", path.c_str(), pnt_last_error_message());
  // Adopt the checkpoint's grid whole: its pass count sets the probes'
  // probability (pnt_tracker.probe_rate), so copying the majorants alone
  // would not resume bit-exactly. Recorders are bound to their grid.
  std::vector<pnt::Recorder> fresh(workers_.size());
  for (pnt::Recorder &rec : fresh)
    if ((st = pnt::Recorder::Create(g.get(), &rec)) != PNT_OK)
      return pnt_fail(st, "%s: recorder: %s", path.c_str(), pnt_last_error_message());
  for (size_t t = 0; t < fresh.size(); ++t) {
    workers_[t]->recorder = std::move(fresh[t]);  // the old one is freed here
    workers_[t]->tracker.recorder = workers_[t]->recorder.get();
    workers_[t]->tracker.grid = g.get();
    if (workers_[t]->simd &&
        (st = workers_[t]->simd->rebind(g.get(), workers_[t]->recorder.get())) != PNT_OK)
      return pnt_fail(st, "%s: SIMD tracker: %s", path.c_str(), pnt_last_error_message());
  }
  grid_ = std::move(g);
  each_checkpointed(*this, c, [](auto &field, auto &member) { member = std::move(field); });
  schedule_ = std::move(schedule);
  return PNT_OK;
}

}  // namespace pntr
