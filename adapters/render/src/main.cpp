// main.cpp — pnt-render: the command line, the pass loop with its stop
// conditions, the progress bar, checkpoints/resume and the output files.
// `pnt-render --help` lists everything; docs/render.md has examples.
#include "image_io.h"
#include "progress.h"
#include "render.h"
#include "scene.h"

#include <pnt/pnt_vdb.h>

#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

using namespace pntr;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

const char *kUsage =
    "usage: pnt-render [SCENE.pbrt] [options]\n"
    "Renders one heterogeneous medium with progressive null tracking (pnt).\n"
    "Without a scene file (or with --default) it renders the built-in scene.\n"
    "\n"
    "scene (override or replace what the file says):\n"
    "  --default               the built-in scene (procedural cloud, sky, sun)\n"
    "  --volume FILE           a .vdb/.nvdb fog volume in a box, auto-framed camera\n"
    "  --grid-name NAME        float grid of --volume (default: density, else first)\n"
    "  --density-scale S       extinction per unit density of --volume (default 20)\n"
    "  --albedo A  --g G       single-scattering albedo and HG asymmetry of --volume\n"
    "  --width W --height H    image size\n"
    "  --max-depth N           scattering events per path\n"
    "majorants:\n"
    "  --mode M                progressive (default) | oracle | constant:X | fixed\n"
    "  --initial X             progressive/fixed starting majorant (0.01)\n"
    "  --delta X               progressive raise delta, absolute (0.2)\n"
    "  --delta-rel X           progressive raise delta, relative (0)\n"
    "  --grid-res N            majorant grid cells per axis (16)\n"
    "  --load-grid FILE        warm start from a saved grid (.pntgrid)\n"
    "  --no-save-grid          do not save the learned grid beside the image\n"
    "trackers:\n"
    "  --tracker T             simd (default: batched through the SIMD tracker) |\n"
    "                          scalar | opencl (not wired to the path tracer yet)\n"
    "  --free-flight F         delta (default) | weighted-delta (scalar tracker)\n"
    "  --nee E                 ratio (default) | adaptive-ratio | track-length | residual-ratio\n"
    "  --no-walk-on            stop ratio tracking once its weight is 0\n"
    "  --probe-rate C          progressive: discovery probes at rate C (0.1; 0 = off,\n"
    "                          the paper's method); recorded-only evaluations: each\n"
    "                          pass's estimate is unchanged, later grids learn faster\n"
    "  --probe-decay A         probe probability min(1, C/(1+pass)^A) (1)\n"
    "  --skip-first-pass       leave pass 1 out of the average\n"
    "  --no-discovery          progressive: no discovery rounds before pass 1\n"
    "  --discovery-budget B    discovery evaluations per majorant cell (16)\n"
    "  --no-warmup             progressive: every pass enters the image\n"
    "  --paper                 the paper's method: --no-discovery --no-warmup\n"
    "                          --probe-rate 0\n"
    "passes and budgets (the first reached stops; default: the scene's pixelsamples):\n"
    "  --spp N                 samples per pixel per pass (1)\n"
    "  --passes N              passes in the image (warm-up passes, at most N/8,\n"
    "                          come on top)\n"
    "  --time SECONDS          time budget\n"
    "  --evals N               density-evaluation budget (the paper's equal-cost unit)\n"
    "  --threads N             worker threads (default: all cores)\n"
    "  --seed N                random seed (1)\n"
    "output:\n"
    "  -o, --output FILE.exr   image (PNG preview beside it); default out/<film name>\n"
    "  --aov                   add EXR channels aov.evaluations, aov.clamp_rate_last,\n"
    "                          aov.clamp_rate_all, aov.initial_path_last\n"
    "  --intermediate          also write images after 1, 2, 4, 8, ... passes\n"
    "  --exposure E            PNG exposure in stops (0)\n"
    "  --stats FILE            write a JSON summary (times, evaluations, errors)\n"
    "  --reference FILE.exr    report the RMSE of the image against a reference\n"
    "  --checkpoint-every K    checkpoint every K passes (also on SIGINT/SIGTERM)\n"
    "  --checkpoint FILE       checkpoint path (default: beside the image, .ckpt)\n"
    "  --resume                continue from the checkpoint (bit-exact)\n"
    "  --quiet                 no progress bar\n"
    "  --strict                scene warnings (skipped input) are errors\n"
    "  --no-jitter             sample pixel centres\n";

