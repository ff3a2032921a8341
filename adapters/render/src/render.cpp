// SPDX-License-Identifier: Apache-2.0
// render.cpp — passes, threads, the path tracer and checkpoints of pnt-render.
#include "render.h"
#include "checkpoint_io.h"
#include "fingerprint.h"
#include "render_dist.h"
#include "text_file.h"
#include "pnt_fail.h"

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <new>
#include <thread>

#include "render_simd.h"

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

// One worker thread's private state: its tracker (with the thread's pnt
// recorder) — never shared, so the hot path has no shared writes.
struct Renderer::Worker {
  pnt_tracker tracker;
  pnt::Recorder recorder;  // bound to grid_, which outlives the workers
  std::unique_ptr<SimdPath> simd;  // the fast path, when used (freed first)
  // tracker calls that returned TOO_LARGE (the work bound) in this pass
  uint64_t too_large = 0;
};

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

// The film's buffers, checked against the memory cap before allocating.
pnt_status Renderer::setup_film() {
  const size_t px = size_t(width_) * size_t(height_);
  const uint64_t film_bytes = uint64_t(px) * kFilmBytesPerPixel;
  if (film_bytes > settings_.max_film_bytes) {
    return pnt_fail(PNT_ERROR_TOO_LARGE,
                    "film %dx%d needs %" PRIu64 " MiB of buffers, above the cap of %" PRIu64
                    " MiB (--max-film-memory)",
                    width_, height_, film_bytes >> 20, uint64_t(settings_.max_film_bytes >> 20));
  }
  try {
    last_initial_.assign(px, 0.0f);
    sum_.assign(3 * px, 0.0);
    last_.assign(3 * px, 0.0f);
    evals_.assign(px, 0);
    exceeded_.assign(px, 0);
    last_evals_.assign(px, 0);
    last_exceeded_.assign(px, 0);
    pass_rgb_.assign(3 * px, 0.0f);  // sized here, so a pass never allocates them
    pass_evals_.assign(px, 0);
    pass_exceeded_.assign(px, 0);
    pass_initial_.assign(px, 0.0f);
  } catch (const std::bad_alloc &) {
    return pnt_fail(PNT_ERROR_OUT_OF_MEMORY, "film %dx%d: out of memory for its buffers (%" PRIu64
                    " MiB)", width_, height_, film_bytes >> 20);
  }
  passes_ = total_evals_ = total_exceeded_ = 0;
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

Rgb Renderer::environment(Vec3 d) const {
  Rgb sum(0.0f);
  for (const Light &l : scene_.lights) {
    if (l.type != LightType::Infinite) continue;
    if (!l.sky) { sum = sum + l.L; continue; }
    float c = dot(d, l.up);
    Rgb col;
    if (c >= 0) {
      float t = std::sqrt(c);
      col = l.horizon * (1 - t) + l.zenith * t;
    } else {
      float t = std::min(1.0f, std::sqrt(-c) * 3.0f);
      col = l.horizon * (1 - t) + l.ground * t;
    }
    sum = sum + col * l.L;
  }
  return sum;
}

float hg_phase(float cos_theta, float g) {
  float denom = 1 + g * g - 2 * g * cos_theta;
  return (1 - g * g) / (4.0f * 3.14159265f * denom * std::sqrt(std::max(denom, 1e-12f)));
}

// Samples a direction from Henyey-Greenstein around the propagation
// direction d (cos = dot(d, d_new)); phase / pdf = 1.
Vec3 sample_hg(Vec3 d, float g, float u1, float u2) {
  float cos_t;
  if (std::fabs(g) < 1e-3f) {
    cos_t = 1 - 2 * u1;
  } else {
    float s = (1 - g * g) / (1 - g + 2 * g * u1);
    cos_t = (1 + g * g - s * s) / (2 * g);
  }
  cos_t = std::min(1.0f, std::max(-1.0f, cos_t));
  float sin_t = std::sqrt(std::max(0.0f, 1 - cos_t * cos_t));
  float phi = 2 * 3.14159265f * u2;
  Vec3 a = std::fabs(d.x) > 0.9f ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
  Vec3 t1 = normalize(cross(a, d)), t2 = cross(d, t1);
  return normalize(t1 * (sin_t * std::cos(phi)) + t2 * (sin_t * std::sin(phi)) + d * cos_t);
}

Rgb Renderer::trace(Worker &w, Vec3 o, Vec3 d, pnt_rng &rng) const {
  const Mat4 &mfr = medium_->medium_from_render();
  Rgb beta(1.0f), L(0.0f);
  for (int depth = 0;;) {
    float t0, t1;
    if (!intersect_boundary(scene_.boundary, object_from_render_, o, d, &t0, &t1)) {
      L = L + beta * environment(d);
      break;
    }
    Vec3 om = mfr.point(o), dm = mfr.vector(d);
    const float fo[3] = {om.x, om.y, om.z}, fd[3] = {dm.x, dm.y, dm.z};
    pnt_collision c;
    if (pnt_sample_free_flight(&w.tracker, settings_.free_flight, fo, fd, t0, t1, &rng, &c) ==
        PNT_ERROR_TOO_LARGE)
      ++w.too_large;
    beta = beta * c.weight;
    if (!c.collided) {  // the boundary is convex: the ray leaves for good
      L = L + beta * environment(d);
      break;
    }
    beta = beta * medium_->albedo();
    if (depth++ >= max_depth_) break;
    Vec3 p = o + d * c.t;
    // Next-event estimation towards each distant light (a delta light, so
    // no MIS); the environment is reached by phase sampling only.
    for (const Light &l : scene_.lights) {
      if (l.type != LightType::Distant) continue;
      float s0, s1, T = 1.0f;
      if (intersect_boundary(scene_.boundary, object_from_render_, p, l.to_light, &s0, &s1)) {
        Vec3 pm = mfr.point(p), wm = mfr.vector(l.to_light);
        const float po[3] = {pm.x, pm.y, pm.z}, pd[3] = {wm.x, wm.y, wm.z};
        if (pnt_estimate_transmittance(&w.tracker, settings_.nee, po, pd, s0, s1, &rng, &T) ==
            PNT_ERROR_TOO_LARGE)
          ++w.too_large;
      }
      if (T != 0.0f)
        L = L + beta * l.L * (hg_phase(dot(d, l.to_light), medium_->g()) * T);
    }
    float u1 = pnt_rng_next_float(&rng), u2 = pnt_rng_next_float(&rng);
    d = sample_hg(d, medium_->g(), u1, u2);
    o = p;
    if (depth >= 3) {  // Russian roulette on the throughput
      float q = std::max(std::fabs(beta.r), std::max(std::fabs(beta.g), std::fabs(beta.b)));
      if (q < 1.0f) {
        if (pnt_rng_next_float(&rng) >= q) break;
        beta = beta * (1.0f / q);
      }
    }
  }
  return L;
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

// Hands rows out to the calling worker until none is left or the run is
// cancelled; row(y) renders one.
template <class Row>
static void claim_rows(const std::vector<int> &rows, std::atomic<int> &next_row,
                       const std::atomic<bool> *cancel, std::atomic<bool> &cancelled, Row row) {
  for (int k; (k = next_row.fetch_add(1)) < int(rows.size());) {
    if (cancel && cancel->load(std::memory_order_relaxed)) {
      cancelled = true;
      return;
    }
    row(rows[size_t(k)]);
  }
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

void Renderer::render_rows(Worker &w, std::atomic<int> &next_row, const std::atomic<bool> *cancel,
                           std::atomic<bool> &cancelled) {
  if (w.simd) {
    render_rows_simd(*w.simd, &w.tracker.counts, next_row, cancel, cancelled);
    return;
  }
  claim_rows(rows_, next_row, cancel, cancelled, [&](int y) {
    for (int x = 0; x < width_; ++x) {
      const size_t i = size_t(y) * size_t(width_) + size_t(x);
      const uint64_t e0 = w.tracker.counts.evaluations, x0 = w.tracker.counts.exceeded;
      const double p0 = w.tracker.counts.path_length, q0 = w.tracker.counts.initial_path_length;
      Rgb acc(0.0f);
      for (int s = 0; s < settings_.spp; ++s) {
        pnt_rng rng;
        pnt_rng_init(&rng, settings_.seed, uint32_t(i), uint32_t(passes_), uint32_t(s));
        Vec3 origin, d;
        jittered_camera_ray(x, y, rng, &origin, &d);
        Rgb L = trace(w, origin, d, rng);
        for (int c = 0; c < 3; ++c)
          if (!std::isfinite(L[c])) L[c] = 0.0f;  // never let one NaN poison the average
        acc = acc + L;
      }
      acc = acc * (1.0f / float(settings_.spp));
      for (int c = 0; c < 3; ++c) pass_rgb_[3 * i + size_t(c)] = acc[c];
      pass_evals_[i] = uint32_t(std::min<uint64_t>(w.tracker.counts.evaluations - e0, UINT32_MAX));
      pass_exceeded_[i] = uint32_t(std::min<uint64_t>(w.tracker.counts.exceeded - x0, UINT32_MAX));
      const double path = w.tracker.counts.path_length - p0;
      pass_initial_[i] = path > 0 ? float((w.tracker.counts.initial_path_length - q0) / path) : 0.0f;
    }
  });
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
    if (w->simd) {
      n += w->simd->too_large;
      w->simd->too_large = 0;
    }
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

void Renderer::image(std::vector<float> *rgb) const {
  rgb->resize(sum_.size());
  if (weight_sum_ <= 0) {  // only warm-up passes so far (or none): the last one
    for (size_t i = 0; i < sum_.size(); ++i) (*rgb)[i] = last_[i];
    return;
  }
  const double inv = 1.0 / weight_sum_;
  for (size_t i = 0; i < sum_.size(); ++i) (*rgb)[i] = float(sum_[i] * inv);
}

void Renderer::aov_initial_path_last(std::vector<float> *out) const { *out = last_initial_; }

void Renderer::aov_evaluations(std::vector<float> *out) const {
  out->resize(evals_.size());
  for (size_t i = 0; i < evals_.size(); ++i)
    (*out)[i] = passes_ ? float(double(evals_[i]) / double(passes_)) : 0.0f;
}

void Renderer::aov_clamp_rate_last(std::vector<float> *out) const {
  out->resize(last_evals_.size());
  for (size_t i = 0; i < last_evals_.size(); ++i)
    (*out)[i] = last_evals_[i] ? float(last_exceeded_[i]) / float(last_evals_[i]) : 0.0f;
}

void Renderer::aov_clamp_rate_all(std::vector<float> *out) const {
  out->resize(evals_.size());
  for (size_t i = 0; i < evals_.size(); ++i)
    (*out)[i] = evals_[i] ? float(double(exceeded_[i]) / double(evals_[i])) : 0.0f;
}

// ---- checkpoints ------------------------------------------------------------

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

pnt_status Renderer::save_checkpoint(const std::string &path) const {
  CheckpointData c;
  c.fingerprint = fingerprint();
  c.width = uint32_t(width_);
  c.height = uint32_t(height_);
  c.passes = passes_;
  c.total_evals = total_evals_;
  c.total_exceeded = total_exceeded_;
  c.total_probes = total_probes_;
  c.weight_sum = weight_sum_;
  c.image_passes = image_passes_;
  c.discovery_evals = discovery_evals_;
  c.discovered = discovered_;
  c.schedule = schedule_.Save();  // pnt_schedule_save's versioned bytes
  c.indicator = indicator_;
  c.sum = sum_;
  c.evals = evals_;
  c.exceeded = exceeded_;
  c.last_evals = last_evals_;
  c.last_exceeded = last_exceeded_;
  c.last = last_;
  c.last_initial = last_initial_;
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
  passes_ = c.passes;
  total_evals_ = c.total_evals;
  total_exceeded_ = c.total_exceeded;
  total_probes_ = c.total_probes;
  sum_.swap(c.sum);
  evals_.swap(c.evals);
  exceeded_.swap(c.exceeded);
  last_evals_.swap(c.last_evals);
  last_exceeded_.swap(c.last_exceeded);
  last_.swap(c.last);
  last_initial_.swap(c.last_initial);
  weight_sum_ = c.weight_sum;
  image_passes_ = c.image_passes;
  discovery_evals_ = c.discovery_evals;
  discovered_ = c.discovered;
  schedule_ = std::move(schedule);
  indicator_.swap(c.indicator);
  return PNT_OK;
}

}  // namespace pntr
