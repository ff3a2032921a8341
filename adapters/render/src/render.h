/* SPDX-License-Identifier: Apache-2.0 */
// render.h — pnt-render's core: progressive passes of a volumetric path
// tracer over one medium, with the majorant modes of the paper's comparison.
//
// A pass renders spp samples per pixel with the majorant grid fixed; then
// (progressive mode) pnt_grid_end_pass merges every thread's recorder and
// raises the exceeded cells. Progressive mode by default (pnt_schedule.h):
// discovery rounds trace the camera rays with probes only before the first
// pass, warm-up passes stay out of the image until the grid has settled,
// and the image is the average of the passes that entered, weighted by
// their samples. Oracle, constant and fixed modes: every pass enters.
// Determinism: a pixel's samples in pass p use the random stream
// (seed, pixel, p, sample), and the merge is order-independent, so the
// result is bit-identical for any thread count and after a resume.
#ifndef PNT_RENDER_RENDER_H
#define PNT_RENDER_RENDER_H

#include "medium.h"
#include "scene.h"

#include <pnt/pnt.h>
#include <pnt/pnt.hpp>
#include <pnt/pnt_trackers.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pntr {

struct SimdPath;
struct PathState;
struct RayQueue;
class BatchTracker;
struct CheckpointData;
class PassExchange;  // render_dist.h: several processes (mpirun)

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

// Bytes of film buffers per pixel (accumulators, last pass, the pass being
// rendered, AOV counters and indicators, the output image): what the film
// cap counts.
constexpr uint64_t kFilmBytesPerPixel = 104;

struct RenderSettings {
  MajorantMode mode = MajorantMode::Progressive;
  // The core's defaults (pnt_grid.h), never copies of their values.
  float initial = PNT_DEFAULT_INITIAL_MAJORANT;        // progressive / fixed: start
  float delta = PNT_DEFAULT_DELTA_ABSOLUTE;            // progressive: absolute delta
  float delta_relative = PNT_DEFAULT_DELTA_RELATIVE;   // progressive: relative delta
  // progressive: the outlier cap (pnt_grid_desc.max_majorant). A density
  // above it (a shader bug returning 1e30) is clamped to it instead of
  // becoming the cell's majorant for good; pnt-render warns when a cell
  // reaches it. 1e6 per unit length is far above any physical extinction
  // of the shipped scenes (<= ~100) and keeps a crossing of a 1/16 cell
  // under ~6e4 steps.
  float max_majorant = 1e6f;
  // The film memory cap, checked before any film buffer is allocated.
  uint64_t max_film_bytes = uint64_t(4) << 30;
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
  // progressive: discovery before the first pass (pnt_schedule.h; off: the
  // paper's method). Budget: discovery_budget evaluations per grid cell
  // (16 x 16^3 = 65536 by default), in rounds of 1, 2, 4, ... stratified
  // probes per majorant segment of every camera ray (round 1 always runs,
  // on a hashed share of the camera samples when all of them would cost
  // more than a third of the budget). A budget of 0: no discovery.
  // On grids that learn coarse-to-fine (learning with
  // PNT_LEARN_COARSE_TO_FINE) discovery costs what the image does, not what
  // the grid does: discovery_per_sample evaluations per camera sample of one
  // pass (pixels x spp; beyond 4096 samples E x sqrt(4096 x samples)) for
  // all rounds, in rounds of 1, 2, 4, ... stratified
  // points per RAY (pnt_tracker_discover_points), and the paths cover what
  // the tracer traces: from a point of each camera ray chosen by density,
  // the shadow ray of each distant light and one phase-sampled bounce
  // (discovery_secondary; off: camera rays only). discovery_budget (per
  // cell) is then unused; it stays the budget of the other rules.
  bool discovery = true;
  double discovery_budget = 16.0;
  double discovery_per_sample = 1.0;
  bool discovery_secondary = true;
  bool warmup = true;          // progressive: the warm-up rule (pnt_schedule.h)
  // progressive: the grid's learning rule (pnt_grid_set_learning flags:
  // PNT_LEARN_DEFAULT = observations, coarse-to-fine, tightening, with
  // REINFER: inherited cells follow the current pyramid; 0 = the
  // paper's rule) and tightening's evaluation count.
  unsigned learning = PNT_LEARN_DEFAULT | PNT_LEARN_REINFER;
  unsigned tighten_evaluations = 64;
  // progressive: start from the medium's known per-cell bounds
  // (pnt_grid_set_prior): voxel/VDB maxima and analytic media are exact
  // (no learning needed there), the procedural cloud's are floors only.
  bool prior = false;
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
  // the bias indicator: share of the walked majorant path in cells still at
  // the initial majorant (progressive; pnt_pass_stats)
  double initial_path_fraction = 0;
  double weight = 0;           // the pass's weight in the image (0: warm-up)
  double seconds = 0;
};

