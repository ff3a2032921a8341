// SPDX-License-Identifier: Apache-2.0
// scene_parser.cpp — reads the subset of pbrt-v4's scene format pnt-render
// understands, into a Scene. Rules (docs/render.md has the full list):
//   - supported directives are applied; directives pbrt-v4 knows that do not
//     matter here (Sampler type, PixelFilter, ColorSpace, ...) and directives
//     nobody knows are SKIPPED with a warning "file:line: ..." (scene.warnings);
//   - what would render wrongly if ignored (another camera type, a partial
//     sphere, a mesh that is not a box, two medium boundaries) is REJECTED;
//   - malformed input (unterminated string, bad number, missing values,
//     unbalanced brackets or AttributeEnd) is an error "file:line: ...";
//   - bounded resources: every file read (scene, Include, spectrum) must be a
//     regular file within ParseLimits, Include nests at most max_depth deep.
// The directives are one table (kDirectives) of one handler each; tokens are
// in scene_lexer.h, parameter lists in scene_params.h.
#include "scene.h"

#include "scene_lexer.h"
#include "scene_params.h"
#include "text_file.h"
#include "pnt_fail.h"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace pntr {
namespace {

using scene_detail::describe;
using scene_detail::Lexer;
using scene_detail::Param;
using scene_detail::ParamFiles;
using scene_detail::Params;
using scene_detail::Tok;
using scene_detail::Token;

class Parser;

// What one directive handler works on.
struct Ctx {
  Lexer &lex;
  Token &t;           // the directive on entry; the next directive on exit
  const std::string d;
  const int line;
  const std::string &base_dir;
  const int depth;
  std::string *err;
  Params ps;
};

using Handler = bool (Parser::*)(Ctx &);

class Parser {
 public:
  Parser(Scene *scene, const ParseOptions &opt) : scene_(scene), opt_(opt) {}

  bool parse(const char *data, size_t size, const std::string &name,
             const std::string &base_dir, std::string *err, int depth);
  bool parse_file(const std::string &path, const std::string &shown, std::string *err,
                  int depth);
  bool finish(std::string *err) const;

  // The directive handlers (kDirectives).
  bool look_at(Ctx &c);
  bool translate_scale(Ctx &c);
  bool rotate(Ctx &c);
  bool identity(Ctx &c);
  bool transform(Ctx &c);
  bool world_begin(Ctx &c);
  bool world_end(Ctx &c);
  bool attribute_begin(Ctx &c);
  bool attribute_end(Ctx &c);
  bool include(Ctx &c);
  bool camera(Ctx &c);
  bool film(Ctx &c);
  bool sampler(Ctx &c);
  bool integrator(Ctx &c);
  bool light_source(Ctx &c);
  bool make_named_medium(Ctx &c);
  bool medium_interface(Ctx &c);
  bool material(Ctx &c);
  bool shape(Ctx &c);

 private:
  struct State {
    Mat4 ctm;
    std::string inside, outside;
    std::string material = "diffuse";
    std::string where;
  };

  bool directive(Lexer &lex, Token &t, const std::string &base_dir, std::string *err,
                 int depth);
  bool skip_args(Lexer &lex, Token &t, std::string *err);
  bool numbers(Ctx &c, size_t n, std::vector<double> *out);
  bool string_arg(Ctx &c, std::string *out);
  bool fail(Ctx &c, const std::string &msg) {
    *c.err = at(c.lex, c.line) + msg;
    return false;
  }
  std::string at(const Lexer &lex, int line) const {
    return lex.file() + ":" + std::to_string(line) + ": ";
  }
  void warn(Ctx &c, const std::string &msg) {
    scene_->warnings.push_back(at(c.lex, c.line) + msg);
  }
  bool resolve_include(Ctx &c, const std::string &s, std::string *path);
  bool medium_type(Ctx &c, const std::string &type, MediumDesc *m);
  bool medium_cloud(Ctx &c, MediumDesc *m);
  bool medium_vdb(Ctx &c, MediumDesc *m);
  bool medium_uniformgrid(Ctx &c, MediumDesc *m);
  bool shape_sphere(Ctx &c, Boundary *b);
  bool shape_box_mesh(Ctx &c, Boundary *b);
  bool mesh_indices(Ctx &c, size_t vertices);

