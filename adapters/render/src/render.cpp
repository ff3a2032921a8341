// SPDX-License-Identifier: Apache-2.0
// render.cpp — pnt-render's set-up (medium, grid, workers, schedule), the
// camera and discovery rows. The path tracer: render_bounce.cpp; the pass driver: render_passes.cpp; the
// film: render_film.cpp; checkpoints: render_checkpoint.cpp.
#include "render.h"
#include "render_dist.h"
#include "pnt_fail.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include "render_simd.h"
#include "render_tracker.h"
#include "render_worker.h"
#include "row_pool.h"

#include <unistd.h>

namespace pntr {

const char *mode_name(MajorantMode m) {
  switch (m) {
    case MajorantMode::Progressive: return "progressive";
    case MajorantMode::Oracle: return "oracle";
    case MajorantMode::Constant: return "constant";
    case MajorantMode::Fixed: return "fixed";
  }
  return "unknown";
}


Renderer::Renderer() = default;
// grid_ is declared before workers_, so the recorders go first.
Renderer::~Renderer() = default;

pnt_status Renderer::setup(const Scene &scene, const RenderSettings &settings) {
  pnt_status st = validate_scene(scene);
  if (st != PNT_OK) return st;
  const MediumDesc *desc = nullptr;
  for (const MediumDesc &m : scene.media)
    if (m.name == scene.boundary.medium) desc = &m;
  std::unique_ptr<Medium> medium;
  if ((st = Medium::create(*desc, scene.boundary, &medium, &warnings_)) != PNT_OK) return st;
  return setup_with_medium(scene, std::move(medium), settings);
}

pnt_status Renderer::setup_with_medium(const Scene &scene, std::unique_ptr<Medium> medium,
                                       const RenderSettings &settings) {
  scene_ = scene;
  settings_ = settings;
  medium_ = std::move(medium);
  medium_hash_.clear();
  width_ = scene.width;
  height_ = scene.height;
  max_depth_ = settings.max_depth >= 0 ? settings.max_depth : scene.max_depth;
  if (settings.spp < 1 || width_ < 1 || height_ < 1 || settings.grid_res < 1 ||
      settings.grid_res > 1024) {
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "need spp >= 1, a non-empty image and a grid resolution in 1..1024");
  }
  if (!invert(scene.camera_from_world, &world_from_camera_) ||
      !invert(scene.boundary.render_from_object, &object_from_render_)) {
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "singular camera or boundary transform");
  }
  tan_half_ = std::tan(scene.fov * 0.5f * 3.14159265f / 180.0f);
  pnt_status st;
  if ((st = setup_grid()) != PNT_OK || (st = setup_workers()) != PNT_OK ||
      (st = setup_schedule()) != PNT_OK || (st = setup_film()) != PNT_OK)
    return st;
  set_exchange(exchange_);
  return PNT_OK;
}

// The majorant grid over the medium's box, per mode.
pnt_status Renderer::setup_grid() {
  const RenderSettings &settings = settings_;
  pnt_grid_desc gd;
  const uint32_t res = settings.mode == MajorantMode::Constant ? 1u : settings.grid_res;
  pnt_grid_desc_init_box(&gd, medium_->box_min(), medium_->box_max(), res);
  gd.initial_majorant = settings.mode == MajorantMode::Constant ? settings.constant : settings.initial;
  gd.delta_absolute = settings.delta;
  gd.delta_relative = settings.delta_relative;
  if (settings.mode == MajorantMode::Progressive) gd.max_majorant = settings.max_majorant;
  pnt_status st = pnt::Grid::Create(gd, &grid_);
  if (st != PNT_OK) return pnt_fail(st, "majorant grid: %s", pnt_last_error_message());
  // --nee residual-ratio learns its control with the majorants (chosen now,
  // before any recorder); fixed grids keep the tracker's default m/2.
  if (settings.mode == MajorantMode::Progressive && settings.nee == PNT_ESTIMATOR_RESIDUAL_RATIO &&
      (st = pnt_grid_enable_control(grid_.get())) != PNT_OK)
    return pnt_fail(st, "learned control: %s", pnt_last_error_message());
  if (settings.mode == MajorantMode::Progressive && settings.learning != PNT_LEARN_PAPER) {
    pnt_learn_desc ld;
    pnt_learn_desc_init(&ld);
    ld.flags = settings.learning;
    ld.tighten_evaluations = settings.tighten_evaluations;
    if ((st = pnt_grid_set_learning(grid_.get(), &ld)) != PNT_OK)
      return pnt_fail(st, "learning: %s", pnt_last_error_message());
  }
  if (settings.mode == MajorantMode::Progressive && settings.prior &&
      (st = set_prior(grid_.get(), gd)) != PNT_OK)
    return st;
  if (settings.mode == MajorantMode::Oracle) {
    std::vector<float> maxima;
    bool exact = true;
    if ((st = medium_->oracle(gd.resolution, &maxima, &exact)) != PNT_OK) return st;
    float top = 0;
    for (float v : maxima) top = std::max(top, v);
    for (float &v : maxima) v = std::max(v * (1.0f + 1e-5f), std::max(1e-6f, 1e-7f * top));
    if ((st = pnt_grid_set_majorants(grid_.get(), maxima.data(), maxima.size())) != PNT_OK)
      return pnt_fail(st, "oracle grid: %s", pnt_last_error_message());
    if (!exact)
      warnings_.push_back("oracle: this medium's maximum is unknown (procedural); the oracle "
                          "grid is a dense-sampling ESTIMATE, not a bound");
  }
  if (!settings.warm_start.empty()) {
    if ((st = grid_.LoadMajorants(settings.warm_start)) != PNT_OK)
      return pnt_fail(st, "warm start %s: %s", settings.warm_start.c_str(),
                      pnt_last_error_message());
  }
  tracker_mode_ = settings.mode == MajorantMode::Progressive ? PNT_MAJORANT_PROGRESSIVE
                                                            : PNT_MAJORANT_FIXED;
  return PNT_OK;
}