class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer &) = delete;
  Renderer &operator=(const Renderer &) = delete;

  // Errors: every function returning pnt_status puts its message in the
  // core's channel (pnt_last_error_message(), on the calling thread).

  // Builds the medium, the grid and one tracker + recorder per thread.
  pnt_status setup(const Scene &scene, const RenderSettings &settings);
  // The same with an explicit medium (tests: analytic pnt_media media).
  pnt_status setup_with_medium(const Scene &scene, std::unique_ptr<Medium> medium,
                               const RenderSettings &settings);

  // Renders one pass and (progressive) ends it on the grid. If *cancel
  // becomes true mid-pass, the pass is dropped (nothing changes) and
  // PNT_ERROR_CANCELLED is returned. A tracker call that returns TOO_LARGE
  // (its work bound: a majorant far too large for the medium) fails the
  // pass the same way with PNT_ERROR_TOO_LARGE and a message saying so.
  pnt_status render_pass(PassReport *report, const std::atomic<bool> *cancel);
  // The number of passes meant to enter the image (--passes N), which
  // bounds the warm-up (pnt_schedule.h); 0: open-ended. Before pass 1 it
  // is taken as is. After passes (a resumed checkpoint of another N) it is
  // taken only when the passes so far are those a render of N would have
  // rendered (its warm-up cap never decided differently), so the result
  // stays bit-identical to an uninterrupted render; else PNT_ERROR_MISMATCH
  // (nothing changes).
  pnt_status set_image_passes(uint64_t n);
  // Runs the discovery rounds now (render_pass does it before pass 1 when
  // they have not run). Progressive mode with discovery on; else a no-op.
  // PNT_ERROR_CANCELLED when *cancel became true (the round is dropped).
  pnt_status discover(const std::atomic<bool> *cancel);

  int width() const { return width_; }
  int height() const { return height_; }
  uint64_t passes() const { return passes_; }  // rendered, warm-up included
  uint64_t image_passes() const { return image_passes_; }  // in the image
  uint64_t warmup_passes() const { return passes_ - image_passes_; }
  uint32_t discovery_rounds() const { return pnt_schedule_rounds(schedule_.get()); }
  uint64_t discovery_evaluations() const { return discovery_evals_; }
  // per discovery round and per pass: the indicator (initial_path_fraction)
  const std::vector<double> &indicator_history() const { return indicator_; }
  uint64_t total_evaluations() const { return total_evals_; }
  uint64_t total_exceeded() const { return total_exceeded_; }
  uint64_t total_probes() const { return total_probes_; }
  pnt_grid *grid() { return grid_.get(); }
  const Medium &medium() const { return *medium_; }
  const std::vector<std::string> &warnings() const { return warnings_; }
  int thread_count() const { return int(workers_.size()); }
  // The tracker actually used: "scalar" or "simd-<target>" (e.g. simd-AVX3).
  const std::string &tracker_backend() const { return backend_; }
  // The camera ray through raster point (x + jx, y + jy), y down from the
  // top; d is unit length.
  void camera_ray(int x, int y, float jx, float jy, Vec3 *o, Vec3 *d) const;
  // The same with the jitter drawn from rng (pixel centres without jitter).
  void jittered_camera_ray(int x, int y, pnt_rng &rng, Vec3 *o, Vec3 *d) const;

  // The samples-weighted average of the passes in the image (see above; with
  // skip_first_pass pass 1 weighs 0). While no pass has entered yet (warm-up)
  // it is the last pass, so there is always a picture. RGB float,
  // row-major from the top-left.
  void image(std::vector<float> *rgb) const;
  // The last pass's image (spp average), RGB.
  const std::vector<float> &last_pass() const { return last_; }
  // AOVs: density evaluations per pixel per pass (mean over passes), and the
  // clamp (exceeded) rate per pixel in the last pass and over all passes.
  void aov_evaluations(std::vector<float> *out) const;
  void aov_clamp_rate_last(std::vector<float> *out) const;
  void aov_clamp_rate_all(std::vector<float> *out) const;
  // The bias indicator per pixel: share of the pixel's walked majorant path
  // in cells still at the initial majorant, in the last pass.
  void aov_initial_path_last(std::vector<float> *out) const;

  // Several processes (render_dist.h): from now on this one renders only
  // rows_of_rank(height, row_block(), ex->rank(), ex->size()) and ends
  // passes through ex (nullptr: one process, every row). Before the first
  // pass; ex outlives the renderer's passes.
  void set_exchange(PassExchange *ex);
  // Rows per block dealt to a rank: the SIMD batch, so batches (and the
  // image) are the same for any number of processes.
  int row_block() const;
  // Collective: rank 0 receives every other rank's rows (film, counters
  // and AOVs), so that its image(), AOVs and checkpoints cover the whole
  // image. A no-op in one process.
  pnt_status gather_film();

  // The bounce loop's free-flight batches so far, their rays, and the
  // batch tracker's lanes (1: the scalar tracker): how full batches run.
  void batch_fill(uint64_t *batches, uint64_t *rays, uint64_t *lanes) const;

  // Checkpoints: the accumulated sums, pass count and counters, the settings
  // fingerprint and the grid, written atomically (temp file + rename).
  pnt_status save_checkpoint(const std::string &path) const;
  pnt_status load_checkpoint(const std::string &path);
  // Identifies scene + settings that change the image (not threads).
  std::string fingerprint() const;

 private:
  struct Worker;
  void render_rows(Worker &w, std::atomic<int> &next_row, const std::atomic<bool> *cancel,
                   std::atomic<bool> &cancelled);
  void discover_rows(Worker &w, std::atomic<int> &next_row, uint32_t points,
                     const std::atomic<bool> *cancel, std::atomic<bool> &cancelled);
  template <class Rows> bool run_rows(Rows rows, const std::atomic<bool> *cancel);
  bool discovery_sample(size_t pixel, int sample) const;
  void discover_path(Worker &w, Vec3 o, Vec3 d, float t0, float t1, uint32_t points,
                     pnt_rng &rng) const;
  bool path_discovery() const;
  int discovery_rays_per_path() const;
  double discovery_round_cost() const;
  pnt_status end_pass(pnt_pass_stats *st);
  pnt_status restore_learning(pnt_grid *g, const std::string &state) const;
  template <class R, class F> static void each_checkpointed(R &r, CheckpointData &c, F f);
  uint64_t take_too_large();
  pnt_status too_large_error(uint64_t calls, const char *what);
  pnt_status too_large_failure(const char *what);
  // setup_with_medium's steps, in order.
  pnt_status setup_grid();
  pnt_status set_prior(pnt_grid *grid, const pnt_grid_desc &gd) const;
  pnt_status setup_workers();
  pnt_status setup_schedule();
  pnt_status setup_film();
  // The bounce loop over a batch tracker (render_bounce.cpp).
  void render_block(Worker &w, BatchTracker &bt, int y0, int y1);
  static constexpr size_t kBatchSlots = 512;   // paths in flight in a wide batch
  static constexpr size_t kBlockPaths = 8192;  // paths per block of rows (row_block)
  bool enters_box(PathState &p) const;
  void trace_refilled(Worker &w, BatchTracker &bt, PathState *paths, pnt_rng *rngs,
                      size_t n) const;
  void trace_paths(BatchTracker &bt, RayQueue &q, PathState *paths, pnt_rng *rngs,
                   size_t n) const;
  size_t free_flights(BatchTracker &bt, RayQueue &q, PathState *paths, pnt_rng *rngs,
                      size_t n) const;
  void shadow_rays(BatchTracker &bt, RayQueue &q, PathState *paths, pnt_rng *rngs,
                   size_t n) const;
  void scatter(PathState *paths, pnt_rng *rngs, size_t n) const;
  void queue_ray(RayQueue &q, Vec3 o, Vec3 d, float s0, float s1, const pnt_rng &rng,
                 uint32_t k) const;
  Rgb environment(Vec3 d) const;
  pnt_status attach_simd(Worker &w);

  Scene scene_;
  RenderSettings settings_;
  std::unique_ptr<Medium> medium_;
  Mat4 world_from_camera_, object_from_render_;
  pnt::Grid grid_;                             // before workers_: outlives
  std::vector<std::unique_ptr<Worker>> workers_;  // their recorders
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
  std::vector<float> last_initial_, pass_initial_;  // per pixel indicator
  uint64_t passes_ = 0, total_evals_ = 0, total_exceeded_ = 0, total_probes_ = 0;
  // discovery + warm-up (progressive), the image's weight
  pnt::Schedule schedule_;
  bool discovered_ = false;
  uint64_t image_passes_ = 0, discovery_evals_ = 0;
  double weight_sum_ = 0;
  double discovery_share_ = 1.0;  // of the camera samples that discover
  std::vector<double> indicator_;
  mutable std::string medium_hash_;  // fingerprint(): the medium's content, once
  PassExchange *exchange_ = nullptr;  // several processes, or none
  std::vector<int> rows_;             // the rows this process renders
};

}  // namespace pntr

#endif