  Scene *scene_;
  ParseOptions opt_;
  uint64_t bytes_read_ = 0;
  bool world_ = false;
  State state_;
  std::vector<State> stack_;
};

const std::pair<const char *, Handler> kDirectives[] = {
    {"LookAt", &Parser::look_at},
    {"Translate", &Parser::translate_scale},
    {"Scale", &Parser::translate_scale},
    {"Rotate", &Parser::rotate},
    {"Identity", &Parser::identity},
    {"Transform", &Parser::transform},
    {"ConcatTransform", &Parser::transform},
    {"WorldBegin", &Parser::world_begin},
    {"WorldEnd", &Parser::world_end},  // pbrt-v3 leftover, harmless
    {"AttributeBegin", &Parser::attribute_begin},
    {"TransformBegin", &Parser::attribute_begin},
    {"AttributeEnd", &Parser::attribute_end},
    {"TransformEnd", &Parser::attribute_end},
    {"Include", &Parser::include},
    {"Import", &Parser::include},
    {"Camera", &Parser::camera},
    {"Film", &Parser::film},
    {"Sampler", &Parser::sampler},
    {"Integrator", &Parser::integrator},
    {"LightSource", &Parser::light_source},
    {"MakeNamedMedium", &Parser::make_named_medium},
    {"MediumInterface", &Parser::medium_interface},
    {"Material", &Parser::material},
    {"Shape", &Parser::shape},
};

// ---- driving ----------------------------------------------------------------

bool Parser::parse(const char *data, size_t size, const std::string &name,
                   const std::string &base_dir, std::string *err, int depth) {
  Lexer lex(data, size, name);
  Token t;
  if (!lex.next(&t, err)) return false;
  while (t.kind != Tok::End) {
    if (t.kind != Tok::Word) {
      *err = at(lex, t.line) + "expected a directive, found " + describe(t);
      return false;
    }
    if (!directive(lex, t, base_dir, err, depth)) return false;
  }
  return true;
}

// Reads one file under the limits (the total counts every file read).
bool Parser::parse_file(const std::string &path, const std::string &shown, std::string *err,
                        int depth) {
  std::string data;
  const uint64_t left = opt_.max_total_bytes - std::min(opt_.max_total_bytes, bytes_read_);
  if (read_regular_file(path, std::min(opt_.max_file_bytes, left), &data) != PNT_OK) {
    *err = shown + pnt_last_error_message();  // the parser's own "file:line: " messages
    return false;
  }
  bytes_read_ += data.size();
  return parse(data.data(), data.size(), path, parent_dir(path), err, depth);
}

bool Parser::finish(std::string *err) const {
  if (!stack_.empty()) {
    *err = stack_.back().where + "AttributeBegin without AttributeEnd";
    return false;
  }
  return true;
}

bool Parser::directive(Lexer &lex, Token &t, const std::string &base_dir, std::string *err,
                       int depth) {
  ParamFiles files{opt_.allow_include, base_dir, opt_.max_file_bytes};
  Ctx c{lex, t, t.text, t.line, base_dir, depth, err, Params(lex, &scene_->warnings, files)};
  for (const auto &entry : kDirectives)
    if (c.d == entry.first) return (this->*entry.second)(c);
  // Anything else: known pbrt-v4 directives that do not matter here, or
  // unknown names (typos included): skipped with a warning.
  warn(c, "directive '" + Lexer::printable(c.d) + "' not supported: skipped");
  return skip_args(lex, t, err);
}

// Skips an unsupported directive's arguments (up to the next directive).
bool Parser::skip_args(Lexer &lex, Token &t, std::string *err) {
  if (!lex.next(&t, err)) return false;
  int depth = 0;
  while (t.kind != Tok::End) {
    if (t.kind == Tok::LBracket) ++depth;
    else if (t.kind == Tok::RBracket) {
      if (--depth < 0) { *err = at(lex, t.line) + "unbalanced ']'"; return false; }
    } else if (t.kind == Tok::Word && depth == 0 && t.text != "true" && t.text != "false")
      break;
    if (!lex.next(&t, err)) return false;
  }
  if (depth > 0) { *err = at(lex, t.line) + "unterminated '['"; return false; }
  return true;
}

// Reads n numbers (optionally bracketed) after a directive.
bool Parser::numbers(Ctx &c, size_t n, std::vector<double> *out) {
  out->clear();
  if (!c.lex.next(&c.t, c.err)) return false;
  bool bracket = c.t.kind == Tok::LBracket;
  if (bracket && !c.lex.next(&c.t, c.err)) return false;
  while (out->size() < n && c.t.kind == Tok::Number) {
    out->push_back(c.t.number);
    if (!c.lex.next(&c.t, c.err)) return false;
  }
  if (out->size() != n) return fail(c, c.d + " needs " + std::to_string(n) + " numbers");
  if (bracket) {
    if (c.t.kind != Tok::RBracket) {
      *c.err = at(c.lex, c.t.line) + c.d + ": expected ']', found " + describe(c.t);
      return false;
    }
    if (!c.lex.next(&c.t, c.err)) return false;
  }
  return true;
}

// Reads a string argument; t is advanced past it.
bool Parser::string_arg(Ctx &c, std::string *out) {
  if (!c.lex.next(&c.t, c.err)) return false;
  if (c.t.kind != Tok::String)
    return fail(c, c.d + " expects a quoted string, found " + describe(c.t));
  *out = c.t.text;
  return c.lex.next(&c.t, c.err);
}

// ---- transforms and blocks -------------------------------------------------

bool Parser::look_at(Ctx &c) {
  std::vector<double> n;
  if (!numbers(c, 9, &n)) return false;
  Mat4 m;
  if (!pntr::look_at(Vec3(float(n[0]), float(n[1]), float(n[2])),
                     Vec3(float(n[3]), float(n[4]), float(n[5])),
                     Vec3(float(n[6]), float(n[7]), float(n[8])), &m))
    return fail(c, "LookAt: degenerate (eye == target or up parallel to the view)");
  state_.ctm = state_.ctm * m;
  return true;
}

bool Parser::translate_scale(Ctx &c) {
  std::vector<double> n;
  if (!numbers(c, 3, &n)) return false;
  Vec3 v{float(n[0]), float(n[1]), float(n[2])};
  state_.ctm = state_.ctm * (c.d == "Translate" ? translate(v) : scale(v));
  return true;
}

bool Parser::rotate(Ctx &c) {
  std::vector<double> n;
  if (!numbers(c, 4, &n)) return false;
  Vec3 axis{float(n[1]), float(n[2]), float(n[3])};
  if (!(length(axis) > 0)) return fail(c, "Rotate: zero axis");
  state_.ctm = state_.ctm * pntr::rotate(float(n[0]), axis);
  return true;
}

bool Parser::identity(Ctx &c) {
  state_.ctm = Mat4();
  return c.lex.next(&c.t, c.err);
}

bool Parser::transform(Ctx &c) {
  std::vector<double> n;
  if (!numbers(c, 16, &n)) return false;
  Mat4 m;  // pbrt lists the matrix column by column
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m.m[j][i] = float(n[size_t(i * 4 + j)]);
  Mat4 inv;
  if (!invert(m, &inv)) return fail(c, c.d + ": singular matrix");
  state_.ctm = c.d == "Transform" ? m : state_.ctm * m;
  return true;
}

bool Parser::world_begin(Ctx &c) {
  world_ = true;
  state_.ctm = Mat4();
  return c.lex.next(&c.t, c.err);
}

bool Parser::world_end(Ctx &c) { return c.lex.next(&c.t, c.err); }

bool Parser::attribute_begin(Ctx &c) {
  state_.where = at(c.lex, c.line);
  stack_.push_back(state_);
  return c.lex.next(&c.t, c.err);
}

bool Parser::attribute_end(Ctx &c) {
  if (stack_.empty()) return fail(c, c.d + " without a matching begin");
  if (c.d == "TransformEnd") state_.ctm = stack_.back().ctm;
  else state_ = stack_.back();
  stack_.pop_back();
  return c.lex.next(&c.t, c.err);
}

// The file an Include names; with confine_includes only plain relative
// names below the including file's directory are allowed.
bool Parser::resolve_include(Ctx &c, const std::string &s, std::string *path) {
  if (!opt_.allow_include) return fail(c, c.d + " is disabled here");
  if (s.empty()) return fail(c, c.d + ": empty file name");
  if (s.find('\0') != std::string::npos) return fail(c, c.d + ": file name contains NUL");
  if (opt_.confine_includes &&
      (s[0] == '/' || s == ".." || s.rfind("../", 0) == 0 || s.find("/../") != std::string::npos ||
       (s.size() >= 3 && s.compare(s.size() - 3, 3, "/..") == 0)))
    return fail(c, c.d + ": \"" + Lexer::printable(s) + "\" leaves the scene's directory");
  *path = s[0] == '/' ? s : c.base_dir + "/" + s;
  return true;
}

bool Parser::include(Ctx &c) {
  std::string s, path;
  if (!string_arg(c, &s) || !resolve_include(c, s, &path)) return false;
  if (c.depth + 1 > opt_.max_include_depth)
    return fail(c, c.d + " nested more than " + std::to_string(opt_.max_include_depth) +
                       " deep (a cycle?)");
  return parse_file(path, at(c.lex, c.line) + c.d + ": ", c.err, c.depth + 1);
}

// ---- camera, film, sampling, lights ------------------------------------------

bool Parser::camera(Ctx &c) {
  std::string s;
  if (!string_arg(c, &s) || !c.ps.read(c.lex, c.t, c.err)) return false;
  if (s != "perspective")
    return fail(c, "Camera \"" + Lexer::printable(s) +
                       "\" is not supported (only \"perspective\"): rejected");
  float fov = 90;
  if (!c.ps.get_float("fov", &fov, c.err)) return false;
  if (!(fov > 0 && fov < 180)) return fail(c, "fov must be in (0, 180)");
  scene_->fov = fov;
  scene_->camera_from_world = state_.ctm;
  c.ps.report_unused("Camera");
  return true;
}

bool Parser::film(Ctx &c) {
  std::string s;
  if (!string_arg(c, &s) || !c.ps.read(c.lex, c.t, c.err)) return false;
  if (!c.ps.get_int("xresolution", &scene_->width, c.err, 1, kMaxImageSide) ||
      !c.ps.get_int("yresolution", &scene_->height, c.err, 1, kMaxImageSide) ||
      !c.ps.get_string("filename", &scene_->film_filename, c.err))
    return false;
  c.ps.report_unused("Film \"" + s + "\"");
  return true;
}

bool Parser::sampler(Ctx &c) {
  std::string s;
  if (!string_arg(c, &s) || !c.ps.read(c.lex, c.t, c.err)) return false;
  if (!c.ps.get_int("pixelsamples", &scene_->pixel_samples, c.err, 1, 1 << 24)) return false;
  if (s != "independent") warn(c, "Sampler \"" + s + "\": independent random samples are used");
  c.ps.report_unused("Sampler \"" + s + "\"");
  return true;
}

bool Parser::integrator(Ctx &c) {
  std::string s;
  if (!string_arg(c, &s) || !c.ps.read(c.lex, c.t, c.err)) return false;
  if (!c.ps.get_int("maxdepth", &scene_->max_depth, c.err, 0, 100000)) return false;
  if (s != "volpath") warn(c, "Integrator \"" + s + "\" rendered as \"volpath\"");
  c.ps.report_unused("Integrator");
  return true;
}

bool Parser::light_source(Ctx &c) {
  std::string s;
  if (!string_arg(c, &s) || !c.ps.read(c.lex, c.t, c.err)) return false;
  Light light;
  float sc = 1;
  if (!c.ps.get_float("scale", &sc, c.err) || !c.ps.get_color("L", true, &light.L, c.err))
    return false;
  if (s == "distant") {
    Vec3 from(0, 0, 0), to(0, 0, 1);
    if (!c.ps.get_point("from", &from, c.err) || !c.ps.get_point("to", &to, c.err)) return false;
    Vec3 w = state_.ctm.vector(from - to);
    if (!(length(w) > 0)) return fail(c, "distant light: from == to");
    light.type = LightType::Distant;
    light.to_light = normalize(w);
  } else if (s == "infinite") {
    light.type = LightType::Infinite;
    std::string file;
    if (!c.ps.get_string("filename", &file, c.err)) return false;
    if (!file.empty())
      warn(c, "infinite light: environment map \"" + file +
                  "\" not supported, rendered as constant L");
  } else {
    warn(c, "LightSource \"" + Lexer::printable(s) + "\" not supported: skipped");
    return true;
  }
  light.L = light.L * sc;
  if (!(std::isfinite(light.L.r) && std::isfinite(light.L.g) && std::isfinite(light.L.b)) ||
      !(sc >= 0))
    return fail(c, "light radiance times scale must be finite and >= 0");
  c.ps.report_unused("LightSource \"" + s + "\"");
  scene_->lights.push_back(light);
  return true;
}

// ---- media -------------------------------------------------------------------

bool Parser::medium_type(Ctx &c, const std::string &type, MediumDesc *m) {
  if (type == "cloud") m->type = MediumType::Cloud;
  else if (type == "nanovdb") m->type = MediumType::Vdb;
  else if (type == "uniformgrid") m->type = MediumType::UniformGrid;
  else if (type == "homogeneous") m->type = MediumType::Homogeneous;
  else
    return fail(c, "medium type \"" + Lexer::printable(type) +
                       "\" not supported (cloud, nanovdb, uniformgrid, homogeneous)");
  return true;
}

bool Parser::medium_cloud(Ctx &c, MediumDesc *m) {
  if (!c.ps.get_float("density", &m->density, c.err) ||
      !c.ps.get_float("wispiness", &m->wispiness, c.err) ||
      !c.ps.get_float("frequency", &m->frequency, c.err))
    return false;
  // The medium itself bounds frequency x box size (float noise detail).
  if (!(m->frequency > 0) || !(m->density >= 0) || !std::isfinite(m->wispiness))
    return fail(c, "cloud needs frequency > 0, density >= 0 and a finite wispiness");
  return true;
}

bool Parser::medium_vdb(Ctx &c, MediumDesc *m) {
  if (!c.ps.get_string("filename", &m->filename, c.err) ||
      !c.ps.get_string("gridname", &m->gridname, c.err))
    return false;
  if (m->filename.empty()) return fail(c, "\"nanovdb\" medium needs \"string filename\"");
  if (m->filename[0] != '/') m->filename = c.base_dir + "/" + m->filename;
  return true;
}

bool Parser::medium_uniformgrid(Ctx &c, MediumDesc *m) {
  if (!c.ps.get_int("nx", &m->nx, c.err, 1, 4096) || !c.ps.get_int("ny", &m->ny, c.err, 1, 4096) ||
      !c.ps.get_int("nz", &m->nz, c.err, 1, 4096))
    return false;
  Param *dp = c.ps.find("density");
  size_t want = size_t(m->nx) * size_t(m->ny) * size_t(m->nz);
  if (!dp || dp->type != "float" || dp->numbers.size() != want)
    return fail(c, "\"uniformgrid\" needs \"float density\" with nx*ny*nz = " +
                       std::to_string(want) + " values");
  for (double v : dp->numbers) {
    if (!(v >= 0)) return fail(c, "densities must be >= 0");
    m->grid.push_back(float(v));
  }
  return true;
}

bool Parser::make_named_medium(Ctx &c) {
  MediumDesc m;
  if (!string_arg(c, &m.name) || !c.ps.read(c.lex, c.t, c.err)) return false;
  m.where = at(c.lex, c.line);
  m.render_from_medium = state_.ctm;
  std::string type;
  if (!c.ps.get_string("type", &type, c.err) || !medium_type(c, type, &m)) return false;
  if (!c.ps.get_color("sigma_a", false, &m.sigma_a, c.err) ||
      !c.ps.get_color("sigma_s", false, &m.sigma_s, c.err) ||
      !c.ps.get_float("scale", &m.scale, c.err) || !c.ps.get_float("g", &m.g, c.err))
    return false;
  if (!(m.g > -1 && m.g < 1) || !(m.scale >= 0)) return fail(c, "need -1 < g < 1 and scale >= 0");
  if (m.type == MediumType::Cloud || m.type == MediumType::UniformGrid) {
    if (!c.ps.get_point("p0", &m.p0, c.err) || !c.ps.get_point("p1", &m.p1, c.err)) return false;
    for (int k = 0; k < 3; ++k)
      if (!(m.p1[k] > m.p0[k])) return fail(c, "need p0 < p1");
  }
  bool ok = true;
  if (m.type == MediumType::Cloud) ok = medium_cloud(c, &m);
  else if (m.type == MediumType::Vdb) ok = medium_vdb(c, &m);
  else if (m.type == MediumType::UniformGrid) ok = medium_uniformgrid(c, &m);
  else {
    m.density = 1.0f;  // homogeneous: sigma_a, sigma_s carry the value
    m.p0 = Vec3(-1e30f, -1e30f, -1e30f);
    m.p1 = Vec3(1e30f, 1e30f, 1e30f);
  }
  if (!ok) return false;
  c.ps.report_unused("MakeNamedMedium \"" + m.name + "\"");
  for (MediumDesc &old : scene_->media)
    if (old.name == m.name) {
      warn(c, "medium \"" + m.name + "\" redefined (the new one is used)");
      old = m;
      return true;
    }
  scene_->media.push_back(std::move(m));
  return true;
}

bool Parser::medium_interface(Ctx &c) {
  if (!string_arg(c, &state_.inside)) return false;
  state_.outside = state_.inside;
  if (c.t.kind == Tok::String) {  // the second name is optional
    state_.outside = c.t.text;
    if (!c.lex.next(&c.t, c.err)) return false;
  }
  if (!world_ && !state_.outside.empty())
    warn(c, "camera medium \"" + state_.outside +
                "\": the camera's medium follows from the boundary shape");
  return true;
}

bool Parser::material(Ctx &c) {
  if (!string_arg(c, &state_.material) || !c.ps.read(c.lex, c.t, c.err)) return false;
  if (state_.material != "interface")
    warn(c, "Material \"" + state_.material + "\": surfaces are not rendered");
  return true;
}

// ---- the medium boundary -------------------------------------------------------

bool Parser::shape_sphere(Ctx &c, Boundary *b) {
  b->type = BoundaryType::Sphere;
  if (!c.ps.get_float("radius", &b->radius, c.err)) return false;
  if (!(b->radius > 0)) return fail(c, "sphere radius must be > 0");
  for (const char *partial : {"zmin", "zmax", "phimax"})
    if (c.ps.find(partial))
      return fail(c, std::string("partial spheres (\"") + partial + "\") are not supported");
  return true;
}

// "integer indices": optional (the box is P's bounding box), but when given
// a non-empty multiple of 3 of integers in [0, vertices).
bool Parser::mesh_indices(Ctx &c, size_t vertices) {
  Param *ip = c.ps.find("indices");
  if (!ip) return true;
  if (ip->type != "integer" || ip->numbers.empty() || ip->numbers.size() % 3)
    return fail(c, "trianglemesh \"integer indices\" must be a non-empty multiple of 3 integers");
  for (double v : ip->numbers)
    if (!(v >= 0 && v < double(vertices) && v == std::floor(v)))
    {
      char num[32];
      std::snprintf(num, sizeof num, "%g", v);
      return fail(c, std::string("trianglemesh index ") + num + " is not a vertex index in [0, " +
                         std::to_string(vertices) + ")");
    }
  return true;
}

bool Parser::shape_box_mesh(Ctx &c, Boundary *b) {
  Param *P = c.ps.find("P");
  c.ps.find("N");
  c.ps.find("uv");
  if (!P || P->numbers.size() < 24 || P->numbers.size() % 3)
    return fail(c, "trianglemesh needs \"point3 P\" (a box: 8+ vertices)");
  if (!mesh_indices(c, P->numbers.size() / 3)) return false;
  Vec3 lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (size_t i = 0; i < P->numbers.size(); i += 3)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::fmin(lo[k], float(P->numbers[i + size_t(k)]));
      hi[k] = std::fmax(hi[k], float(P->numbers[i + size_t(k)]));
    }
  for (int k = 0; k < 3; ++k)
    if (!(hi[k] > lo[k])) return fail(c, "trianglemesh box is flat");
  // Every vertex must be a corner of the bounding box.
  for (size_t i = 0; i < P->numbers.size(); i += 3)
    for (int k = 0; k < 3; ++k) {
      float v = float(P->numbers[i + size_t(k)]);
      float tol = 1e-4f * (hi[k] - lo[k]);
      if (std::fabs(v - lo[k]) > tol && std::fabs(v - hi[k]) > tol)
        return fail(c, "trianglemesh is not an axis-aligned box "
                       "(the only mesh accepted as a medium boundary)");
    }
  b->type = BoundaryType::Box;
  b->lo = lo;
  b->hi = hi;
  return true;
}