// --prior: the medium's per-cell maxima as the grid's prior; exact where the
// medium knows them (voxels, VDB, analytic), floors where they are estimates.
pnt_status Renderer::set_prior(pnt_grid *grid, const pnt_grid_desc &gd) const {
  std::vector<float> maxima;
  bool exact = true;
  pnt_status st = medium_->oracle(gd.resolution, &maxima, &exact);
  if (st != PNT_OK) return st;
  for (float &v : maxima) v *= 1.0f + 1e-5f;  // float rounding of the maxima
  std::vector<uint8_t> flags(maxima.size(), exact ? 1 : 0);
  st = pnt_grid_set_prior(grid, maxima.data(), flags.data(), maxima.size());
  if (st != PNT_OK) return pnt_fail(st, "prior: %s", pnt_last_error_message());
  return PNT_OK;
}

// One tracker + recorder per thread.
pnt_status Renderer::setup_workers() {
  const RenderSettings &settings = settings_;
  int n = settings.threads > 0 ? settings.threads
                               : int(std::max(1u, std::thread::hardware_concurrency()));
  workers_.clear();
  for (int t = 0; t < n; ++t) {
    std::unique_ptr<Worker> w(new Worker);
    pnt_status st = pnt::Recorder::Create(grid_.get(), &w->recorder);
    if (st != PNT_OK) return pnt_fail(st, "recorder: %s", pnt_last_error_message());
    pnt_tracker_init(&w->tracker, grid_.get(), &Medium::extinction_fn, medium_.get());
    w->tracker.mode = tracker_mode_;
    w->tracker.recorder = w->recorder.get();
    w->tracker.walk_on = settings.walk_on ? 1 : 0;
    if (tracker_mode_ == PNT_MAJORANT_PROGRESSIVE) {  // probes are PROGRESSIVE only
      w->tracker.probe_rate = settings.probe_rate;
      w->tracker.probe_decay = settings.probe_decay;
    }
    if ((st = pnt_tracker_validate(&w->tracker)) != PNT_OK)
      return pnt_fail(st, "tracker: %s", pnt_last_error_message());
    w->scalar.reset(new ScalarBatch(&w->tracker, settings.free_flight));
    if ((st = attach_simd(*w)) != PNT_OK) return st;
    workers_.push_back(std::move(w));
  }
  return PNT_OK;
}

// Discovery rounds, warm-up rule and pass weights (pnt_schedule.h).
pnt_status Renderer::setup_schedule() {
  const RenderSettings &settings = settings_;
  const bool progressive = tracker_mode_ == PNT_MAJORANT_PROGRESSIVE;
  if (!(settings.discovery_budget >= 0 && std::isfinite(settings.discovery_budget))) {
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "discovery budget must be finite and >= 0");
  }
  pnt_schedule_desc sd;
  pnt_schedule_desc_init(&sd);
  // A budget of 0 is no discovery (the core's 0 would mean unlimited).
  sd.discovery_rounds =
      progressive && settings.discovery && settings.discovery_budget > 0 ? sd.discovery_rounds : 0u;
  sd.discovery_budget = settings.discovery_budget * double(grid_.cell_count());
  if (path_discovery()) {  // a budget from the image, not from the cells
    if (!(settings.discovery_per_sample > 0 && std::isfinite(settings.discovery_per_sample))) {
      return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                      "discovery evaluations per sample must be finite and > 0");
    }
    // E per camera sample up to 4096 samples, then growing like the square
    // root: a larger image sees the same medium, so what discovery must
    // find grows more slowly than a pass (64x48: ~half a pass; 320x240:
    // ~a fifth of one).
    const double samples = double(width_) * double(height_) * double(std::max(1, settings.spp));
    const double s0 = 4096.0;
    sd.discovery_budget =
        settings.discovery_per_sample * (samples <= s0 ? samples : std::sqrt(s0 * samples));
  }
  sd.warmup = progressive && settings.warmup ? 1 : 0;
  const pnt_status st = pnt::Schedule::Create(sd, 0, &schedule_);
  if (st != PNT_OK) return pnt_fail(st, "schedule: %s", pnt_last_error_message());
  discovered_ = sd.discovery_rounds == 0;
  image_passes_ = discovery_evals_ = 0;
  weight_sum_ = 0;
  indicator_.clear();
  return PNT_OK;
}


