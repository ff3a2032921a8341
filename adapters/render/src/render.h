// render.h — pnt-render's core: progressive passes of a volumetric path
// tracer over one medium, with the majorant modes of the paper's comparison.
//
// A pass renders spp samples per pixel with the majorant grid fixed; then
// (progressive mode) pnt_grid_end_pass merges every thread's recorder and
// raises the exceeded cells. The image is the average of all passes.
// Determinism: a pixel's samples in pass p use the random stream
// (seed, pixel, p, sample), and the merge is order-independent, so the
// result is bit-identical for any thread count and after a resume.
#ifndef PNT_RENDER_RENDER_H
#define PNT_RENDER_RENDER_H

#include "medium.h"
#include "scene.h"

#include <pnt/pnt.h>
#include <pnt/pnt_trackers.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pntr {

struct SimdPath;
struct PathState;

// Which pnt tracker traces the rays: the scalar one (pnt_trackers.h), the
// SIMD one batched wavefront-style (render_simd.h), or OpenCL (not wired to
// the path tracer yet: setup fails with a message).
enum class TrackerBackend { Scalar, Simd, OpenCl };

enum class MajorantMode {
  Progressive,  // start at `initial`, clamp + record, raise at pass ends
  Oracle,       // per-cell maximum of the voxels (pbrt-v4's MajorantGrid)
  Constant,     // one global majorant `constant`, not clamped
  Fixed         // the progressive start grid, never raised, not clamped
};

const char *mode_name(MajorantMode m);

struct RenderSettings {
  MajorantMode mode = MajorantMode::Progressive;
  float initial = 0.01f;       // progressive / fixed: starting majorant
  float delta = 0.2f;          // progressive: absolute delta of a raise
  float delta_relative = 0.0f; // progressive: relative delta
  uint32_t grid_res = 16;      // majorant grid cells per axis (pbrt-v4: 16 for grids)
  float constant = 1.0f;       // constant mode's majorant
  pnt_free_flight_method free_flight = PNT_FREE_FLIGHT_DELTA;
  pnt_transmittance_estimator nee = PNT_ESTIMATOR_RATIO;
  bool walk_on = true;         // ratio tracking walks on after weight 0
  // progressive: discovery probes of the trackers (pnt_tracker.probe_rate /
  // probe_decay; recorded-only evaluations, the estimates are unchanged).
  // 0.1: best of 0.05/0.1/0.25/1/4 at equal evaluations in docs/render.md
  // (0: the paper's method, no probes).
  float probe_rate = 0.1f;
  float probe_decay = 1.0f;
  bool skip_first_pass = false; // leave pass 1 out of the average (image())
  int spp = 1;                 // samples per pixel per pass
  int max_depth = -1;          // -1: the scene's (Integrator maxdepth)
  int threads = 0;             // 0: all cores
  uint64_t seed = 1;
  bool jitter = true;          // false: pixel centres (tests)
  std::string warm_start;      // a saved pnt grid to start from
  TrackerBackend tracker = TrackerBackend::Simd; // falls back to scalar
                               // where SIMD lacks a feature (see warnings)
};

// What one pass did.
struct PassReport {
  uint64_t pass = 0;           // index of the pass just rendered
  uint64_t evaluations = 0;    // density evaluations in the pass
  uint64_t exceeded = 0;       // evaluations above the majorant (clamped in
                               // progressive, silently biased otherwise)
  uint64_t invalid = 0;
  uint64_t probes = 0;         // of `evaluations`: discovery probes
  uint32_t cells_exceeded = 0, cells_raised = 0;
  double seconds = 0;
};

