// SPDX-License-Identifier: Apache-2.0
// options.cpp — the option table of pnt-render (see options.h).
#include "options.h"
#include "pnt_fail.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <vector>

namespace pntr {
namespace {

bool parse_float(const char *s, float *v) {
  char *e = nullptr;
  double d = std::strtod(s, &e);
  if (!e || e == s || *e || !(std::fabs(d) <= 3.0e38)) return false;  // fits a float
  *v = float(d);
  return true;
}

// The one integer parser of every integer option: decimal digits only (no
// sign, no spaces, no "0x", no exponent), at most UINT64_MAX. strtoull alone
// skips leading spaces and negates, so " -1" was 2^64-1.
bool parse_u64(const char *s, uint64_t *v) {
  if (!s || !*s) return false;
  uint64_t u = 0;
  for (const char *c = s; *c; ++c) {
    if (*c < '0' || *c > '9') return false;
    const uint64_t digit = uint64_t(*c - '0');
    if (u > (UINT64_MAX - digit) / 10) return false;  // would overflow
    u = u * 10 + digit;
  }
  *v = u;
  return true;
}

// A float in [lo, hi] (NaN never is).
bool float_in(const char *s, float *v, float lo, float hi) {
  float f = 0;
  if (!parse_float(s, &f) || !(f >= lo && f <= hi)) return false;
  *v = f;
  return true;
}

// An integer in [lo, hi].
template <class T>
bool int_in(const char *s, T *v, uint64_t lo, uint64_t hi) {
  uint64_t u = 0;
  if (!parse_u64(s, &u) || u < lo || u > hi) return false;
  *v = T(u);
  return true;
}

bool parse_mode(const char *v, RenderSettings *rs) {
  std::string s = v;
  if (s == "progressive") rs->mode = MajorantMode::Progressive;
  else if (s == "oracle") rs->mode = MajorantMode::Oracle;
  else if (s == "fixed") rs->mode = MajorantMode::Fixed;
  else if (s.rfind("constant:", 0) == 0 && float_in(v + 9, &rs->constant, 1e-30f, 3e38f))
    rs->mode = MajorantMode::Constant;
  else return false;
  return true;
}

bool parse_free_flight(const char *v, RenderSettings *rs) {
  const int id = pnt_k_free_flight_parse(v); // the kernel header's list
  if (id < 0) return false;
  rs->free_flight = (pnt_free_flight_method)id;
  return true;
}

bool parse_tracker(const char *v, RenderSettings *rs) {
  std::string s = v;
  if (s == "simd") rs->tracker = TrackerBackend::Simd;
  else if (s == "scalar") rs->tracker = TrackerBackend::Scalar;
  else if (s == "opencl") rs->tracker = TrackerBackend::OpenCl;
  else return false;
  return true;
}

bool parse_nee(const char *v, RenderSettings *rs) {
  // The kernel header's list, inline (as parse_free_flight): the option
  // parser links nothing but the core (its fuzz target builds it alone).
  const int id = pnt_k_estimator_parse(v);
  if (id < 0) return false;
  rs->nee = (pnt_transmittance_estimator)id;
  return true;
}

// "a (default) | b | c" from one of the kernel header's name functions.
std::string choices(const char *(*name)(int), int count, int dflt) {
  std::string out;
  for (int i = 0; i < count; ++i) {
    if (i) out += " | ";
    out += name(i);
    if (i == dflt) out += " (default)";
  }
  return out;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// One option: its names, value name ("" for a flag), help (may name the
// default), and what it does with the value (flags get nullptr).
struct Option {
  const char *section;
  const char *names;  // "--width" or "-o, --output"
  const char *value;
  std::string help;
  std::function<bool(CliOptions &, const char *)> apply;
};

using O = CliOptions;

const CliOptions d;  // the defaults --help shows

// clang-format off
const std::vector<Option> kOptions = {
    {"scene (override or replace what the file says)", "--default", "", "the built-in scene (procedural cloud, sky, sun)",
     [](O &o, const char *) { o.use_default = true; return true; }},
    {"", "--volume", "FILE", "a .vdb/.nvdb fog volume in a box, auto-framed camera",
     [](O &o, const char *v) { o.volume = v; return true; }},
    {"", "--grid-name", "NAME", "float grid of --volume (default: " + d.grid_name + ", else first)",
     [](O &o, const char *v) { o.grid_name = v; return true; }},
    {"", "--density-scale", "S", "extinction per unit density of --volume (" + num(d.density_scale) + ")",
     [](O &o, const char *v) { return float_in(v, &o.density_scale, 0, 3e38f); }},
    {"", "--albedo", "A", "single-scattering albedo of --volume (" + num(d.albedo) + ")",
     [](O &o, const char *v) { return float_in(v, &o.albedo, 0, 1); }},
    {"", "--g", "G", "Henyey-Greenstein asymmetry of --volume (" + num(d.g) + ")",
     [](O &o, const char *v) { return float_in(v, &o.g, -0.9999f, 0.9999f); }},
    {"", "--width", "W", "image width",
     [](O &o, const char *v) { return int_in(v, &o.width, 1, kMaxImageSide); }},
    {"", "--height", "H", "image height",
     [](O &o, const char *v) { return int_in(v, &o.height, 1, kMaxImageSide); }},
    {"", "--max-depth", "N", "scattering events per path",
     [](O &o, const char *v) { return int_in(v, &o.max_depth, 0, 100000); }},
    {"majorants", "--mode", "M", "progressive (default) | oracle | constant:X | fixed",
     [](O &o, const char *v) { return parse_mode(v, &o.rs); }},
    {"", "--initial", "X", "progressive/fixed starting majorant (" + num(d.rs.initial) + ")",
     [](O &o, const char *v) { return float_in(v, &o.rs.initial, 1e-30f, 3e38f); }},
    {"", "--delta", "X", "progressive raise delta, absolute (" + num(d.rs.delta) + ")",
     [](O &o, const char *v) { return float_in(v, &o.rs.delta, 0, 3e38f); }},
    {"", "--delta-rel", "X", "progressive raise delta, relative (" + num(d.rs.delta_relative) + ")",
     [](O &o, const char *v) { return float_in(v, &o.rs.delta_relative, 0, 3e38f); }},
    {"", "--max-majorant", "X", "progressive: no majorant is raised above X; a density above it\n"
     "is an outlier, clamped to X (biased there) with a warning (" + num(d.rs.max_majorant) + ")",
     [](O &o, const char *v) { return float_in(v, &o.rs.max_majorant, 1e-30f, 3e38f); }},
    {"", "--grid-res", "N", "majorant grid cells per axis (" + num(d.rs.grid_res) + ")",
     [](O &o, const char *v) { return int_in(v, &o.rs.grid_res, 1, 1024); }},
    {"", "--learning", "L", "progressive: how unobserved cells learn: full (default:\n"
     "coarse-to-fine, re-inferred, + tightening) | coarse (no tightening) | observe\n"
     "(observations only) | paper (the paper's rule)",
     [](O &o, const char *v) {
       const std::string m = v;
       if (m == "full") o.rs.learning = PNT_LEARN_DEFAULT | PNT_LEARN_REINFER;
       else if (m == "coarse") o.rs.learning = PNT_LEARN_OBSERVE | PNT_LEARN_COARSE_TO_FINE;
       else if (m == "observe") o.rs.learning = PNT_LEARN_OBSERVE;
       else if (m == "paper") o.rs.learning = PNT_LEARN_PAPER;
       else return false;
       return true;
     }},
    {"", "--tighten-evals", "N", "progressive: evaluations before an inherited cell bound\n"
     "comes down to its own (" + num(double(d.rs.tighten_evaluations)) + ")",
     [](O &o, const char *v) {
       int n = 0;
       if (!int_in(v, &n, 1, 1 << 30)) return false;
       o.rs.tighten_evaluations = unsigned(n);
       return true;
     }},
    {"", "--prior", "", "progressive: the medium's per-cell maxima as a prior (exact for\n"
     "VDB, voxel and analytic media: those cells need no learning; floors\n"
     "for the procedural cloud's estimate)",
     [](O &o, const char *) { o.rs.prior = true; return true; }},
    {"", "--load-grid", "FILE", "warm start from a saved grid (.pntgrid)",
     [](O &o, const char *v) { o.load_grid = v; return true; }},
    {"", "--no-save-grid", "", "do not save the learned grid beside the image",
     [](O &o, const char *) { o.save_grid = false; return true; }},
    {"trackers", "--tracker", "T", "simd (default: batched through the SIMD tracker) | scalar |\n"
     "opencl (not wired to the path tracer yet)",
     [](O &o, const char *v) { return parse_tracker(v, &o.rs); }},
    {"", "--free-flight", "F", choices(pnt_k_free_flight_name, PNT_K_FF_COUNT, d.rs.free_flight),
     [](O &o, const char *v) { return parse_free_flight(v, &o.rs); }},
    {"", "--nee", "E", choices(pnt_k_estimator_name, PNT_K_EST_COUNT, d.rs.nee) +
     "\n(progressive: over the grid's learned control and floor; else control m/2)",
     [](O &o, const char *v) { return parse_nee(v, &o.rs); }},
    {"", "--no-walk-on", "", "stop ratio tracking once its weight is 0",
     [](O &o, const char *) { o.rs.walk_on = false; return true; }},
    {"", "--probe-rate", "C", "progressive: discovery probes at rate C (" + num(d.rs.probe_rate) + "; 0 = off,\n"
     "the paper's method); recorded-only evaluations: each pass's estimate is\n"
     "unchanged, later grids learn faster",
     [](O &o, const char *v) { return float_in(v, &o.rs.probe_rate, 0, 3e38f); }},
    {"", "--probe-decay", "A", "probe probability min(1, C/(1+pass)^A) (" + num(d.rs.probe_decay) + ")",
     [](O &o, const char *v) { return float_in(v, &o.rs.probe_decay, 0, 3e38f); }},
    {"", "--skip-first-pass", "", "leave pass 1 out of the average",
     [](O &o, const char *) { o.rs.skip_first_pass = true; return true; }},
    {"", "--no-discovery", "", "progressive: no discovery rounds before pass 1",
     [](O &o, const char *) { o.rs.discovery = false; return true; }},
    {"", "--discovery-budget", "B", "discovery evaluations per majorant cell (" + num(d.rs.discovery_budget) + "; 0 = none)",
     [](O &o, const char *v) { float f = 0; bool ok = float_in(v, &f, 0, 3e38f); o.rs.discovery_budget = f; return ok; }},
    {"", "--discovery-per-sample", "E", "coarse-to-fine learning: discovery evaluations per camera\nsample of a pass, all rounds (x sqrt(4096/samples) above 4096) (" + num(d.rs.discovery_per_sample) + ")",
     [](O &o, const char *v) { float f = 0; bool ok = float_in(v, &f, 1e-6f, 1e6f); o.rs.discovery_per_sample = f; return ok; }},
    {"", "--no-warmup", "", "progressive: every pass enters the image",
     [](O &o, const char *) { o.rs.warmup = false; return true; }},
    {"", "--paper", "", "the paper's method: --no-discovery --no-warmup\n--probe-rate 0 --learning paper",
     [](O &o, const char *) {
       o.rs.discovery = false; o.rs.warmup = false; o.rs.probe_rate = 0;
       o.rs.learning = PNT_LEARN_PAPER;
       return true;
     }},
    {"passes and budgets (the first reached stops; default: the scene's pixelsamples)", "--spp", "N",
     "samples per pixel per pass (" + num(d.rs.spp) + ")",
     [](O &o, const char *v) { return int_in(v, &o.rs.spp, 1, 65536); }},
    {"", "--passes", "N", "passes in the image (warm-up passes, at most N/8,\ncome on top)",
     [](O &o, const char *v) { return int_in(v, &o.passes, 1, UINT64_MAX); }},
    {"", "--time", "SECONDS", "time budget",
     [](O &o, const char *v) { float f = 0; bool ok = float_in(v, &f, 1e-30f, 3e38f); o.time_budget = f; return ok; }},
    {"", "--evals", "N", "density-evaluation budget (the paper's equal-cost unit)",
     [](O &o, const char *v) { return int_in(v, &o.evals_budget, 1, UINT64_MAX); }},
    {"", "--threads", "N", "worker threads (default: all cores)",
     [](O &o, const char *v) { return int_in(v, &o.rs.threads, 1, 1024); }},
    {"", "--seed", "N", "random seed (" + num(double(d.rs.seed)) + ")",
     [](O &o, const char *v) { return parse_u64(v, &o.rs.seed); }},
    {"", "--max-film-memory", "GIB", "refuse images whose buffers need more (" +
     num(double(d.rs.max_film_bytes) / double(1ull << 30)) + " GiB)",
     [](O &o, const char *v) { float f = 0; bool ok = float_in(v, &f, 1e-6f, 1e6f);
                               o.rs.max_film_bytes = uint64_t(double(f) * double(1ull << 30)); return ok; }},
    {"output", "-o, --output", "FILE.exr", "image (PNG preview beside it); default out/<film name>",
     [](O &o, const char *v) { o.output = v; return true; }},
    {"", "--aov", "", "add EXR channels aov.evaluations, aov.clamp_rate_last,\naov.clamp_rate_all, aov.initial_path_last",
     [](O &o, const char *) { o.aov = true; return true; }},
    {"", "--intermediate", "", "also write images after 1, 2, 4, 8, ... passes",
     [](O &o, const char *) { o.intermediate = true; return true; }},
    {"", "--exposure", "E", "PNG exposure in stops (" + num(d.exposure) + ")",
     [](O &o, const char *v) { return float_in(v, &o.exposure, -100, 100); }},
    {"", "--stats", "FILE", "write a JSON summary (times, evaluations, errors)",
     [](O &o, const char *v) { o.stats_file = v; return true; }},
    {"", "--reference", "FILE.exr", "report the RMSE of the image against a reference",
     [](O &o, const char *v) { o.reference = v; return true; }},
    {"", "--checkpoint-every", "K", "checkpoint every K passes (also on SIGINT/SIGTERM)",
     [](O &o, const char *v) { return int_in(v, &o.checkpoint_every, 1, UINT64_MAX); }},
    {"", "--checkpoint", "FILE", "checkpoint path (default: beside the image, .ckpt)",
     [](O &o, const char *v) { o.checkpoint = v; return true; }},
    {"", "--resume", "", "continue from the checkpoint (bit-exact)",
     [](O &o, const char *) { o.resume = true; return true; }},
    {"", "--quiet", "", "no progress bar",
     [](O &o, const char *) { o.quiet = true; return true; }},
    {"", "--strict", "", "scene warnings (skipped input) are errors",
     [](O &o, const char *) { o.strict = true; return true; }},
    {"", "--no-jitter", "", "sample pixel centres",
     [](O &o, const char *) { o.rs.jitter = false; return true; }},
    {"", "-h, --help", "", "this text",
     [](O &o, const char *) { o.help = true; return true; }},
};
// clang-format on

// True when arg is one of the option's comma-separated names.
bool has_name(const Option &opt, const std::string &arg) {
  std::string names = opt.names;
  for (size_t at = 0; at < names.size();) {
    size_t comma = names.find(", ", at);
    size_t end = comma == std::string::npos ? names.size() : comma;
    if (names.compare(at, end - at, arg) == 0) return true;
    at = comma == std::string::npos ? names.size() : comma + 2;
  }
  return false;
}

}  // namespace

pnt_status parse_command_line(int argc, char **argv, CliOptions *o) {
  const pnt_status bad = PNT_ERROR_INVALID_ARGUMENT;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.empty() || a[0] != '-') {
      if (!o->scene_file.empty()) return pnt_fail(bad, "more than one scene file");
      o->scene_file = a;
      continue;
    }
    const Option *opt = nullptr;
    for (const Option &c : kOptions)
      if (has_name(c, a)) opt = &c;
    if (!opt) return pnt_fail(bad, "unknown option '%s' (see --help)", a.c_str());
    const char *value = nullptr;
    if (*opt->value) {
      if (i + 1 >= argc) return pnt_fail(bad, "%s needs a value", a.c_str());
      value = argv[++i];
    }
    if (!opt->apply(*o, value)) return pnt_fail(bad, "bad value '%s' for %s", value, a.c_str());
  }
  return PNT_OK;
}

std::string usage_text() {
  std::string u =
      "usage: pnt-render [SCENE.pbrt] [options]\n"
      "Renders one heterogeneous medium with progressive null tracking (pnt).\n"
      "Without a scene file (or with --default) it renders the built-in scene.\n"
      "Exit status: 0 done, 1 error (scene, render, output or checkpoint),\n"
      "2 bad command line, 130 interrupted (checkpoint written).\n";
  for (const Option &opt : kOptions) {
    if (*opt.section) u += std::string("\n") + opt.section + ":\n";
    std::string head = std::string("  ") + opt.names + (*opt.value ? " " : "") + opt.value;
    if (head.size() < 26) head.resize(26, ' ');
    else head += "\n" + std::string(26, ' ');
    std::string help = opt.help;
    for (size_t nl = help.find('\n'); nl != std::string::npos; nl = help.find('\n', nl + 1))
      help.insert(nl + 1, std::string(26, ' '));
    u += head + help + "\n";
  }
  return u;
}

}  // namespace pntr