// The tracker backend of a worker (render_simd.h); the scalar tracker stays
// set up either way.
pnt_status Renderer::attach_simd(Worker &w) {
  backend_ = "scalar";
  if (settings_.tracker == TrackerBackend::OpenCl) {
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "--tracker opencl: the OpenCL tracker has no free-flight kernel yet; use simd or scalar");
  }
  if (settings_.tracker != TrackerBackend::Simd) return PNT_OK;
  std::string why;
  w.simd = SimdPath::create(settings_, grid_.get(), *medium_, tracker_mode_, w.recorder.get(), &why);
  if (!w.simd) {
    if (workers_.empty()) warnings_.push_back("tracker: scalar, since " + why);
    return PNT_OK;
  }
  backend_ = simd_backend_name();
  return PNT_OK;
}

void Renderer::camera_ray(int x, int y, float jx, float jy, Vec3 *o, Vec3 *d) const {
  // pbrt's screen window: [-aspect, aspect] x [-1, 1] for landscape images,
  // so the fov spans the shorter axis.
  const float aspect = float(width_) / float(height_);
  const float sx0 = aspect > 1 ? -aspect : -1, sx1 = -sx0;
  const float sy0 = aspect > 1 ? -1 : -1 / aspect, sy1 = -sy0;
  float sx = sx0 + (float(x) + jx) / float(width_) * (sx1 - sx0);
  float sy = sy1 - (float(y) + jy) / float(height_) * (sy1 - sy0);
  *o = world_from_camera_.point(Vec3(0, 0, 0));
  *d = normalize(world_from_camera_.vector(Vec3(sx * tan_half_, sy * tan_half_, 1.0f)));
}

// The camera ray of pixel (x, y) with its jitter drawn from rng (pixel
// centres when jitter is off).
void Renderer::jittered_camera_ray(int x, int y, pnt_rng &rng, Vec3 *o, Vec3 *d) const {
  float jx = 0.5f, jy = 0.5f;
  if (settings_.jitter) {
    jx = pnt_rng_next_float(&rng);
    jy = pnt_rng_next_float(&rng);
  }
  camera_ray(x, y, jx, jy, o, d);
}

// Whether camera sample (pixel i, sample s) takes part in discovery: all of
// them when discovery_share_ is 1, else a fixed hashed subset of that share
// (the same in every round, so the rounds refine the same rays).
bool Renderer::discovery_sample(size_t i, int s) const {
  if (discovery_share_ >= 1.0) return true;
  const uint32_t h = pnt_rng_hash32(uint32_t(i) ^ pnt_rng_hash32(uint32_t(s) ^ 0x51ed270bu) ^
                                    uint32_t(settings_.seed));
  return double(h >> 8) * 0x1p-24 < discovery_share_;
}

// Discovery by points per ray (pnt_tracker_discover_points): on grids that
// infer unobserved cells coarse-to-fine, whose cost must not follow the
// cell count.
bool Renderer::path_discovery() const {
  return tracker_mode_ == PNT_MAJORANT_PROGRESSIVE &&
         (settings_.learning & PNT_LEARN_OBSERVE) && (settings_.learning & PNT_LEARN_COARSE_TO_FINE);
}

// Rays of one discovery path: the camera ray, and when the tracer scatters
// at all (max depth >= 1) a shadow ray per distant light and one bounce.
int Renderer::discovery_rays_per_path() const {
  if (!settings_.discovery_secondary || max_depth_ < 1) return 1;
  int lights = 0;
  for (const Light &l : scene_.lights) lights += l.type == LightType::Distant;
  return 2 + lights;
}

