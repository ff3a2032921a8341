// SPDX-License-Identifier: Apache-2.0
// main.cpp — pnt-render: the command line, the pass loop with its stop
// conditions, the progress bar, checkpoints/resume and the output files.
// `pnt-render --help` lists everything; docs/render.md has examples.
#include "image_io.h"
#include "options.h"
#include "progress.h"
#include "render.h"
#include "render_dist.h"
#include "scene.h"
#include "text_file.h"
#include "pnt_fail.h"

#include <pnt/pnt_vdb.h>

#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

using namespace pntr;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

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
pnt_status volume_scene(const std::string &file, const std::string &grid, float density_scale,
                        float albedo, float g, Scene *s) {
  pnt_vdb_volume *v = nullptr;
  const pnt_status st = pnt_vdb_load(file.c_str(), grid.c_str(), &v);
  if (st != PNT_OK) {
    const std::string first_error = pnt_last_error_message();
    // the default name "density" may be absent: fall back to the first grid
    if (grid != "density" || pnt_vdb_load(file.c_str(), "", &v) != PNT_OK)
      return pnt_fail(st, "%s", first_error.c_str());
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
  return PNT_OK;
}

double rmse(const std::vector<float> &a, const std::vector<float> &b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += double(a[i] - b[i]) * double(a[i] - b[i]);
  return a.empty() ? 0 : std::sqrt(s / double(a.size()));
}


// The scene the options ask for: --volume, a scene file, or the built-in one.
pnt_status load_scene(const CliOptions &o, Scene *scene) {
  if (!o.volume.empty())
    return volume_scene(o.volume, o.grid_name, o.density_scale, o.albedo, o.g, scene);
  if (!o.scene_file.empty() && !o.use_default) return parse_scene_file(o.scene_file, scene);
  *scene = default_scene();
  return PNT_OK;
}

// Writes the image (and AOVs) as <b>.exr and <b>.png; false if one failed.
// The files written are appended to *written (when given).
bool write_images(const Renderer &r, const CliOptions &o, const std::string &b,
                  std::vector<std::string> *written = nullptr) {
  std::vector<float> img, ev, cl, ca, ip;
  r.image(&img);
  std::vector<Channel> ch;
  if (o.aov) {
    r.aov_evaluations(&ev);
    r.aov_clamp_rate_last(&cl);
    r.aov_clamp_rate_all(&ca);
    r.aov_initial_path_last(&ip);
    ch = {{"aov.evaluations", &ev}, {"aov.clamp_rate_last", &cl}, {"aov.clamp_rate_all", &ca},
          {"aov.initial_path_last", &ip}};
  }
  bool ok = true;
  auto done = [&](pnt_status st, const std::string &path) {
    if (st == PNT_OK) {
      if (written) written->push_back(path);
      return;
    }
    std::fprintf(stderr, "pnt-render: %s\n", pnt_last_error_message());
    ok = false;
  };
  if (have_exr()) done(write_exr(b + ".exr", r.width(), r.height(), img, ch), b + ".exr");
  if (have_png()) done(write_png(b + ".png", r.width(), r.height(), img, o.exposure), b + ".png");
  return ok;
}

// Saves a checkpoint; a failure is reported and remembered in *failed (the
// run then exits 1: a checkpoint the user asked for is missing).
void checkpoint(Renderer &r, const std::string &path, bool *failed) {
  if (r.save_checkpoint(path) == PNT_OK) return;
  std::fprintf(stderr, "pnt-render: checkpoint: %s\n", pnt_last_error_message());
  *failed = true;
}

// The outlier guard rail (see RenderSettings::max_majorant): a warning when
// a cell's majorant reaches the cap, and when one pass multiplies the
// largest majorant by more than kOutlierFactor (from the second pass on).
class OutlierWatch {
 public:
  static constexpr float kOutlierFactor = 1000.0f;
  explicit OutlierWatch(const RenderSettings &rs) : rs_(rs) {}
  void after_pass(const pnt_grid *grid, uint64_t pass) {
    if (rs_.mode != MajorantMode::Progressive) return;
    pnt_grid_summary gs;
    pnt_grid_summarize(grid, &gs);
    // Only a cell RAISED to the cap says a density reached it (a grid that
    // starts there, --initial >= --max-majorant, says nothing).
    if (!capped_ && rs_.initial < rs_.max_majorant && gs.max_majorant >= rs_.max_majorant) {
      capped_ = true;
      std::fprintf(stderr,
                   "pnt-render: warning: pass %" PRIu64 ": a cell's majorant reached the cap "
                   "--max-majorant %g: a density at or above it was seen (an outlier?); "
                   "densities above the cap are clamped there (biased)\n",
                   pass, double(rs_.max_majorant));
    } else if (pass > 1 && last_max_ > 0 && gs.max_majorant > kOutlierFactor * last_max_) {
      std::fprintf(stderr,
                   "pnt-render: warning: pass %" PRIu64 " raised the largest majorant %g -> %g "
                   "(x%.0f): an outlier density? (--max-majorant caps it)\n",
                   pass, double(last_max_), double(gs.max_majorant),
                   double(gs.max_majorant / last_max_));
    }
    last_max_ = gs.max_majorant;
  }

 private:
  const RenderSettings &rs_;
  bool capped_ = false;
  float last_max_ = 0;
};

struct LoopResult {
  bool interrupted = false, failed = false, checkpoint_failed = false;
  double render_seconds = 0;
  PassReport last{};
};

// The pass loop: until the first budget is reached or a signal arrives.
LoopResult run_passes(Renderer &r, const CliOptions &o, uint64_t passes,
                      const std::string &base, const std::string &ckpt, Cluster &cl) {
  LoopResult res;
  Progress progress(!o.quiet, passes, o.time_budget, o.evals_budget);
  progress.start(r.image_passes(), r.total_evaluations());
  OutlierWatch watch(o.rs);
  const auto t_start = std::chrono::steady_clock::now();
  // Several processes stop together, at a pass boundary: rank 0's clock and
  // any rank's signal decide for all (a pass is never cancelled midway).
  const bool many = cl.size() > 1;
  while (true) {
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (passes && r.image_passes() >= passes) break;
    const bool time_up = o.time_budget > 0 && elapsed >= o.time_budget && cl.root();
    const unsigned flags = cl.agree((time_up ? 1u : 0u) | (many && g_stop ? 2u : 0u));
    if (flags & 2u) { res.interrupted = true; break; }
    if (flags & 1u || (!many && time_up)) break;
    if (o.evals_budget && r.total_evaluations() >= o.evals_budget) break;
    PassReport rep;
    const pnt_status st = r.render_pass(&rep, many ? nullptr : &g_stop);
    if (st == PNT_ERROR_CANCELLED) { res.interrupted = true; break; }
    if (st != PNT_OK) {
      std::fprintf(stderr, "pnt-render: %s\n", pnt_last_error_message());
      res.failed = true;
      break;
    }
    res.last = rep;
    res.render_seconds += rep.seconds;
    progress.update(r.image_passes(), r.total_evaluations(), rep);
    if (cl.root()) watch.after_pass(r.grid(), r.passes());  // one warning, not K
    uint64_t n = r.passes();
    const bool images = o.intermediate && (n & (n - 1)) == 0;
    const bool ckpt_now = o.checkpoint_every && n % o.checkpoint_every == 0;
    if ((images || ckpt_now) && r.gather_film() != PNT_OK) {
      std::fprintf(stderr, "pnt-render: %s\n", pnt_last_error_message());
      res.failed = true;
      break;
    }
    if (images && cl.root()) {
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, ".pass%05" PRIu64, n);
      write_images(r, o, base + suffix);
    }
    if (ckpt_now && cl.root()) checkpoint(r, ckpt, &res.checkpoint_failed);
    if (!many && g_stop) { res.interrupted = true; break; }
  }
  progress.finish();
  return res;
}

