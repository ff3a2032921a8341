// fuzz_pbrt_parser.cc — libFuzzer target: pnt-render's pbrt-v4 subset scene
// parser (adapters/render/src/scene_parser.cpp), Include/Import disabled.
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

extern "C" int pnt_render_parse_scene(const char *data, size_t size, char *err,
                                      size_t err_size);

#define PARSER_CHECK(cond, ...)                                                 \
  do {                                                                          \
    if (!(cond)) {                                                              \
      std::fprintf(stderr, "%s:%d: invariant failed: %s\n  ", __FILE__, __LINE__, \
                   #cond);                                                      \
      std::fprintf(stderr, __VA_ARGS__);                                        \
      std::fprintf(stderr, "\n");                                               \
      std::abort();                                                             \
    }                                                                           \
  } while (0)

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
  PARSER_CHECK(s.width >= 1 && s.width <= 16384 && s.height >= 1 && s.height <= 16384,
               "image %d x %d", s.width, s.height);
  PARSER_CHECK(s.fov > 0 && s.fov < 180, "fov %g", s.fov);
  PARSER_CHECK(s.pixel_samples >= 1 && s.max_depth >= 0, "spp %d depth %d",
               s.pixel_samples, s.max_depth);
  PARSER_CHECK(finite_mat(s.camera_from_world), "camera transform not finite");
  for (const pntr::Light &l : s.lights)
    PARSER_CHECK(finite_rgb(l.L) && finite3(l.to_light), "light not finite");
  for (const pntr::MediumDesc &m : s.media) {
    PARSER_CHECK(finite_rgb(m.sigma_a) && finite_rgb(m.sigma_s) && std::isfinite(m.scale) &&
                     std::isfinite(m.g) && std::isfinite(m.density) && finite3(m.p0) &&
                     finite3(m.p1),
                 "medium \"%s\" has a non-finite parameter", m.name.c_str());
    PARSER_CHECK(finite_mat(m.render_from_medium), "medium \"%s\" transform not finite",
                 m.name.c_str());
    if (m.type == pntr::MediumType::UniformGrid)
      PARSER_CHECK(m.grid.size() == size_t(m.nx) * size_t(m.ny) * size_t(m.nz),
                   "uniformgrid %d x %d x %d with %zu values", m.nx, m.ny, m.nz,
                   m.grid.size());
  }
  if (s.boundary.type != pntr::BoundaryType::None)
    PARSER_CHECK(finite_mat(s.boundary.render_from_object) && std::isfinite(s.boundary.radius) &&
                     finite3(s.boundary.lo) && finite3(s.boundary.hi),
                 "boundary not finite");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *text = reinterpret_cast<const char *>(data);
  pntr::Scene scene;
  std::string err;
  const bool ok = pntr::parse_scene_buffer(text, size, "fuzz.pbrt", ".", false, &scene, &err);
  if (!ok) {
    PARSER_CHECK(!err.empty(), "refused without a message");
  } else {
    check_scene(scene);
  }
  static const bool trace = std::getenv("PNT_FUZZ_TRACE") != nullptr;
  if (trace)
    std::fprintf(stderr, "parse: %s (%zu media, %zu lights, %zu warnings)\n",
                 ok ? "ok" : err.c_str(), scene.media.size(), scene.lights.size(),
                 scene.warnings.size());
  std::string why;
  const bool valid = ok && pntr::validate_scene(scene, &why);
  char msg[256];
  const int rc = pnt_render_parse_scene(text, size, msg, sizeof msg);
  PARSER_CHECK((rc == 0) == valid, "C entry point says %d, C++ parse+validate %d", rc,
               int(valid));
  if (rc != 0) PARSER_CHECK(msg[0] != '\0', "C entry point refused without a message");
  return 0;
}