bool Parser::shape(Ctx &c) {
  std::string s;
  if (!string_arg(c, &s) || !c.ps.read(c.lex, c.t, c.err)) return false;
  if (state_.inside.empty() || state_.material != "interface") {
    warn(c, "Shape \"" + Lexer::printable(s) +
                "\" without MediumInterface + Material \"interface\": "
                "surfaces are not rendered, skipped");
    return true;
  }
  if (scene_->boundary.type != BoundaryType::None)
    return fail(c, "a second medium boundary: only one medium is supported");
  Boundary b;
  b.render_from_object = state_.ctm;
  b.medium = state_.inside;
  b.where = at(c.lex, c.line);
  if (s == "sphere") {
    if (!shape_sphere(c, &b)) return false;
  } else if (s == "trianglemesh") {
    if (!shape_box_mesh(c, &b)) return false;
  } else {
    return fail(c, "Shape \"" + Lexer::printable(s) +
                       "\" as a medium boundary is not supported (sphere or a trianglemesh box)");
  }
  c.ps.report_unused("Shape \"" + s + "\"");
  scene_->boundary = b;
  return true;
}

}  // namespace

pnt_status parse_scene_buffer(const char *data, size_t size, const std::string &name,
                              const std::string &base_dir, const ParseOptions &options,
                              Scene *scene) {
  *scene = Scene();
  Parser p(scene, options);
  if (!data && size) return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "%s: NULL data", name.c_str());
  std::string err;
  if (p.parse(data ? data : "", size, name, base_dir, &err, 0) && p.finish(&err)) return PNT_OK;
  return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "%s", err.c_str());
}

