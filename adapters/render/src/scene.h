/* SPDX-License-Identifier: Apache-2.0 */
// scene.h — what pnt-render renders: one camera, lights, named media and the
// one shape that bounds the medium. Filled by the pbrt-v4 subset parser
// (scene_parser.cpp), by command-line flags, or by default_scene().
#ifndef PNT_RENDER_SCENE_H
#define PNT_RENDER_SCENE_H

#include "math.h"

#include <pnt/pnt_common.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pntr {

enum class MediumType {
  Cloud,        // pbrt-v4's procedural "cloud" (density unknown maximum)
  Vdb,          // "nanovdb" (a .nvdb file, or a .vdb file via OpenVDB)
  UniformGrid,  // "uniformgrid": nx*ny*nz densities, trilinear
  Homogeneous   // "homogeneous": constant density (tests, sanity)
};

struct MediumDesc {
  std::string name;
  MediumType type = MediumType::Cloud;
  Rgb sigma_a{1, 1, 1}, sigma_s{1, 1, 1};
  float scale = 1.0f;  // multiplies sigma_a and sigma_s
  float g = 0.0f;      // Henyey-Greenstein asymmetry
  // cloud (and the box of uniformgrid)
  float density = 1.0f, wispiness = 1.0f, frequency = 5.0f;
  Vec3 p0{0, 0, 0}, p1{1, 1, 1};
  // nanovdb / vdb
  std::string filename, gridname = "density";
  // uniformgrid
  int nx = 1, ny = 1, nz = 1;
  std::vector<float> grid;
  Mat4 render_from_medium;  // the transform when the medium was defined
  std::string where;        // "file:line" of its definition
};

enum class BoundaryType { None, Sphere, Box };

struct Boundary {
  BoundaryType type = BoundaryType::None;
  float radius = 1.0f;          // sphere, centred at the object origin
  Vec3 lo{-1, -1, -1}, hi{1, 1, 1};  // box (object space)
  Mat4 render_from_object;
  std::string medium;           // name of the medium inside
  std::string where;
};

enum class LightType { Distant, Infinite };

struct Light {
  LightType type = LightType::Infinite;
  Rgb L{1, 1, 1};          // radiance (infinite) or radiance scale (distant)
  Vec3 to_light{0, 0, 1};  // distant: unit direction towards the light
  // infinite only: a sky gradient instead of a constant (command line or
  // the built-in scene; pbrt-v4 has no such light).
  bool sky = false;
  Rgb zenith{0.25f, 0.45f, 0.95f}, horizon{0.9f, 0.95f, 1.0f}, ground{0.3f, 0.28f, 0.25f};
  Vec3 up{0, 1, 0};
};

struct Scene {
  Mat4 camera_from_world;  // pbrt camera space: x right, y up, z forward
  float fov = 90.0f;       // degrees, along the shorter image axis (pbrt)
  int width = 1280, height = 720;
  std::string film_filename;  // from Film "string filename" (may be empty)
  int max_depth = 5;          // Integrator "integer maxdepth"
  int pixel_samples = 16;     // Sampler "integer pixelsamples" -> passes
  std::vector<Light> lights;
  std::vector<MediumDesc> media;
  Boundary boundary;
  std::vector<std::string> warnings;  // "file:line: ..." (skipped input)
};

// The largest image side a scene or the command line may ask for (the film
// memory cap in render.h bounds width x height further).
constexpr int kMaxImageSide = 16384;

// Limits and permissions of one parse. Every file read (the scene, each
// Include, spectrum files) must be a regular file (never a FIFO, device or
// directory: an error, not a hang) of at most max_file_bytes, all of them
// together at most max_total_bytes; Include nests at most
// max_include_depth deep.
struct ParseOptions {
  bool allow_include = true;      // false: Include/Import and spectrum files are errors
  bool confine_includes = false;  // true: no absolute Include paths, no ".."
  uint64_t max_file_bytes = uint64_t(64) << 20;
  uint64_t max_total_bytes = uint64_t(256) << 20;
  int max_include_depth = 16;
};

// Parses a scene in the pbrt-v4 subset. `name` is used in messages;
// Include paths are relative to base_dir (allow_include = false rejects
// Include/Import: for fuzzing). INVALID_ARGUMENT with "file:line: message"
// in pnt_last_error_message() (the parser's own steps keep their messages
// in strings, handed over here).
pnt_status parse_scene_buffer(const char *data, size_t size, const std::string &name,
                              const std::string &base_dir, const ParseOptions &options,
                              Scene *scene);
pnt_status parse_scene_buffer(const char *data, size_t size, const std::string &name,
                              const std::string &base_dir, bool allow_include, Scene *scene);
pnt_status parse_scene_file(const std::string &path, Scene *scene);

// Checks a parsed scene for what the renderer needs (a bounded medium that
// exists, a light). INVALID_ARGUMENT with a message.
pnt_status validate_scene(const Scene &scene);

// The built-in scene: a procedural cloud in a sphere under a sky gradient
// and a sun. Needs no file.
Scene default_scene();

}  // namespace pntr

#endif