bool parse_float(const char *s, float *v) {
  char *e = nullptr;
  double d = std::strtod(s, &e);
  if (!e || *e || !(std::fabs(d) <= 3.0e38)) return false;  // fits a float
  *v = float(d);
  return true;
}
bool parse_u64(const char *s, uint64_t *v) {
  char *e = nullptr;
  if (!*s || *s == '-') return false;
  unsigned long long d = std::strtoull(s, &e, 10);
  if (!e || *e) return false;
  *v = d;
  return true;
}

std::string strip_ext(const std::string &p) {
  size_t slash = p.rfind('/'), dot = p.rfind('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) return p.substr(0, dot);
  return p;
}

void make_parent_dirs(const std::string &path) {
  for (size_t i = 1; i < path.size(); ++i)
    if (path[i] == '/') mkdir(path.substr(0, i).c_str(), 0755);
}

// The common case on the command line: a fog volume in its bounding box,
// a camera that frames it, a sky and a sun.
bool volume_scene(const std::string &file, const std::string &grid, float density_scale,
                  float albedo, float g, Scene *s, std::string *err) {
  pnt_vdb_volume *v = nullptr;
  char msg[512];
  if (pnt_vdb_load(file.c_str(), grid.c_str(), &v, msg, sizeof msg)) {
    // the default name "density" may be absent: fall back to the first grid
    if (grid == "density" && pnt_vdb_load(file.c_str(), "", &v, msg, sizeof msg) == 0) {
    } else {
      *err = msg;
      return false;
    }
  }
  float lo[3], hi[3];
  pnt_vdb_bounds(v, lo, hi);
  pnt_vdb_destroy(v);
  Scene d = default_scene();
  MediumDesc m;
  m.name = "volume";
  m.type = MediumType::Vdb;
  m.filename = file;
  m.gridname = grid;
  m.scale = density_scale;
  m.sigma_s = Rgb(albedo);
  m.sigma_a = Rgb(1.0f - albedo);
  m.g = g;
  m.where = "--volume: ";
  d.media = {m};
  d.boundary.type = BoundaryType::Box;
  d.boundary.lo = Vec3(lo[0], lo[1], lo[2]);
  d.boundary.hi = Vec3(hi[0], hi[1], hi[2]);
  d.boundary.render_from_object = Mat4();
  d.boundary.medium = "volume";
  Vec3 c((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
  float r = 0.5f * length(Vec3(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
  float dist = r / std::sin(0.5f * d.fov * 3.14159265f / 180.0f) * 1.02f;
  Vec3 eye = c + normalize(Vec3(0.25f, 0.3f, -1.0f)) * dist;
  look_at(eye, c, Vec3(0, 1, 0), &d.camera_from_world);
  d.film_filename = strip_ext(file.substr(file.rfind('/') == std::string::npos ? 0 : file.rfind('/') + 1)) + ".exr";
  *s = d;
  return true;
}

double rmse(const std::vector<float> &a, const std::vector<float> &b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += double(a[i] - b[i]) * double(a[i] - b[i]);
  return a.empty() ? 0 : std::sqrt(s / double(a.size()));
}

}  // namespace

int main(int argc, char **argv) {
  std::string scene_file, output, stats_file, reference, checkpoint, load_grid;
  std::string volume, grid_name = "density";
  float density_scale = 20.0f, albedo = 0.95f, g = 0.4f, exposure = 0.0f;
  int width = 0, height = 0, max_depth = -1;
  uint64_t passes = 0, evals_budget = 0, checkpoint_every = 0;
  double time_budget = 0;
  bool use_default = false, aov = false, intermediate = false, resume = false, quiet = false,
       strict = false, save_grid = true;
  RenderSettings rs;

  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto need = [&](const char *what) -> const char * {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "pnt-render: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++i];
    };
    auto bad = [&](const std::string &v) {
      std::fprintf(stderr, "pnt-render: bad value '%s' for %s\n", v.c_str(), a.c_str());
      std::exit(2);
    };
    uint64_t u = 0;
    float f = 0;
    if (a == "-h" || a == "--help") { std::fputs(kUsage, stdout); return 0; }
    else if (a == "--default") use_default = true;
    else if (a == "--volume") volume = need("--volume");
    else if (a == "--grid-name") grid_name = need("--grid-name");
    else if (a == "--density-scale") { const char *v = need(a.c_str()); if (!parse_float(v, &density_scale) || density_scale < 0) bad(v); }
    else if (a == "--albedo") { const char *v = need(a.c_str()); if (!parse_float(v, &albedo) || albedo < 0 || albedo > 1) bad(v); }
    else if (a == "--g") { const char *v = need(a.c_str()); if (!parse_float(v, &g) || !(g > -1 && g < 1)) bad(v); }
    else if (a == "--width") { const char *v = need(a.c_str()); if (!parse_u64(v, &u) || u < 1 || u > 16384) bad(v); width = int(u); }
    else if (a == "--height") { const char *v = need(a.c_str()); if (!parse_u64(v, &u) || u < 1 || u > 16384) bad(v); height = int(u); }
    else if (a == "--max-depth") { const char *v = need(a.c_str()); if (!parse_u64(v, &u) || u > 100000) bad(v); max_depth = int(u); }
    else if (a == "--mode") {
      std::string v = need("--mode");
      if (v == "progressive") rs.mode = MajorantMode::Progressive;
      else if (v == "oracle") rs.mode = MajorantMode::Oracle;
      else if (v == "fixed") rs.mode = MajorantMode::Fixed;
      else if (v.rfind("constant:", 0) == 0 && parse_float(v.c_str() + 9, &rs.constant) && rs.constant > 0)
        rs.mode = MajorantMode::Constant;
      else bad(v);
    }
    else if (a == "--initial") { const char *v = need(a.c_str()); if (!parse_float(v, &rs.initial) || !(rs.initial > 0)) bad(v); }
    else if (a == "--delta") { const char *v = need(a.c_str()); if (!parse_float(v, &rs.delta) || rs.delta < 0) bad(v); }
    else if (a == "--delta-rel") { const char *v = need(a.c_str()); if (!parse_float(v, &rs.delta_relative) || rs.delta_relative < 0) bad(v); }
    else if (a == "--grid-res") { const char *v = need(a.c_str()); if (!parse_u64(v, &u) || u < 1 || u > 1024) bad(v); rs.grid_res = uint32_t(u); }
    else if (a == "--load-grid") load_grid = need(a.c_str());
    else if (a == "--no-save-grid") save_grid = false;
    else if (a == "--tracker") {
      std::string v = need(a.c_str());
      if (v == "simd") rs.tracker = TrackerBackend::Simd;
      else if (v == "scalar") rs.tracker = TrackerBackend::Scalar;
      else if (v == "opencl") rs.tracker = TrackerBackend::OpenCl;
      else bad(v);
    }
    else if (a == "--free-flight") {
      std::string v = need(a.c_str());
      if (v == "delta") rs.free_flight = PNT_FREE_FLIGHT_DELTA;
      else if (v == "weighted-delta") rs.free_flight = PNT_FREE_FLIGHT_WEIGHTED_DELTA;
      else bad(v);
    }
    else if (a == "--nee") {
      std::string v = need(a.c_str());
      if (v == "ratio") rs.nee = PNT_ESTIMATOR_RATIO;
      else if (v == "adaptive-ratio") rs.nee = PNT_ESTIMATOR_ADAPTIVE_RATIO;
      else if (v == "track-length") rs.nee = PNT_ESTIMATOR_TRACK_LENGTH;
      else if (v == "residual-ratio") rs.nee = PNT_ESTIMATOR_RESIDUAL_RATIO;
      else bad(v);
    }
    else if (a == "--no-walk-on") rs.walk_on = false;
    else if (a == "--probe-rate") { const char *v = need(a.c_str()); if (!parse_float(v, &rs.probe_rate) || !(rs.probe_rate >= 0) || !std::isfinite(rs.probe_rate)) bad(v); }
    else if (a == "--probe-decay") { const char *v = need(a.c_str()); if (!parse_float(v, &rs.probe_decay) || !(rs.probe_decay >= 0) || !std::isfinite(rs.probe_decay)) bad(v); }
    else if (a == "--skip-first-pass") rs.skip_first_pass = true;
    else if (a == "--no-discovery") rs.discovery = false;
    else if (a == "--no-warmup") rs.warmup = false;
    else if (a == "--paper") { rs.discovery = false; rs.warmup = false; rs.probe_rate = 0; }
    else if (a == "--discovery-budget") { const char *v = need(a.c_str()); if (!parse_float(v, &f) || !(f >= 0) || !std::isfinite(f)) bad(v); rs.discovery_budget = f; }
    else if (a == "--spp") { const char *v = need(a.c_str()); if (!parse_u64(v, &u) || u < 1 || u > 65536) bad(v); rs.spp = int(u); }
    else if (a == "--passes") { const char *v = need(a.c_str()); if (!parse_u64(v, &passes) || passes < 1) bad(v); }
    else if (a == "--time") { const char *v = need(a.c_str()); if (!parse_float(v, &f) || !(f > 0)) bad(v); time_budget = f; }
    else if (a == "--evals") { const char *v = need(a.c_str()); if (!parse_u64(v, &evals_budget) || evals_budget < 1) bad(v); }
    else if (a == "--threads") { const char *v = need(a.c_str()); if (!parse_u64(v, &u) || u < 1 || u > 1024) bad(v); rs.threads = int(u); }
    else if (a == "--seed") { const char *v = need(a.c_str()); if (!parse_u64(v, &rs.seed)) bad(v); }
    else if (a == "-o" || a == "--output") output = need(a.c_str());
    else if (a == "--aov") aov = true;
    else if (a == "--intermediate") intermediate = true;
    else if (a == "--exposure") { const char *v = need(a.c_str()); if (!parse_float(v, &exposure)) bad(v); }
    else if (a == "--stats") stats_file = need(a.c_str());
    else if (a == "--reference") reference = need(a.c_str());
    else if (a == "--checkpoint-every") { const char *v = need(a.c_str()); if (!parse_u64(v, &checkpoint_every) || checkpoint_every < 1) bad(v); }
    else if (a == "--checkpoint") checkpoint = need(a.c_str());
    else if (a == "--resume") resume = true;
    else if (a == "--quiet") quiet = true;
    else if (a == "--strict") strict = true;
    else if (a == "--no-jitter") rs.jitter = false;
    else if (!a.empty() && a[0] == '-') { std::fprintf(stderr, "pnt-render: unknown option '%s' (see --help)\n", a.c_str()); return 2; }
    else if (scene_file.empty()) scene_file = a;
    else { std::fprintf(stderr, "pnt-render: more than one scene file\n"); return 2; }
  }

  // ---- the scene ----
  Scene scene;
  std::string err;
  if (!volume.empty()) {
    if (!volume_scene(volume, grid_name, density_scale, albedo, g, &scene, &err)) {
      std::fprintf(stderr, "pnt-render: %s\n", err.c_str());
      return 1;
    }
  } else if (!scene_file.empty() && !use_default) {
    if (!parse_scene_file(scene_file, &scene, &err)) {
      std::fprintf(stderr, "pnt-render: %s\n", err.c_str());
      return 1;
    }
  } else {
    scene = default_scene();
  }
  for (const std::string &w : scene.warnings) std::fprintf(stderr, "pnt-render: warning: %s\n", w.c_str());
  if (strict && !scene.warnings.empty()) {
    std::fprintf(stderr, "pnt-render: --strict: %zu warning(s) are errors\n", scene.warnings.size());
    return 1;
  }
  if (width) scene.width = width;
  if (height) scene.height = height;
  rs.max_depth = max_depth;
  rs.warm_start = load_grid;
  if (!passes && !time_budget && !evals_budget) passes = uint64_t(scene.pixel_samples);

  if (output.empty())
    output = "out/" + (scene.film_filename.empty() ? std::string("render.exr") : scene.film_filename);
  const std::string base = strip_ext(output);
  if (checkpoint.empty()) checkpoint = base + ".ckpt";
  make_parent_dirs(output);

  Renderer r;
  if (!r.setup(scene, rs, &err)) {
    std::fprintf(stderr, "pnt-render: %s\n", err.c_str());
    return 1;
  }
  for (const std::string &w : r.warnings()) std::fprintf(stderr, "pnt-render: warning: %s\n", w.c_str());
  if (resume) {
    if (!r.load_checkpoint(checkpoint, &err)) {
      std::fprintf(stderr, "pnt-render: --resume: %s\n", err.c_str());
      return 1;
    }
    if (!quiet)
      std::fprintf(stderr, "pnt-render: resumed %s at pass %" PRIu64 "\n", checkpoint.c_str(), r.passes());
  }
  if (!have_exr()) std::fprintf(stderr, "pnt-render: note: no OpenEXR in this build, EXR output skipped\n");
  if (!have_png()) std::fprintf(stderr, "pnt-render: note: no libpng in this build, PNG output skipped\n");

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  auto write_images = [&](const std::string &b) {
    std::vector<float> img, ev, cl, ca, ip;
    r.image(&img);
    std::vector<Channel> ch;
    if (aov) {
      r.aov_evaluations(&ev);
      r.aov_clamp_rate_last(&cl);
      r.aov_clamp_rate_all(&ca);
      r.aov_initial_path_last(&ip);
      ch = {{"aov.evaluations", &ev}, {"aov.clamp_rate_last", &cl}, {"aov.clamp_rate_all", &ca},
            {"aov.initial_path_last", &ip}};
    }
    std::string e;
    bool ok = true;
    if (have_exr() && !write_exr(b + ".exr", r.width(), r.height(), img, ch, &e)) {
      std::fprintf(stderr, "pnt-render: %s\n", e.c_str());
      ok = false;
    }
    if (have_png() && !write_png(b + ".png", r.width(), r.height(), img, exposure, &e)) {
      std::fprintf(stderr, "pnt-render: %s\n", e.c_str());
      ok = false;
    }
    return ok;
  };

  r.set_image_passes(passes);
  Progress progress(!quiet, passes, time_budget, evals_budget);
  progress.start(r.image_passes(), r.total_evaluations());
  const auto t_start = std::chrono::steady_clock::now();
  double render_seconds = 0;
  bool interrupted = false;
  PassReport last{};
  while (true) {
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (passes && r.image_passes() >= passes) break;
    if (time_budget > 0 && elapsed >= time_budget) break;
    if (evals_budget && r.total_evaluations() >= evals_budget) break;
    PassReport rep;
    if (!r.render_pass(&rep, &g_stop, &err)) {
      if (err == "cancelled") { interrupted = true; break; }
      std::fprintf(stderr, "pnt-render: %s\n", err.c_str());
      return 1;
    }
    last = rep;
    render_seconds += rep.seconds;
    progress.update(r.image_passes(), r.total_evaluations(), rep);
    uint64_t n = r.passes();
    if (intermediate && (n & (n - 1)) == 0) {
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, ".pass%05" PRIu64, n);
      write_images(base + suffix);
    }
    if (checkpoint_every && n % checkpoint_every == 0 && !r.save_checkpoint(checkpoint, &err))
      std::fprintf(stderr, "pnt-render: %s\n", err.c_str());
    if (g_stop) { interrupted = true; break; }
  }
  progress.finish();
  if (interrupted) {
    if (!r.save_checkpoint(checkpoint, &err)) {
      std::fprintf(stderr, "pnt-render: %s\n", err.c_str());
      return 1;
    }
    write_images(base);
    std::fprintf(stderr, "pnt-render: interrupted after %" PRIu64 " passes; checkpoint %s (continue with --resume)\n",
                 r.passes(), checkpoint.c_str());
    return 130;
  }
  if (checkpoint_every && r.passes() % checkpoint_every != 0 && !r.save_checkpoint(checkpoint, &err))
    std::fprintf(stderr, "pnt-render: %s\n", err.c_str());
  if (r.passes() == 0) {
    std::fprintf(stderr, "pnt-render: no pass rendered\n");
    return 1;
  }
  bool ok = write_images(base);
  std::string grid_path = base + ".pntgrid";
  if (save_grid && pnt_grid_save(r.grid(), grid_path.c_str()) != PNT_OK) {
    std::fprintf(stderr, "pnt-render: %s: %s\n", grid_path.c_str(), pnt_last_error_message());
    ok = false;
  }
  double err_rmse = -1;
  if (!reference.empty()) {
    int w = 0, h = 0;
    std::vector<float> ref, img;
    std::vector<std::vector<float>> none;
    if (!read_exr(reference, &w, &h, &ref, {}, &none, &err) || w != r.width() || h != r.height()) {
      std::fprintf(stderr, "pnt-render: --reference: %s\n", err.empty() ? "size mismatch" : err.c_str());
    } else {
      r.image(&img);
      err_rmse = rmse(img, ref);
    }
  }
  pnt_grid_summary gs;
  pnt_grid_summarize(r.grid(), &gs);
  const double total = double(r.total_evaluations());
  std::printf("pnt-render: %s: tracker %s, %" PRIu64 " passes x %d spp, %dx%d, %d threads, %.2f s, "
              "%" PRIu64 " density evaluations (%.3g/s; %" PRIu64 " probes), exceeded %.4f%%, "
              "majorant integral %.4g%s\n",
              mode_name(rs.mode), r.tracker_backend().c_str(), r.passes(), rs.spp, r.width(), r.height(), r.thread_count(),
              render_seconds, r.total_evaluations(), render_seconds > 0 ? total / render_seconds : 0.0,
              r.total_probes(), total > 0 ? 100.0 * double(r.total_exceeded()) / total : 0.0, gs.majorant_integral,
              err_rmse >= 0 ? (", RMSE vs reference " + std::to_string(err_rmse)).c_str() : "");
  if (rs.mode == MajorantMode::Progressive)
    std::printf("pnt-render: discovery %u rounds, %" PRIu64 " evaluations; warm-up %" PRIu64
                " passes; %" PRIu64 " passes in the image; initial-majorant path %.2f%% in the "
                "last pass\n",
                r.discovery_rounds(), r.discovery_evaluations(), r.warmup_passes(), r.image_passes(),
                100.0 * last.initial_path_fraction);
  std::printf("pnt-render: wrote %s.exr, %s.png%s\n", base.c_str(), base.c_str(),
              save_grid ? (" and " + grid_path).c_str() : "");
  if (!stats_file.empty()) {
    bool max_exact = false;
    float max_ext = r.medium().max_extinction(&max_exact);
    std::ofstream js(stats_file);
    js << "{\"mode\": \"" << mode_name(rs.mode) << "\", \"tracker\": \"" << r.tracker_backend()
       << "\", \"passes\": " << r.passes()
       << ", \"spp\": " << rs.spp << ", \"width\": " << r.width() << ", \"height\": " << r.height()
       << ", \"threads\": " << r.thread_count() << ", \"seconds\": " << render_seconds
       << ", \"evaluations\": " << r.total_evaluations() << ", \"exceeded\": " << r.total_exceeded()
       << ", \"probes\": " << r.total_probes() << ", \"probe_rate\": " << rs.probe_rate
       << ", \"last_pass_exceeded\": " << last.exceeded << ", \"last_pass_cells_raised\": "
       << last.cells_raised << ", \"majorant_integral\": " << gs.majorant_integral
       << ", \"rmse\": " << err_rmse << ", \"max_extinction\": " << max_ext
       << ", \"max_extinction_exact\": " << (max_exact ? "true" : "false")
       << ", \"image_passes\": " << r.image_passes() << ", \"warmup_passes\": " << r.warmup_passes()
       << ", \"discovery_rounds\": " << r.discovery_rounds()
       << ", \"discovery_evaluations\": " << r.discovery_evaluations()
       << ", \"initial_path_fraction_last\": " << last.initial_path_fraction
       << ", \"initial_path_fraction\": [";
    const std::vector<double> &ind = r.indicator_history();
    for (size_t k = 0; k < ind.size(); ++k) js << (k ? ", " : "") << ind[k];
    js << "]}\n";
  }
  return ok ? 0 : 1;
}