// Round 1's cost if every camera sample took part: one evaluation per
// majorant segment (per ray on path discovery, times its rays), counted by
// walking the segments (no density) of every 7th pixel's centre ray, scaled up.
double Renderer::discovery_round_cost() const {
  const Mat4 &mfr = medium_->medium_from_render();
  const bool per_ray = path_discovery();
  double segments = 0, rays = 0;
  const size_t px = size_t(width_) * size_t(height_);
  for (size_t i = 0; i < px; i += 7) {
    rays += 1;
    Vec3 o, d;
    camera_ray(int(i % size_t(width_)), int(i / size_t(width_)), 0.5f, 0.5f, &o, &d);
    float t0, t1;
    if (!intersect_boundary(scene_.boundary, object_from_render_, o, d, &t0, &t1)) continue;
    Vec3 om = mfr.point(o), dm = mfr.vector(d);
    const float fo[3] = {om.x, om.y, om.z}, fd[3] = {dm.x, dm.y, dm.z};
    pnt_segment_iterator it;
    pnt_segment seg;
    if (per_ray) {
      float c0, c1;
      if (pnt_grid_clip_ray(grid_.get(), fo, fd, t0, t1, &c0, &c1))
        segments += double(discovery_rays_per_path());
      continue;
    }
    if (pnt_segment_iterator_init(&it, grid_.get(), fo, fd, t0, t1) != PNT_OK) continue;
    while (pnt_segment_iterator_next(&it, &seg)) segments += 1;
  }
  return rays > 0 ? segments / rays * double(px) * double(settings_.spp) : 0.0;
}

// One discovery path (path discovery): `points` per ray along the camera
// ray; from the point pnt_tracker_discover_points picks by density (where
// the tracer's free flight tends to collide) the shadow ray of each distant
// light and one bounce sampled from the phase function, `points` each, so
// media the camera does not see but the light passes (a shadowing cloud
// outside the view) are found before pass 1.
void Renderer::discover_path(Worker &w, Vec3 o, Vec3 d, float t0, float t1, uint32_t points,
                             pnt_rng &rng) const {
  const Mat4 &mfr = medium_->medium_from_render();
  auto along = [&](Vec3 ro, Vec3 rd, float s0, float s1, float *pick) {
    Vec3 om = mfr.point(ro), dm = mfr.vector(rd);
    const float fo[3] = {om.x, om.y, om.z}, fd[3] = {dm.x, dm.y, dm.z};
    pnt_tracker_discover_points(&w.tracker, fo, fd, s0, s1, points, &rng, pick, nullptr);
  };
  const bool secondary = discovery_rays_per_path() > 1;
  float tp = INFINITY;
  along(o, d, t0, t1, secondary ? &tp : nullptr);
  if (!secondary || !(tp < INFINITY)) return;
  const Vec3 p = o + d * tp;
  for (const Light &l : scene_.lights) {
    float s0, s1;
    if (l.type == LightType::Distant &&
        intersect_boundary(scene_.boundary, object_from_render_, p, l.to_light, &s0, &s1))
      along(p, l.to_light, s0, s1, nullptr);
  }
  const float u1 = pnt_rng_next_float(&rng), u2 = pnt_rng_next_float(&rng);
  const Vec3 b = sample_hg(d, medium_->g(), u1, u2);
  float s0, s1;
  if (intersect_boundary(scene_.boundary, object_from_render_, p, b, &s0, &s1))
    along(p, b, s0, s1, nullptr);
}

// Discovery round: every camera ray of the pass (pixels x spp, with their
// own jitter streams (seed, pixel, round, 2^31 + sample), never a pass's;
// only discovery_sample()'s share of them) walked with `points` stratified
// probes per majorant segment.
void Renderer::discover_rows(Worker &w, std::atomic<int> &next_row, uint32_t points,
                             const std::atomic<bool> *cancel, std::atomic<bool> &cancelled) {
  const Mat4 &mfr = medium_->medium_from_render();
  const bool per_path = path_discovery();
  claim_rows(rows_, next_row, cancel, cancelled, [&](int y) {
    for (int x = 0; x < width_; ++x) {
      const size_t i = size_t(y) * size_t(width_) + size_t(x);
      for (int s = 0; s < settings_.spp; ++s) {
        if (!discovery_sample(i, s)) continue;
        pnt_rng rng;
        pnt_rng_init(&rng, settings_.seed, uint32_t(i), pnt_schedule_rounds(schedule_.get()), 0x80000000u | uint32_t(s));
        Vec3 o, d;
        jittered_camera_ray(x, y, rng, &o, &d);
        float t0, t1;
        if (!intersect_boundary(scene_.boundary, object_from_render_, o, d, &t0, &t1)) continue;
        if (per_path) {
          discover_path(w, o, d, t0, t1, points, rng);
          continue;
        }
        Vec3 om = mfr.point(o), dm = mfr.vector(d);
        const float fo[3] = {om.x, om.y, om.z}, fd[3] = {dm.x, dm.y, dm.z};
        if (pnt_tracker_discover(&w.tracker, fo, fd, t0, t1, points, &rng, nullptr) ==
            PNT_ERROR_TOO_LARGE)
          ++w.too_large;
      }
    }
  });
}




}  // namespace pntr