pnt_status parse_scene_buffer(const char *data, size_t size, const std::string &name,
                              const std::string &base_dir, bool allow_include, Scene *scene) {
  ParseOptions o;
  o.allow_include = allow_include;
  return parse_scene_buffer(data, size, name, base_dir, o, scene);
}

pnt_status parse_scene_file(const std::string &path, Scene *scene) {
  *scene = Scene();
  Parser p(scene, ParseOptions());
  std::string err;
  if (p.parse_file(path, "", &err, 0) && p.finish(&err)) return PNT_OK;
  return pnt_fail(PNT_ERROR_INVALID_ARGUMENT, "%s", err.c_str());
}

pnt_status validate_scene(const Scene &scene) {
  const pnt_status bad = PNT_ERROR_INVALID_ARGUMENT;
  if (scene.boundary.type == BoundaryType::None)
    return pnt_fail(bad, "the scene has no medium boundary (a Shape \"sphere\" or box with "
                         "MediumInterface and Material \"interface\")");
  bool found = false;
  for (const MediumDesc &m : scene.media) found = found || m.name == scene.boundary.medium;
  if (!found)
    return pnt_fail(bad, "%sMediumInterface names medium \"%s\", which is not defined",
                    scene.boundary.where.c_str(), scene.boundary.medium.c_str());
  if (scene.lights.empty())
    return pnt_fail(bad, "the scene has no light (LightSource \"distant\" or \"infinite\")");
  return PNT_OK;
}