// The --reference image, read (and its size checked) before rendering.
pnt_status read_reference(const CliOptions &o, int width, int height, std::vector<float> *ref) {
  if (o.reference.empty()) return PNT_OK;
  int w = 0, h = 0;
  std::vector<std::vector<float>> none;
  const pnt_status st = read_exr(o.reference, &w, &h, ref, {}, &none);
  if (st != PNT_OK) return pnt_fail(st, "--reference: %s", pnt_last_error_message());
  if (w != width || h != height)
    return pnt_fail(PNT_ERROR_MISMATCH, "--reference: %s: %dx%d, the image is %dx%d",
                    o.reference.c_str(), w, h, width, height);
  return PNT_OK;
}

double reference_rmse(const Renderer &r, const std::vector<float> &ref) {
  if (ref.empty()) return -1;
  std::vector<float> img;
  r.image(&img);
  return rmse(img, ref);
}

// "a, b and c"
std::string join(const std::vector<std::string> &v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? (i + 1 == v.size() ? " and " : ", ") : "") + v[i];
  return s;
}

void print_summary(Renderer &r, const CliOptions &o, const LoopResult &res, double err_rmse,
                   const std::vector<std::string> &written) {
  pnt_grid_summary gs;
  pnt_grid_summarize(r.grid(), &gs);
  const double total = double(r.total_evaluations());
  std::printf("pnt-render: %s: tracker %s, %" PRIu64 " passes x %d spp, %dx%d, %d threads, %.2f s, "
              "%" PRIu64 " density evaluations (%.3g/s; %" PRIu64 " probes), exceeded %.4f%%, "
              "majorant integral %.4g%s\n",
              mode_name(o.rs.mode), r.tracker_backend().c_str(), r.passes(), o.rs.spp, r.width(), r.height(), r.thread_count(),
              res.render_seconds, r.total_evaluations(),
              res.render_seconds > 0 ? total / res.render_seconds : 0.0, r.total_probes(),
              total > 0 ? 100.0 * double(r.total_exceeded()) / total : 0.0, gs.majorant_integral,
              err_rmse >= 0 ? (", RMSE vs reference " + std::to_string(err_rmse)).c_str() : "");
  if (o.rs.mode == MajorantMode::Progressive)
    std::printf("pnt-render: discovery %u rounds, %" PRIu64 " evaluations; warm-up %" PRIu64
                " passes; %" PRIu64 " passes in the image; initial-majorant path %.2f%% in the "
                "last pass\n",
                r.discovery_rounds(), r.discovery_evaluations(), r.warmup_passes(), r.image_passes(),
                100.0 * res.last.initial_path_fraction);
  if (std::getenv("PNT_RENDER_BATCH_STATS")) {  // a measurement aid, not in the stats file
    uint64_t batches, rays, lanes;
    r.batch_fill(&batches, &rays, &lanes);
    std::printf("pnt-render: %" PRIu64 " free-flight batches, %.1f rays each on average (%" PRIu64
                " lanes)\n", batches, batches ? double(rays) / double(batches) : 0.0, lanes);
  }
  // only what was written (a failed write was reported; the exit is then 1)
  std::printf("pnt-render: wrote %s\n", written.empty() ? "nothing" : join(written).c_str());
}

