// SPDX-License-Identifier: Apache-2.0
// handles.hpp — RAII owners of the pnt C handles (pnt_grid, pnt_recorder,
// pnt_schedule).
//
// Move-only, never throw. Creation reports failure with the C status and
// leaves the output empty; ErrorString() turns a status into a message that
// includes the calling thread's last pnt error.
#ifndef PNT_CPP_HANDLES_HPP
#define PNT_CPP_HANDLES_HPP

#include <pnt/pnt.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace pnt {

// "<status string>: <last error message>" for a failed call on this thread.
inline std::string ErrorString(pnt_status status) {
  std::string text = pnt_status_string(status);
  const char *message = pnt_last_error_message();
  if (message != nullptr && message[0] != '\0') {
    text += ": ";
    text += message;
  }
  return text;
}

// Owns one pnt_grid (the shared majorant grid).
class Grid {
 public:
  Grid() = default;
  // Adopts a grid created by the C API (nullptr makes an empty Grid).
  explicit Grid(pnt_grid *grid) noexcept : grid_(grid) {}

  // Creates a grid; on failure *out is left empty and the status returned.
  static pnt_status Create(const pnt_grid_desc &desc, Grid *out) {
    pnt_grid *grid = nullptr;
    pnt_status status = pnt_grid_create(&desc, &grid);
    if (status == PNT_OK) *out = Grid(grid);
    return status;
  }
  // Loads a saved grid (box, resolution, policy, majorants, pass count).
  static pnt_status Load(const std::string &path, Grid *out) {
    pnt_grid *grid = nullptr;
    pnt_status status = pnt_grid_load(path.c_str(), &grid);
    if (status == PNT_OK) *out = Grid(grid);
    return status;
  }

  pnt_grid *get() const noexcept { return grid_.get(); }
  explicit operator bool() const noexcept { return grid_ != nullptr; }

  pnt_grid_desc desc() const {
    pnt_grid_desc d;
    pnt_grid_get_desc(get(), &d);
    return d;
  }
  uint32_t cell_count() const { return pnt_grid_cell_count(get()); }
  uint64_t pass_count() const { return pnt_grid_pass_count(get()); }
  float majorant(uint32_t cell) const { return pnt_grid_majorant(get(), cell); }
  const float *majorants() const { return pnt_grid_majorants(get()); }
  pnt_grid_summary summary() const {
    pnt_grid_summary s;
    pnt_grid_summarize(get(), &s);
    return s;
  }

  // Save/load passthrough (pnt_io.h): atomic save; warm start in place.
  pnt_status Save(const std::string &path) const {
    return pnt_grid_save(get(), path.c_str());
  }
  pnt_status LoadMajorants(const std::string &path) {
    return pnt_grid_load_majorants(get(), path.c_str());
  }

 private:
  struct Deleter {
    void operator()(pnt_grid *grid) const noexcept { pnt_grid_destroy(grid); }
  };
  std::unique_ptr<pnt_grid, Deleter> grid_;
};

// Owns one pnt_recorder (one thread's clamp + record state).
class Recorder {
 public:
  Recorder() = default;
  explicit Recorder(pnt_recorder *recorder) noexcept : recorder_(recorder) {}

  static pnt_status Create(const pnt_grid *grid, Recorder *out) {
    pnt_recorder *recorder = nullptr;
    pnt_status status = pnt_recorder_create(grid, &recorder);
    if (status == PNT_OK) *out = Recorder(recorder);
    return status;
  }

  pnt_recorder *get() const noexcept { return recorder_.get(); }
  explicit operator bool() const noexcept { return recorder_ != nullptr; }

  float Clamp(uint32_t cell, float density) {
    return pnt_clamp(get(), cell, density);
  }
  pnt_recorder_counts counts() const {
    pnt_recorder_counts c;
    pnt_recorder_get_counts(get(), &c);
    return c;
  }

 private:
  struct Deleter {
    void operator()(pnt_recorder *r) const noexcept { pnt_recorder_destroy(r); }
  };
  std::unique_ptr<pnt_recorder, Deleter> recorder_;
};

// Owns one pnt_schedule (discovery, warm-up and pass weights of a render).
class Schedule {
 public:
  Schedule() = default;
  explicit Schedule(pnt_schedule *schedule) noexcept : schedule_(schedule) {}

  static pnt_status Create(const pnt_schedule_desc &desc, uint64_t image_passes, Schedule *out) {
    pnt_schedule *schedule = nullptr;
    pnt_status status = pnt_schedule_create(&desc, image_passes, &schedule);
    if (status == PNT_OK) *out = Schedule(schedule);
    return status;
  }
  // From pnt_schedule_save's bytes; on failure *out is left as it was.
  static pnt_status Load(const std::string &state, Schedule *out) {
    pnt_schedule *schedule = nullptr;
    pnt_status status = pnt_schedule_load(state.data(), state.size(), &schedule);
    if (status == PNT_OK) *out = Schedule(schedule);
    return status;
  }
  // pnt_schedule_save's bytes ("" for an empty Schedule).
  std::string Save() const {
    std::string state(size_t(pnt_schedule_state_size(get())), '\0');
    uint64_t written = 0;
    if (state.empty() || pnt_schedule_save(get(), &state[0], state.size(), &written) != PNT_OK)
      return std::string();
    return state;
  }

  pnt_schedule *get() const noexcept { return schedule_.get(); }
  explicit operator bool() const noexcept { return schedule_ != nullptr; }

  pnt_schedule_desc desc() const {
    pnt_schedule_desc d;
    pnt_schedule_get_desc(get(), &d);
    return d;
  }

 private:
  struct Deleter {
    void operator()(pnt_schedule *s) const noexcept { pnt_schedule_destroy(s); }
  };
  std::unique_ptr<pnt_schedule, Deleter> schedule_;
};

}  // namespace pnt

#endif  // PNT_CPP_HANDLES_HPP