Scene default_scene() {
  Scene s;
  look_at(Vec3(0.75f, 0.75f, -1.45f), Vec3(0.5f, 0.47f, 0.5f), Vec3(0, 1, 0), &s.camera_from_world);
  s.fov = 40;
  s.width = 320;
  s.height = 240;
  s.max_depth = 32;
  s.pixel_samples = 64;
  s.film_filename = "default.exr";
  Light sky;
  sky.type = LightType::Infinite;
  sky.sky = true;
  sky.L = Rgb(0.5f);
  s.lights.push_back(sky);
  Light sun;
  sun.type = LightType::Distant;
  sun.L = Rgb(6.0f, 5.5f, 4.8f);
  sun.to_light = normalize(Vec3(-0.6f, 1.0f, -0.35f));
  s.lights.push_back(sun);
  MediumDesc cloud;
  cloud.name = "cloud";
  cloud.type = MediumType::Cloud;
  cloud.sigma_a = Rgb(0.02f);
  cloud.sigma_s = Rgb(1.0f);
  cloud.scale = 12.0f;
  cloud.g = 0.6f;
  cloud.density = 1.0f;
  cloud.where = "<built-in>: ";
  s.media.push_back(cloud);
  s.boundary.type = BoundaryType::Sphere;
  s.boundary.radius = 0.5f;
  s.boundary.render_from_object = translate(Vec3(0.5f, 0.5f, 0.5f));
  s.boundary.medium = "cloud";
  s.boundary.where = "<built-in>: ";
  return s;
}

}  // namespace pntr