// The JSON summary of --stats; false when it cannot be written.
bool write_stats(Renderer &r, const CliOptions &o, const LoopResult &res, double err_rmse) {
  pnt_grid_summary gs;
  pnt_grid_summarize(r.grid(), &gs);
  bool max_exact = false;
  float max_ext = r.medium().max_extinction(&max_exact);
  std::ostringstream js;
  js << "{\"mode\": \"" << mode_name(o.rs.mode) << "\", \"tracker\": \"" << r.tracker_backend()
     << "\", \"passes\": " << r.passes()
     << ", \"spp\": " << o.rs.spp << ", \"width\": " << r.width() << ", \"height\": " << r.height()
     << ", \"threads\": " << r.thread_count() << ", \"seconds\": " << res.render_seconds
     << ", \"evaluations\": " << r.total_evaluations() << ", \"exceeded\": " << r.total_exceeded()
     << ", \"probes\": " << r.total_probes() << ", \"probe_rate\": " << o.rs.probe_rate
     << ", \"last_pass_exceeded\": " << res.last.exceeded << ", \"last_pass_cells_raised\": "
     << res.last.cells_raised << ", \"majorant_integral\": " << gs.majorant_integral
     << ", \"max_majorant_cap\": " << o.rs.max_majorant << ", \"max_majorant\": " << gs.max_majorant
     << ", \"rmse\": " << err_rmse << ", \"max_extinction\": " << max_ext
     << ", \"max_extinction_exact\": " << (max_exact ? "true" : "false")
     << ", \"image_passes\": " << r.image_passes() << ", \"warmup_passes\": " << r.warmup_passes()
     << ", \"discovery_rounds\": " << r.discovery_rounds()
     << ", \"discovery_evaluations\": " << r.discovery_evaluations()
     << ", \"initial_path_fraction_last\": " << res.last.initial_path_fraction
     << ", \"initial_path_fraction\": [";
  const std::vector<double> &ind = r.indicator_history();
  for (size_t k = 0; k < ind.size(); ++k) js << (k ? ", " : "") << ind[k];
  js << "]}\n";
  if (write_file_atomic(o.stats_file, js.str()) == PNT_OK) return true;
  std::fprintf(stderr, "pnt-render: --stats: %s\n", pnt_last_error_message());
  return false;
}

