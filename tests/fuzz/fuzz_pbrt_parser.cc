// SPDX-License-Identifier: Apache-2.0
// fuzz_pbrt_parser.cc — libFuzzer target: pnt-render's pbrt-v4 subset scene
// parser (adapters/render/src/scene_parser.cpp). Each input is parsed twice:
// with Include/Import disabled, and with Include confined to a scratch
// directory this target creates once (removed at exit) holding what a
// hostile scene would name: a good include, an empty file, a directory, a
// FIFO, a link to /dev/zero, a self-include (cycle), a file over the size
// limit, a ".." escape and a spectrum file (names in kScratch below).
// Invariants besides "no crash, no sanitizer report, no leak, no hang":
//   - a refused scene comes with a non-empty "name:line: ..." message;
//   - an accepted scene holds only what the renderer can use: image size in
//     [1, 16384], fov in (0, 180), pixel samples >= 1, finite numbers in
//     every medium, light and transform, uniformgrid data of nx*ny*nz
//     values;
//   - the C entry point pnt_render_parse_scene agrees with the C++ one
//     (plus validate_scene).
#include "scene.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

extern "C" int pnt_render_parse_scene(const char *data, size_t size, char *err,
                                      size_t err_size);
extern "C" int pnt_render_parse_scene_in_dir(const char *data, size_t size, const char *dir,
                                             char *err, size_t err_size);

#include "fuzz_input.h"  // FUZZ_CHECK: an invariant failure aborts

namespace {

bool finite3(const pntr::Vec3 &v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool finite_rgb(const pntr::Rgb &c) {
  return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b);
}
bool finite_mat(const pntr::Mat4 &m) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (!std::isfinite(m.m[i][j])) return false;
  return true;
}

void check_scene(const pntr::Scene &s) {
  FUZZ_CHECK(s.width >= 1 && s.width <= 16384 && s.height >= 1 && s.height <= 16384,
               "image %d x %d", s.width, s.height);
  FUZZ_CHECK(s.fov > 0 && s.fov < 180, "fov %g", s.fov);
  FUZZ_CHECK(s.pixel_samples >= 1 && s.max_depth >= 0, "spp %d depth %d",
               s.pixel_samples, s.max_depth);
  FUZZ_CHECK(finite_mat(s.camera_from_world), "camera transform not finite");
  for (const pntr::Light &l : s.lights)
    FUZZ_CHECK(finite_rgb(l.L) && finite3(l.to_light), "light not finite");
  for (const pntr::MediumDesc &m : s.media) {
    FUZZ_CHECK(finite_rgb(m.sigma_a) && finite_rgb(m.sigma_s) && std::isfinite(m.scale) &&
                     std::isfinite(m.g) && std::isfinite(m.density) && finite3(m.p0) &&
                     finite3(m.p1),
                 "medium \"%s\" has a non-finite parameter", m.name.c_str());
    FUZZ_CHECK(finite_mat(m.render_from_medium), "medium \"%s\" transform not finite",
                 m.name.c_str());
    if (m.type == pntr::MediumType::UniformGrid)
      FUZZ_CHECK(m.grid.size() == size_t(m.nx) * size_t(m.ny) * size_t(m.nz),
                   "uniformgrid %d x %d x %d with %zu values", m.nx, m.ny, m.nz,
                   m.grid.size());
  }
  if (s.boundary.type != pntr::BoundaryType::None)
    FUZZ_CHECK(finite_mat(s.boundary.render_from_object) && std::isfinite(s.boundary.radius) &&
                     finite3(s.boundary.lo) && finite3(s.boundary.hi),
                 "boundary not finite");
}

// The scratch directory's regular files (name, content); the rest is made
// in make_scratch. The seeds in corpus/pbrt_parser name these.
const char *const kScratch[][2] = {
    {"inc.pbrt", "MakeNamedMedium \"m\" \"string type\" \"homogeneous\"\n"},
    {"empty.pbrt", ""},
    {"self.pbrt", "Include \"self.pbrt\"\n"},
    {"dir/inner.pbrt", "Include \"../inc.pbrt\"\n"},
    {"spd.txt", "400 1\n500 0.5\n700 0.25\n"},
};