// The fuzzing entry point (see include/pnt/pnt_render.h).
extern "C" int pnt_render_parse_scene(const char *data, size_t size, char *err,
                                      size_t err_size) {
  pntr::Scene scene;
  bool ok = pntr::parse_scene_buffer(data, size, "<buffer>", ".", false, &scene) == PNT_OK;
  std::string msg = ok ? "" : pnt_last_error_message();
  if (ok && pntr::validate_scene(scene) != PNT_OK) {
    msg = pnt_last_error_message();
    if (msg.rfind("<buffer>:", 0) != 0) msg = "<buffer>: " + msg;
    ok = false;
  }
  if (err && err_size) std::snprintf(err, err_size, "%s", ok ? "" : msg.c_str());
  return ok ? 0 : 1;
}

// The fuzzing entry point with Include confined to `dir` (see pnt_render.h).
extern "C" int pnt_render_parse_scene_in_dir(const char *data, size_t size, const char *dir,
                                             char *err, size_t err_size) {
  pntr::Scene scene;
  pntr::ParseOptions o;
  o.allow_include = dir != nullptr;
  o.confine_includes = true;
  o.max_file_bytes = 1u << 20;
  o.max_total_bytes = 4u << 20;
  bool ok = pntr::parse_scene_buffer(data, size, "<buffer>", dir ? dir : ".", o, &scene) == PNT_OK &&
            pntr::validate_scene(scene) == PNT_OK;
  const std::string msg = ok ? "" : pnt_last_error_message();
  if (err && err_size) std::snprintf(err, err_size, "%s", ok ? "" : msg.c_str());
  return ok ? 0 : 1;
}