// After the loop: images, grid, summary, stats. Returns the exit code.
int finish_run(Renderer &r, const CliOptions &o, const LoopResult &res, const std::string &base,
               const std::string &ckpt, const std::vector<float> &reference, Cluster &cl) {
  if (!res.failed && r.gather_film() != PNT_OK) {
    std::fprintf(stderr, "pnt-render: %s\n", pnt_last_error_message());
    return kExitError;
  }
  // Rank 0 writes every file; the others are done.
  if (!cl.root()) return res.failed ? kExitError : res.interrupted ? kExitInterrupted : kExitOk;
  bool ckpt_failed = res.checkpoint_failed;
  if (res.interrupted) {
    checkpoint(r, ckpt, &ckpt_failed);
    write_images(r, o, base);
    if (ckpt_failed) return kExitError;
    std::fprintf(stderr, "pnt-render: interrupted after %" PRIu64 " passes; checkpoint %s (continue with --resume)\n",
                 r.passes(), ckpt.c_str());
    return kExitInterrupted;
  }
  if (res.failed) return kExitError;
  if (o.checkpoint_every && r.passes() % o.checkpoint_every != 0) checkpoint(r, ckpt, &ckpt_failed);
  if (r.passes() == 0) {
    std::fprintf(stderr, "pnt-render: no pass rendered\n");
    return kExitError;
  }
  std::vector<std::string> written;
  bool ok = write_images(r, o, base, &written);
  std::string grid_path = base + ".pntgrid";
  if (o.save_grid) {
    if (pnt_grid_save(r.grid(), grid_path.c_str()) == PNT_OK) {
      written.push_back(grid_path);
    } else {
      std::fprintf(stderr, "pnt-render: %s: %s\n", grid_path.c_str(), pnt_last_error_message());
      ok = false;
    }
  }
  double err_rmse = reference_rmse(r, reference);
  print_summary(r, o, res, err_rmse, written);
  if (!o.stats_file.empty() && !write_stats(r, o, res, err_rmse)) ok = false;
  if (ckpt_failed) std::fprintf(stderr, "pnt-render: a checkpoint could not be written: exit 1\n");
  return ok && !ckpt_failed ? kExitOk : kExitError;
}

// The directory `path` would be written into exists (-o: or was just made)
// and is writable: checked before rendering, so a bad -o, --checkpoint or
// --stats fails at once instead of after the whole render.
pnt_status writable_dir_of(const std::string &what, const std::string &path, bool make) {
  if (make) make_parent_dirs(path);
  const std::string d = parent_dir(path);
  if (access(d.c_str(), W_OK | X_OK) == 0) return PNT_OK;
  return pnt_fail(PNT_ERROR_IO, "%s %s: cannot write into %s: %s", what.c_str(), path.c_str(),
                  d.c_str(), std::strerror(errno));
}

// -o names an image file: not a directory, nor a path ending in '/' (both
// wrote hidden ".exr"/".png"/".pntgrid" files into it), nor an empty name.
pnt_status check_output(const std::string &output) {
  const std::string base = strip_ext(output);
  struct stat st;
  if (output.back() == '/' || base.empty() || base.back() == '/' ||
      (stat(output.c_str(), &st) == 0 && S_ISDIR(st.st_mode))) {
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT,
                    "-o %s: names a directory, not an image file (e.g. -o %srender.exr)",
                    output.c_str(), (output.back() == '/' ? output : output + "/").c_str());
  }
  return PNT_OK;
}