std::string g_scratch;

void remove_scratch() {
  if (g_scratch.empty()) return;
  for (const auto &f : kScratch) unlink((g_scratch + "/" + f[0]).c_str());
  for (const char *n : {"fifo", "zero", "big.pbrt"}) unlink((g_scratch + "/" + n).c_str());
  rmdir((g_scratch + "/dir").c_str());
  rmdir(g_scratch.c_str());
}

const char *make_scratch() {
  const char *tmp = std::getenv("TMPDIR");
  std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/pnt-fuzz-include.XXXXXX";
  if (!mkdtemp(&templ[0])) return nullptr;
  g_scratch = templ;
  mkdir((g_scratch + "/dir").c_str(), 0755);
  for (const auto &f : kScratch) {
    FILE *out = std::fopen((g_scratch + "/" + f[0]).c_str(), "wb");
    if (out) std::fputs(f[1], out), std::fclose(out);
  }
  mkfifo((g_scratch + "/fifo").c_str(), 0644);
  if (symlink("/dev/zero", (g_scratch + "/zero").c_str()) != 0) {}
  FILE *big = std::fopen((g_scratch + "/big.pbrt").c_str(), "wb");
  if (big) {
    for (int i = 0; i < (1 << 20) / 16 + 16; ++i) std::fputs("# big file .... \n", big);
    std::fclose(big);
  }
  std::atexit(remove_scratch);
  return g_scratch.c_str();
}

// The second parse: Include confined to the scratch directory.
void parse_with_includes(const char *text, size_t size) {
  static const char *dir = make_scratch();
  if (!dir) return;
  pntr::ParseOptions o;
  o.confine_includes = true;
  o.max_file_bytes = 1u << 20;
  o.max_total_bytes = 4u << 20;
  pntr::Scene scene;
  const bool ok = pntr::parse_scene_buffer(text, size, "fuzz.pbrt", dir, o, &scene) == PNT_OK;
  const std::string err = ok ? "" : pnt_last_error_message();
  if (!ok) FUZZ_CHECK(!err.empty(), "refused (with includes) without a message");
  static const bool trace = std::getenv("PNT_FUZZ_TRACE") != nullptr;
  if (trace) std::fprintf(stderr, "  with includes: %s\n", ok ? "ok" : err.c_str());
  else check_scene(scene);
  const bool valid = ok && pntr::validate_scene(scene) == PNT_OK;
  char msg[256];
  const int rc = pnt_render_parse_scene_in_dir(text, size, dir, msg, sizeof msg);
  FUZZ_CHECK((rc == 0) == valid, "in-dir C entry point says %d, C++ %d", rc, int(valid));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *text = reinterpret_cast<const char *>(data);
  pntr::Scene scene;
  const bool ok = pntr::parse_scene_buffer(text, size, "fuzz.pbrt", ".", false, &scene) == PNT_OK;
  const std::string err = ok ? "" : pnt_last_error_message();
  if (!ok) {
    FUZZ_CHECK(!err.empty(), "refused without a message");
  } else {
    check_scene(scene);
  }
  static const bool trace = std::getenv("PNT_FUZZ_TRACE") != nullptr;
  if (trace)
    std::fprintf(stderr, "parse: %s (%zu media, %zu lights, %zu warnings)\n",
                 ok ? "ok" : err.c_str(), scene.media.size(), scene.lights.size(),
                 scene.warnings.size());
  const bool valid = ok && pntr::validate_scene(scene) == PNT_OK;
  char msg[256];
  const int rc = pnt_render_parse_scene(text, size, msg, sizeof msg);
  FUZZ_CHECK((rc == 0) == valid, "C entry point says %d, C++ parse+validate %d", rc,
               int(valid));
  if (rc != 0) FUZZ_CHECK(msg[0] != '\0', "C entry point refused without a message");
  parse_with_includes(text, size);
  return 0;
}