class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer &) = delete;
  Renderer &operator=(const Renderer &) = delete;

  // Builds the medium, the grid and one tracker + recorder per thread.
  bool setup(const Scene &scene, const RenderSettings &settings, std::string *err);
  // The same with an explicit medium (tests: analytic pnt_media media).
  bool setup_with_medium(const Scene &scene, std::unique_ptr<Medium> medium,
                         const RenderSettings &settings, std::string *err);

  // Renders one pass and (progressive) ends it on the grid. If *cancel
  // becomes true mid-pass, the pass is dropped (nothing changes) and false
  // is returned with *err = "cancelled".
  bool render_pass(PassReport *report, const std::atomic<bool> *cancel, std::string *err);

  int width() const { return width_; }
  int height() const { return height_; }
  uint64_t passes() const { return passes_; }
  uint64_t total_evaluations() const { return total_evals_; }
  uint64_t total_exceeded() const { return total_exceeded_; }
  uint64_t total_probes() const { return total_probes_; }
  pnt_grid *grid() { return grid_; }
  const Medium &medium() const { return *medium_; }
  const std::vector<std::string> &warnings() const { return warnings_; }
  int thread_count() const { return int(workers_.size()); }
  // The tracker actually used: "scalar" or "simd-<target>" (e.g. simd-AVX3).
  const std::string &tracker_backend() const { return backend_; }
  // The camera ray through raster point (x + jx, y + jy), y down from the
  // top; d is unit length.
  void camera_ray(int x, int y, float jx, float jy, Vec3 *o, Vec3 *d) const;

  // The average of all passes (without pass 1 if skip_first_pass and more
  // than one pass is done), RGB float, row-major from the top-left.
  void image(std::vector<float> *rgb) const;
  // The last pass's image (spp average), RGB.
  const std::vector<float> &last_pass() const { return last_; }
  // AOVs: density evaluations per pixel per pass (mean over passes), and the
  // clamp (exceeded) rate per pixel in the last pass and over all passes.
  void aov_evaluations(std::vector<float> *out) const;
  void aov_clamp_rate_last(std::vector<float> *out) const;
  void aov_clamp_rate_all(std::vector<float> *out) const;

  // Checkpoints: the accumulated sums, pass count and counters, the settings
  // fingerprint and the grid, written atomically (temp file + rename).
  bool save_checkpoint(const std::string &path, std::string *err) const;
  bool load_checkpoint(const std::string &path, std::string *err);
  // Identifies scene + settings that change the image (not threads).
  std::string fingerprint() const;

 private:
  struct Worker;
  void render_rows(Worker &w, std::atomic<int> &next_row, const std::atomic<bool> *cancel,
                   std::atomic<bool> &cancelled);
  Rgb trace(Worker &w, Vec3 o, Vec3 d, pnt_rng &rng) const;
  // The SIMD fast path (render_simd.cpp).
  void render_rows_simd(SimdPath &sp, pnt_tracker_counts *counts, std::atomic<int> &next_row,
                        const std::atomic<bool> *cancel, std::atomic<bool> &cancelled);
  void render_rows_batch_simd(SimdPath &sp, int y0, int y1, pnt_tracker_counts *counts);
  size_t simd_free_flights(SimdPath &sp, std::vector<PathState> &paths,
                           std::vector<pnt_rng> &rngs) const;
  void simd_shadow_rays(SimdPath &sp, std::vector<PathState> &paths,
                        std::vector<pnt_rng> &rngs) const;
  void simd_scatter(std::vector<PathState> &paths, std::vector<pnt_rng> &rngs) const;
  Rgb environment(Vec3 d) const;
  bool attach_simd(Worker &w, std::string *err);

  Scene scene_;
  RenderSettings settings_;
  std::unique_ptr<Medium> medium_;
  Mat4 world_from_camera_, object_from_render_;
  pnt_grid *grid_ = nullptr;
  std::vector<std::unique_ptr<Worker>> workers_;
  pnt_majorant_mode tracker_mode_ = PNT_MAJORANT_FIXED;
  int width_ = 0, height_ = 0, max_depth_ = 5;
  float tan_half_ = 1;
  std::vector<std::string> warnings_;
  std::string backend_ = "scalar";

  // accumulators (double sums make the average exact and order-fixed)
  std::vector<double> sum_;            // 3 per pixel
  std::vector<uint64_t> evals_, exceeded_;  // per pixel, all passes
  std::vector<uint32_t> last_evals_, last_exceeded_;
  std::vector<float> last_;            // last pass, 3 per pixel
  // the pass being rendered (moved to last_* only when it completes, so a
  // cancelled pass leaves no trace)
  std::vector<float> pass_rgb_;
  std::vector<uint32_t> pass_evals_, pass_exceeded_;
  uint64_t passes_ = 0, total_evals_ = 0, total_exceeded_ = 0, total_probes_ = 0;
};

}  // namespace pntr

#endif