// Scene, settings and the renderer, ready for the first pass; an error
// status (and message) on error.
pnt_status prepare(CliOptions &o, Renderer *r, std::vector<float> *reference) {
  Scene scene;
  pnt_status st;
  if ((st = load_scene(o, &scene)) != PNT_OK) return st;
  for (const std::string &w : scene.warnings) std::fprintf(stderr, "pnt-render: warning: %s\n", w.c_str());
  if (o.strict && !scene.warnings.empty())
    return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "--strict: %zu warning(s) are errors",
                    scene.warnings.size());
  if (o.width) scene.width = o.width;
  if (o.height) scene.height = o.height;
  o.rs.max_depth = o.max_depth;
  o.rs.warm_start = o.load_grid;
  if (!o.passes && !o.time_budget && !o.evals_budget) o.passes = uint64_t(scene.pixel_samples);
  if (o.output.empty())
    o.output = "out/" + (scene.film_filename.empty() ? std::string("render.exr") : scene.film_filename);
  if ((st = check_output(o.output)) != PNT_OK) return st;
  if (o.checkpoint.empty()) o.checkpoint = strip_ext(o.output) + ".ckpt";
  if ((st = writable_dir_of("-o", o.output, true)) != PNT_OK) return st;
  if (o.checkpoint_every && (st = writable_dir_of("--checkpoint", o.checkpoint, false)) != PNT_OK)
    return st;
  if (!o.stats_file.empty() && (st = writable_dir_of("--stats", o.stats_file, false)) != PNT_OK)
    return st;
  if ((st = read_reference(o, scene.width, scene.height, reference)) != PNT_OK) return st;
  if ((st = r->setup(scene, o.rs)) != PNT_OK) return st;
  for (const std::string &w : r->warnings()) std::fprintf(stderr, "pnt-render: warning: %s\n", w.c_str());
  if (o.resume) {
    if ((st = r->load_checkpoint(o.checkpoint)) != PNT_OK)
      return pnt_fail(st, "--resume: %s", pnt_last_error_message());
    if (!o.quiet)
      std::fprintf(stderr, "pnt-render: resumed %s at pass %" PRIu64 "\n", o.checkpoint.c_str(), r->passes());
  }
  if ((st = r->set_image_passes(o.passes)) != PNT_OK)
    return pnt_fail(st, "--resume: %s", pnt_last_error_message());
  return PNT_OK;
}

}  // namespace

int main(int argc, char **argv) {
  CliOptions o;
  if (parse_command_line(argc, argv, &o) != PNT_OK) {
    std::fprintf(stderr, "pnt-render: %s\n", pnt_last_error_message());
    return kExitUsage;
  }
  if (o.help) {
    std::fputs(usage_text().c_str(), stdout);
    return kExitOk;
  }
  Cluster cl;
  if (cl.start(&argc, &argv) != PNT_OK) {
    std::fprintf(stderr, "pnt-render: %s\n", pnt_last_error_message());
    return kExitError;
  }
  if (!cl.root()) o.quiet = true;  // one progress bar and one summary: rank 0's
  Renderer r;
  std::vector<float> reference;
  const bool prepared = prepare(o, &r, &reference) == PNT_OK;
  // read now: the collective below may run MPI calls that set messages
  const std::string prepare_error = prepared ? "" : pnt_last_error_message();
  // every rank starts, or none does (no rank left waiting in a pass)
  if (cl.agree(prepared ? 0u : 1u) != 0u) {
    if (!prepared) std::fprintf(stderr, "pnt-render: %s%s\n", cl.size() > 1 ? ("rank " + std::to_string(cl.rank()) + ": ").c_str() : "", prepare_error.c_str());
    else std::fprintf(stderr, "pnt-render: rank %d: stopping: another rank failed to start\n", cl.rank());
    return kExitError;
  }
  if (!cl.same(r.fingerprint())) {
    std::fprintf(stderr, "pnt-render: rank %d: the ranks were started with different scenes or "
                 "settings; give every rank the same command line\n", cl.rank());
    return kExitError;
  }
  r.set_exchange(cl.exchange());
  if (!have_exr()) std::fprintf(stderr, "pnt-render: note: no OpenEXR in this build, EXR output skipped\n");
  if (!have_png()) std::fprintf(stderr, "pnt-render: note: no libpng in this build, PNG output skipped\n");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const std::string base = strip_ext(o.output);
  LoopResult res = run_passes(r, o, o.passes, base, o.checkpoint, cl);
  return finish_run(r, o, res, base, o.checkpoint, reference, cl);
}
