// scene_parser.cpp — reads the subset of pbrt-v4's scene format pnt-render
// understands, into a Scene. Rules (docs/render.md has the full list):
//   - supported directives are applied; directives pbrt-v4 knows that do not
//     matter here (Sampler type, PixelFilter, ColorSpace, ...) and directives
//     nobody knows are SKIPPED with a warning "file:line: ..." (scene.warnings);
//   - what would render wrongly if ignored (another camera type, a partial
//     sphere, a mesh that is not a box, two medium boundaries) is REJECTED;
//   - malformed input (unterminated string, bad number, missing values,
//     unbalanced brackets or AttributeEnd) is an error "file:line: ...".
// Spectral values reduce to RGB (spectrum_to_rgb below).
#include "scene.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace pntr {
namespace {

// ---- tokens ---------------------------------------------------------------

enum class Tok { Word, String, Number, LBracket, RBracket, End };

struct Token {
  Tok kind = Tok::End;
  std::string text;
  double number = 0;
  int line = 0;
};

class Lexer {
 public:
  Lexer(const char *data, size_t size, std::string file)
      : p_(data), end_(data + size), file_(std::move(file)) {}

  // Next token; false with *err on malformed input.
  bool next(Token *t, std::string *err) {
    skip_space_and_comments();
    t->line = line_;
    t->text.clear();
    if (p_ >= end_) { t->kind = Tok::End; return true; }
    char c = *p_;
    if (c == '[') { ++p_; t->kind = Tok::LBracket; return true; }
    if (c == ']') { ++p_; t->kind = Tok::RBracket; return true; }
    if (c == '"') {
      ++p_;
      while (p_ < end_ && *p_ != '"') {
        if (*p_ == '\n') { *err = where() + "newline inside a quoted string"; return false; }
        if (*p_ == '\\' && p_ + 1 < end_) {
          ++p_;
          char e = *p_;
          t->text += e == 'n' ? '\n' : (e == 't' ? '\t' : e);
        } else {
          t->text += *p_;
        }
        ++p_;
      }
      if (p_ >= end_) { *err = where() + "unterminated string"; return false; }
      ++p_;
      t->kind = Tok::String;
      return true;
    }
    const char *s = p_;
    while (p_ < end_ && !std::isspace((unsigned char)*p_) && *p_ != '"' &&
           *p_ != '[' && *p_ != ']' && *p_ != '#')
      ++p_;
    t->text.assign(s, p_);
    if (c == '-' || c == '+' || c == '.' || std::isdigit((unsigned char)c)) {
      char *e = nullptr;
      errno = 0;
      t->number = std::strtod(t->text.c_str(), &e);
      // Values must fit a float (they end up as floats).
      if (!e || *e || errno == ERANGE || !(std::fabs(t->number) <= 3.0e38)) {
        *err = where() + "bad number '" + t->text + "'";
        return false;
      }
      t->kind = Tok::Number;
      return true;
    }
    for (char ch : t->text)
      if (!std::isalnum((unsigned char)ch) && ch != '_') {
        *err = where() + "unexpected character in '" + printable(t->text) + "'";
        return false;
      }
    t->kind = Tok::Word;
    return true;
  }

  std::string where() const { return file_ + ":" + std::to_string(line_) + ": "; }
  const std::string &file() const { return file_; }

  static std::string printable(const std::string &s) {
    std::string r;
    for (char ch : s.substr(0, 40))
      r += std::isprint((unsigned char)ch) ? ch : '?';
    return r;
  }

 private:
  void skip_space_and_comments() {
    while (p_ < end_) {
      if (*p_ == '\n') { ++line_; ++p_; }
      else if (std::isspace((unsigned char)*p_)) ++p_;
      else if (*p_ == '#') { while (p_ < end_ && *p_ != '\n') ++p_; }
      else break;
    }
  }
  const char *p_, *end_;
  std::string file_;
  int line_ = 1;
};

// ---- parameter lists ------------------------------------------------------

struct Param {
  std::string type, name;
  std::vector<double> numbers;
  std::vector<std::string> strings;
  int line = 0;
  bool used = false;
};

// Spectral reduction: the average of a piecewise-linear spectrum over the
// bands B = 400-500 nm, G = 500-600 nm, R = 600-700 nm (a constant spectrum
// maps to grey). Illuminants are then scaled to luminance 1, as pbrt-v4
// normalises "spectrum" and "blackbody" lights to 1 nit.
Rgb band_average(const std::vector<double> &lambda, const std::vector<double> &value) {
  auto eval = [&](double l) {
    if (l <= lambda.front()) return value.front();
    if (l >= lambda.back()) return value.back();
    size_t i = 1;
    while (i < lambda.size() && lambda[i] < l) ++i;
    double t = (l - lambda[i - 1]) / (lambda[i] - lambda[i - 1]);
    return value[i - 1] * (1 - t) + value[i] * t;
  };
  double band[3] = {0, 0, 0};  // r g b
  const double lo[3] = {600, 500, 400};
  for (int c = 0; c < 3; ++c) {
    double s = 0;
    for (int k = 0; k < 100; ++k) s += eval(lo[c] + k + 0.5);
    band[c] = s / 100.0;
  }
  return Rgb(float(band[0]), float(band[1]), float(band[2]));
}

Rgb blackbody_rgb(double kelvin) {
  std::vector<double> l, v;
  for (double nm = 380; nm <= 720; nm += 5) {
    double m = nm * 1e-9;
    const double c = 299792458.0, h = 6.62606957e-34, kb = 1.3806488e-23;
    l.push_back(nm);
    v.push_back((2 * h * c * c) / (std::pow(m, 5) * (std::exp((h * c) / (m * kb * kelvin)) - 1)));
  }
  return band_average(l, v);
}

Rgb normalize_luminance(Rgb c) {
  float y = luminance(c);
  return y > 0 ? c * (1.0f / y) : c;
}

class Parser {
 public:
  Parser(Scene *scene, bool allow_include) : scene_(scene), allow_include_(allow_include) {}

  bool parse(const char *data, size_t size, const std::string &name,
             const std::string &base_dir, std::string *err, int depth) {
    if (depth > 16) {
      *err = name + ": Include nested more than 16 deep (a cycle?)";
      return false;
    }
    Lexer lex(data, size, name);
    Token t;
    if (!lex.next(&t, err)) return false;
    while (t.kind != Tok::End) {
      if (t.kind != Tok::Word) {
        *err = lex.file() + ":" + std::to_string(t.line) + ": expected a directive, found " +
               describe(t);
        return false;
      }
      if (!directive(lex, t, base_dir, err, depth)) return false;
    }
    return true;
  }

  bool finish(std::string *err) {
    if (!stack_.empty()) {
      *err = stack_.back().where + "AttributeBegin without AttributeEnd";
      return false;
    }
    return true;
  }

 private:
  struct State {
    Mat4 ctm;
    std::string inside, outside;
    std::string material = "diffuse";
    std::string where;
  };

  static std::string describe(const Token &t) {
    switch (t.kind) {
      case Tok::Word: return "'" + t.text + "'";
      case Tok::String: return "string \"" + Lexer::printable(t.text) + "\"";
      case Tok::Number: return "number " + t.text;
      case Tok::LBracket: return "'['";
      case Tok::RBracket: return "']'";
      default: return "end of file";
    }
  }

  std::string at(const Lexer &lex, int line) const {
    return lex.file() + ":" + std::to_string(line) + ": ";
  }

  void warn(const Lexer &lex, int line, const std::string &msg) {
    scene_->warnings.push_back(at(lex, line) + msg);
  }

  // Reads n numbers (optionally bracketed) after a directive.
  bool numbers(Lexer &lex, Token &t, int line, size_t n, std::vector<double> *out,
               std::string *err, const char *what) {
    out->clear();
    if (!lex.next(&t, err)) return false;
    bool bracket = t.kind == Tok::LBracket;
    if (bracket && !lex.next(&t, err)) return false;
    while (out->size() < n && t.kind == Tok::Number) {
      out->push_back(t.number);
      if (!lex.next(&t, err)) return false;
    }
    if (out->size() != n) {
      *err = at(lex, line) + what + " needs " + std::to_string(n) + " numbers";
      return false;
    }
    if (bracket) {
      if (t.kind != Tok::RBracket) {
        *err = at(lex, t.line) + what + ": expected ']', found " + describe(t);
        return false;
      }
      if (!lex.next(&t, err)) return false;
    }
    return true;
  }

  // Reads a string argument; t is advanced past it.
  bool string_arg(Lexer &lex, Token &t, int line, std::string *out, std::string *err,
                  const char *what) {
    if (!lex.next(&t, err)) return false;
    if (t.kind != Tok::String) {
      *err = at(lex, line) + what + " expects a quoted string, found " + describe(t);
      return false;
    }
    *out = t.text;
    return lex.next(&t, err);
  }

  // Reads "type name" value pairs until the next directive (t holds it).
  bool params(Lexer &lex, Token &t, std::vector<Param> *out, std::string *err) {
    out->clear();
    while (t.kind == Tok::String) {
      Param p;
      p.line = t.line;
      std::istringstream decl(t.text);
      std::string extra;
      if (!(decl >> p.type >> p.name) || (decl >> extra)) {
        *err = at(lex, t.line) + "parameter \"" + Lexer::printable(t.text) +
               "\" is not of the form \"type name\"";
        return false;
      }
      static const char *known[] = {"integer", "float", "point2", "vector2", "point3",
                                    "vector3", "normal3", "point", "vector", "normal",
                                    "rgb", "spectrum", "blackbody", "bool", "string",
                                    "texture", "color"};
      bool ok = false;
      for (const char *k : known) ok = ok || p.type == k;
      if (!ok) {
        *err = at(lex, t.line) + "unknown parameter type '" + Lexer::printable(p.type) + "'";
        return false;
      }
      if (!lex.next(&t, err)) return false;
      bool bracket = t.kind == Tok::LBracket;
      if (bracket && !lex.next(&t, err)) return false;
      do {
        if (t.kind == Tok::Number) p.numbers.push_back(t.number);
        else if (t.kind == Tok::String) p.strings.push_back(t.text);
        else if (t.kind == Tok::Word && (t.text == "true" || t.text == "false"))
          p.strings.push_back(t.text);
        else if (bracket && t.kind == Tok::RBracket) break;
        else if (bracket && t.kind == Tok::End) {
          *err = at(lex, p.line) + "unterminated '[' in parameter \"" + p.name + "\"";
          return false;
        } else {
          *err = at(lex, p.line) + "parameter \"" + p.type + " " + p.name +
                 "\" has no value (found " + describe(t) + ")";
          return false;
        }
        if (!lex.next(&t, err)) return false;
      } while (bracket);
      if (bracket) {
        if (t.kind != Tok::RBracket) {
          *err = at(lex, p.line) + "unterminated '[' in parameter \"" + p.name + "\"";
          return false;
        }
        if (!lex.next(&t, err)) return false;
      }
      if (!p.numbers.empty() && !p.strings.empty()) {
        *err = at(lex, p.line) + "parameter \"" + p.name + "\" mixes numbers and strings";
        return false;
      }
      out->push_back(std::move(p));
    }
    return true;
  }

  // ---- typed access to a parameter list ----

  Param *find(std::vector<Param> &ps, const char *name) {
    for (Param &p : ps)
      if (p.name == name) { p.used = true; return &p; }
    return nullptr;
  }

  bool get_float(const Lexer &lex, std::vector<Param> &ps, const char *name, float *v,
                 std::string *err) {
    Param *p = find(ps, name);
    if (!p) return true;
    if ((p->type != "float" && p->type != "integer") || p->numbers.size() != 1) {
      *err = at(lex, p->line) + "\"" + name + "\" must be one float";
      return false;
    }
    *v = float(p->numbers[0]);
    return true;
  }

  bool get_int(const Lexer &lex, std::vector<Param> &ps, const char *name, int *v,
               std::string *err, int lo, int hi) {
    Param *p = find(ps, name);
    if (!p) return true;
    if (p->type != "integer" || p->numbers.size() != 1 ||
        p->numbers[0] != std::floor(p->numbers[0]) || p->numbers[0] < lo || p->numbers[0] > hi) {
      *err = at(lex, p->line) + "\"" + name + "\" must be one integer in [" +
             std::to_string(lo) + ", " + std::to_string(hi) + "]";
      return false;
    }
    *v = int(p->numbers[0]);
    return true;
  }

  bool get_point(const Lexer &lex, std::vector<Param> &ps, const char *name, Vec3 *v,
                 std::string *err) {
    Param *p = find(ps, name);
    if (!p) return true;
    if (p->numbers.size() != 3 || (p->type != "point3" && p->type != "point" &&
                                   p->type != "vector3" && p->type != "vector" &&
                                   p->type != "normal" && p->type != "normal3")) {
      *err = at(lex, p->line) + "\"" + name + "\" must be a point3 of 3 numbers";
      return false;
    }
    *v = Vec3(float(p->numbers[0]), float(p->numbers[1]), float(p->numbers[2]));
    return true;
  }

  bool get_string(const Lexer &lex, std::vector<Param> &ps, const char *name,
                  std::string *v, std::string *err) {
    Param *p = find(ps, name);
    if (!p) return true;
    if ((p->type != "string" && p->type != "texture") || p->strings.size() != 1) {
      *err = at(lex, p->line) + "\"" + name + "\" must be one string";
      return false;
    }
    *v = p->strings[0];
    return true;
  }

  bool read_spd_file(const std::string &path, std::vector<double> *l, std::vector<double> *v) {
    std::ifstream f(path);
    if (!f) return false;
    double a, b;
    while (f >> a >> b) { l->push_back(a); v->push_back(b); }
    return l->size() >= 1;
  }

  // rgb / spectrum / blackbody -> RGB (see band_average).
  bool get_color(const Lexer &lex, std::vector<Param> &ps, const char *name, bool illuminant,
                 Rgb *v, std::string *err, const std::string &base_dir) {
    Param *p = find(ps, name);
    if (!p) return true;
    std::string pre = at(lex, p->line) + "\"" + p->type + " " + name + "\": ";
    if (p->type == "rgb" || p->type == "color") {
      if (p->numbers.size() != 3) { *err = pre + "needs 3 numbers"; return false; }
      *v = Rgb(float(p->numbers[0]), float(p->numbers[1]), float(p->numbers[2]));
    } else if (p->type == "blackbody") {
      if (p->numbers.size() != 1 || !(p->numbers[0] > 0)) {
        *err = pre + "needs one temperature > 0 (kelvin)";
        return false;
      }
      *v = normalize_luminance(blackbody_rgb(p->numbers[0]));
      return true;
    } else if (p->type == "spectrum") {
      std::vector<double> l, val;
      if (!p->strings.empty()) {
        const std::string &s = p->strings[0];
        if (s.rfind("stdillum-", 0) == 0 || s == "illum-acesD60") {
          *v = Rgb(1.0f);  // a white illuminant, normalised to 1 nit
          warn(lex, p->line, "named spectrum \"" + s + "\" reduced to white RGB (1,1,1)");
          return true;
        }
        std::string path = (!s.empty() && s[0] == '/') ? s : base_dir + "/" + s;
        if (!allow_include_ || !read_spd_file(path, &l, &val)) {
          *err = pre + "unknown named spectrum or unreadable file \"" + Lexer::printable(s) + "\"";
          return false;
        }
      } else {
        if (p->numbers.size() < 2 || p->numbers.size() % 2) {
          *err = pre + "needs (wavelength value) pairs";
          return false;
        }
        for (size_t i = 0; i < p->numbers.size(); i += 2) {
          l.push_back(p->numbers[i]);
          val.push_back(p->numbers[i + 1]);
        }
      }
      for (size_t i = 1; i < l.size(); ++i)
        if (!(l[i] > l[i - 1])) { *err = pre + "wavelengths must increase"; return false; }
      *v = band_average(l, val);
      if (illuminant) *v = normalize_luminance(*v);
    } else if (p->type == "float" && p->numbers.size() == 1) {
      *v = Rgb(float(p->numbers[0]));
    } else {
      *err = pre + "expected an rgb, spectrum or blackbody value";
      return false;
    }
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite((*v)[c]) || (*v)[c] < 0) {
        *err = pre + "values must be finite and >= 0";
        return false;
      }
    return true;
  }

  void report_unused(const Lexer &lex, std::vector<Param> &ps, const std::string &what) {
    for (const Param &p : ps)
      if (!p.used)
        warn(lex, p.line, what + ": parameter \"" + p.type + " " + p.name + "\" ignored");
  }

  // Skips an unsupported directive's arguments (up to the next directive).
  bool skip_args(Lexer &lex, Token &t, std::string *err) {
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

  bool directive(Lexer &lex, Token &t, const std::string &base_dir, std::string *err,
                 int depth) {
    const std::string d = t.text;
    const int line = t.line;
    std::vector<double> n;
    std::vector<Param> ps;
    std::string s;

    if (d == "LookAt") {
      if (!numbers(lex, t, line, 9, &n, err, "LookAt")) return false;
      Mat4 m;
      if (!look_at(Vec3(float(n[0]), float(n[1]), float(n[2])),
                   Vec3(float(n[3]), float(n[4]), float(n[5])),
                   Vec3(float(n[6]), float(n[7]), float(n[8])), &m)) {
        *err = at(lex, line) + "LookAt: degenerate (eye == target or up parallel to the view)";
        return false;
      }
      state_.ctm = state_.ctm * m;
      return true;
    }
    if (d == "Translate" || d == "Scale") {
      if (!numbers(lex, t, line, 3, &n, err, d.c_str())) return false;
      Vec3 v{float(n[0]), float(n[1]), float(n[2])};
      state_.ctm = state_.ctm * (d == "Translate" ? translate(v) : scale(v));
      return true;
    }
    if (d == "Rotate") {
      if (!numbers(lex, t, line, 4, &n, err, "Rotate")) return false;
      Vec3 axis{float(n[1]), float(n[2]), float(n[3])};
      if (!(length(axis) > 0)) { *err = at(lex, line) + "Rotate: zero axis"; return false; }
      state_.ctm = state_.ctm * rotate(float(n[0]), axis);
      return true;
    }
    if (d == "Identity") {
      state_.ctm = Mat4();
      return lex.next(&t, err);
    }
    if (d == "Transform" || d == "ConcatTransform") {
      if (!numbers(lex, t, line, 16, &n, err, d.c_str())) return false;
      Mat4 m;  // pbrt lists the matrix column by column
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) m.m[j][i] = float(n[size_t(i * 4 + j)]);
      Mat4 inv;
      if (!invert(m, &inv)) { *err = at(lex, line) + d + ": singular matrix"; return false; }
      state_.ctm = d == "Transform" ? m : state_.ctm * m;
      return true;
    }
    if (d == "WorldBegin") {
      world_ = true;
      state_.ctm = Mat4();
      return lex.next(&t, err);
    }
    if (d == "WorldEnd") {
      return lex.next(&t, err);  // pbrt-v3 leftover, harmless
    }
    if (d == "AttributeBegin" || d == "TransformBegin") {
      state_.where = at(lex, line);
      stack_.push_back(state_);
      return lex.next(&t, err);
    }
    if (d == "AttributeEnd" || d == "TransformEnd") {
      if (stack_.empty()) { *err = at(lex, line) + d + " without a matching begin"; return false; }
      if (d == "TransformEnd") state_.ctm = stack_.back().ctm;
      else state_ = stack_.back();
      stack_.pop_back();
      return lex.next(&t, err);
    }
    if (d == "Include" || d == "Import") {
      if (!string_arg(lex, t, line, &s, err, d.c_str())) return false;
      if (!allow_include_) { *err = at(lex, line) + d + " is disabled here"; return false; }
      std::string path = (!s.empty() && s[0] == '/') ? s : base_dir + "/" + s;
      std::ifstream f(path, std::ios::binary);
      if (!f) { *err = at(lex, line) + d + ": cannot open \"" + path + "\""; return false; }
      std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      std::string dir = path.find('/') == std::string::npos ? "." : path.substr(0, path.rfind('/'));
      return parse(data.data(), data.size(), path, dir, err, depth + 1);
    }
    if (d == "Camera") {
      if (!string_arg(lex, t, line, &s, err, "Camera")) return false;
      if (!params(lex, t, &ps, err)) return false;
      if (s != "perspective") {
        *err = at(lex, line) + "Camera \"" + Lexer::printable(s) +
               "\" is not supported (only \"perspective\"): rejected";
        return false;
      }
      float fov = 90;
      if (!get_float(lex, ps, "fov", &fov, err)) return false;
      if (!(fov > 0 && fov < 180)) { *err = at(lex, line) + "fov must be in (0, 180)"; return false; }
      scene_->fov = fov;
      scene_->camera_from_world = state_.ctm;
      report_unused(lex, ps, "Camera");
      return true;
    }
    if (d == "Film") {
      if (!string_arg(lex, t, line, &s, err, "Film")) return false;
      if (!params(lex, t, &ps, err)) return false;
      if (!get_int(lex, ps, "xresolution", &scene_->width, err, 1, 16384)) return false;
      if (!get_int(lex, ps, "yresolution", &scene_->height, err, 1, 16384)) return false;
      if (!get_string(lex, ps, "filename", &scene_->film_filename, err)) return false;
      report_unused(lex, ps, "Film \"" + s + "\"");
      return true;
    }
    if (d == "Sampler") {
      if (!string_arg(lex, t, line, &s, err, "Sampler")) return false;
      if (!params(lex, t, &ps, err)) return false;
      if (!get_int(lex, ps, "pixelsamples", &scene_->pixel_samples, err, 1, 1 << 24)) return false;
      if (s != "independent")
        warn(lex, line, "Sampler \"" + s + "\": independent random samples are used");
      report_unused(lex, ps, "Sampler \"" + s + "\"");
      return true;
    }
    if (d == "Integrator") {
      if (!string_arg(lex, t, line, &s, err, "Integrator")) return false;
      if (!params(lex, t, &ps, err)) return false;
      if (!get_int(lex, ps, "maxdepth", &scene_->max_depth, err, 0, 100000)) return false;
      if (s != "volpath") warn(lex, line, "Integrator \"" + s + "\" rendered as \"volpath\"");
      report_unused(lex, ps, "Integrator");
      return true;
    }
    if (d == "LightSource") {
      if (!string_arg(lex, t, line, &s, err, "LightSource")) return false;
      if (!params(lex, t, &ps, err)) return false;
      Light light;
      float sc = 1;
      if (!get_float(lex, ps, "scale", &sc, err)) return false;
      if (!get_color(lex, ps, "L", true, &light.L, err, base_dir)) return false;
      if (s == "distant") {
        Vec3 from(0, 0, 0), to(0, 0, 1);
        if (!get_point(lex, ps, "from", &from, err) || !get_point(lex, ps, "to", &to, err))
          return false;
        Vec3 w = state_.ctm.vector(from - to);
        if (!(length(w) > 0)) { *err = at(lex, line) + "distant light: from == to"; return false; }
        light.type = LightType::Distant;
        light.to_light = normalize(w);
      } else if (s == "infinite") {
        light.type = LightType::Infinite;
        std::string file;
        if (!get_string(lex, ps, "filename", &file, err)) return false;
        if (!file.empty())
          warn(lex, line, "infinite light: environment map \"" + file +
                              "\" not supported, rendered as constant L");
      } else {
        warn(lex, line, "LightSource \"" + Lexer::printable(s) + "\" not supported: skipped");
        return true;
      }
      light.L = light.L * sc;
      report_unused(lex, ps, "LightSource \"" + s + "\"");
      scene_->lights.push_back(light);
      return true;
    }
    if (d == "MakeNamedMedium") {
      MediumDesc m;
      if (!string_arg(lex, t, line, &m.name, err, "MakeNamedMedium")) return false;
      if (!params(lex, t, &ps, err)) return false;
      m.where = at(lex, line);
      m.render_from_medium = state_.ctm;
      std::string type;
      if (!get_string(lex, ps, "type", &type, err)) return false;
      if (type == "cloud") m.type = MediumType::Cloud;
      else if (type == "nanovdb") m.type = MediumType::Vdb;
      else if (type == "uniformgrid") m.type = MediumType::UniformGrid;
      else if (type == "homogeneous") m.type = MediumType::Homogeneous;
      else {
        *err = at(lex, line) + "medium type \"" + Lexer::printable(type) +
               "\" not supported (cloud, nanovdb, uniformgrid, homogeneous)";
        return false;
      }
      if (!get_color(lex, ps, "sigma_a", false, &m.sigma_a, err, base_dir) ||
          !get_color(lex, ps, "sigma_s", false, &m.sigma_s, err, base_dir) ||
          !get_float(lex, ps, "scale", &m.scale, err) || !get_float(lex, ps, "g", &m.g, err))
        return false;
      if (!(m.g > -1 && m.g < 1) || !(m.scale >= 0)) {
        *err = at(lex, line) + "need -1 < g < 1 and scale >= 0";
        return false;
      }
      if (m.type == MediumType::Cloud || m.type == MediumType::UniformGrid) {
        if (!get_point(lex, ps, "p0", &m.p0, err) || !get_point(lex, ps, "p1", &m.p1, err))
          return false;
        for (int k = 0; k < 3; ++k)
          if (!(m.p1[k] > m.p0[k])) { *err = at(lex, line) + "need p0 < p1"; return false; }
      }
      if (m.type == MediumType::Cloud) {
        if (!get_float(lex, ps, "density", &m.density, err) ||
            !get_float(lex, ps, "wispiness", &m.wispiness, err) ||
            !get_float(lex, ps, "frequency", &m.frequency, err))
          return false;
      } else if (m.type == MediumType::Homogeneous) {
        m.density = 1.0f;  // sigma_a, sigma_s carry the value
        m.p0 = Vec3(-1e30f, -1e30f, -1e30f);
        m.p1 = Vec3(1e30f, 1e30f, 1e30f);
      } else if (m.type == MediumType::Vdb) {
        if (!get_string(lex, ps, "filename", &m.filename, err) ||
            !get_string(lex, ps, "gridname", &m.gridname, err))
          return false;
        if (m.filename.empty()) {
          *err = at(lex, line) + "\"nanovdb\" medium needs \"string filename\"";
          return false;
        }
        if (m.filename[0] != '/') m.filename = base_dir + "/" + m.filename;
      } else {
        if (!get_int(lex, ps, "nx", &m.nx, err, 1, 4096) ||
            !get_int(lex, ps, "ny", &m.ny, err, 1, 4096) ||
            !get_int(lex, ps, "nz", &m.nz, err, 1, 4096))
          return false;
        Param *dp = find(ps, "density");
        size_t want = size_t(m.nx) * size_t(m.ny) * size_t(m.nz);
        if (!dp || dp->type != "float" || dp->numbers.size() != want) {
          *err = at(lex, line) + "\"uniformgrid\" needs \"float density\" with nx*ny*nz = " +
                 std::to_string(want) + " values";
          return false;
        }
        for (double v : dp->numbers) {
          if (!(v >= 0)) { *err = at(lex, line) + "densities must be >= 0"; return false; }
          m.grid.push_back(float(v));
        }
      }
      report_unused(lex, ps, "MakeNamedMedium \"" + m.name + "\"");
      for (MediumDesc &old : scene_->media)
        if (old.name == m.name) {
          warn(lex, line, "medium \"" + m.name + "\" redefined (the new one is used)");
          old = m;
          return true;
        }
      scene_->media.push_back(std::move(m));
      return true;
    }
    if (d == "MediumInterface") {
      if (!string_arg(lex, t, line, &state_.inside, err, "MediumInterface")) return false;
      state_.outside = state_.inside;
      if (t.kind == Tok::String) {  // the second name is optional
        state_.outside = t.text;
        if (!lex.next(&t, err)) return false;
      }
      if (!world_ && !state_.outside.empty())
        warn(lex, line, "camera medium \"" + state_.outside +
                            "\": the camera's medium follows from the boundary shape");
      return true;
    }
    if (d == "Material") {
      if (!string_arg(lex, t, line, &state_.material, err, "Material")) return false;
      if (!params(lex, t, &ps, err)) return false;
      if (state_.material != "interface")
        warn(lex, line, "Material \"" + state_.material + "\": surfaces are not rendered");
      return true;
    }
    if (d == "Shape") {
      if (!string_arg(lex, t, line, &s, err, "Shape")) return false;
      if (!params(lex, t, &ps, err)) return false;
      if (state_.inside.empty() || state_.material != "interface") {
        warn(lex, line, "Shape \"" + Lexer::printable(s) +
                            "\" without MediumInterface + Material \"interface\": "
                            "surfaces are not rendered, skipped");
        return true;
      }
      if (scene_->boundary.type != BoundaryType::None) {
        *err = at(lex, line) + "a second medium boundary: only one medium is supported";
        return false;
      }
      Boundary b;
      b.render_from_object = state_.ctm;
      b.medium = state_.inside;
      b.where = at(lex, line);
      if (s == "sphere") {
        b.type = BoundaryType::Sphere;
        if (!get_float(lex, ps, "radius", &b.radius, err)) return false;
        if (!(b.radius > 0)) { *err = at(lex, line) + "sphere radius must be > 0"; return false; }
        for (const char *partial : {"zmin", "zmax", "phimax"})
          if (find(ps, partial)) {
            *err = at(lex, line) + "partial spheres (\"" + partial + "\") are not supported";
            return false;
          }
      } else if (s == "trianglemesh") {
        Param *P = find(ps, "P");
        find(ps, "indices"); find(ps, "N"); find(ps, "uv");
        if (!P || P->numbers.size() < 24 || P->numbers.size() % 3) {
          *err = at(lex, line) + "trianglemesh needs \"point3 P\" (a box: 8+ vertices)";
          return false;
        }
        Vec3 lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
        for (size_t i = 0; i < P->numbers.size(); i += 3)
          for (int k = 0; k < 3; ++k) {
            lo[k] = std::fmin(lo[k], float(P->numbers[i + size_t(k)]));
            hi[k] = std::fmax(hi[k], float(P->numbers[i + size_t(k)]));
          }
        for (int k = 0; k < 3; ++k)
          if (!(hi[k] > lo[k])) { *err = at(lex, line) + "trianglemesh box is flat"; return false; }
        // Every vertex must be a corner of the bounding box.
        for (size_t i = 0; i < P->numbers.size(); i += 3)
          for (int k = 0; k < 3; ++k) {
            float v = float(P->numbers[i + size_t(k)]);
            float tol = 1e-4f * (hi[k] - lo[k]);
            if (std::fabs(v - lo[k]) > tol && std::fabs(v - hi[k]) > tol) {
              *err = at(lex, line) + "trianglemesh is not an axis-aligned box "
                                     "(the only mesh accepted as a medium boundary)";
              return false;
            }
          }
        b.type = BoundaryType::Box;
        b.lo = lo;
        b.hi = hi;
      } else {
        *err = at(lex, line) + "Shape \"" + Lexer::printable(s) +
               "\" as a medium boundary is not supported (sphere or a trianglemesh box)";
        return false;
      }
      report_unused(lex, ps, "Shape \"" + s + "\"");
      scene_->boundary = b;
      return true;
    }
    // Anything else: known pbrt-v4 directives that do not matter here, or
    // unknown names (typos included): skipped with a warning.
    warn(lex, line, "directive '" + Lexer::printable(d) + "' not supported: skipped");
    return skip_args(lex, t, err);
  }

  Scene *scene_;
  bool allow_include_;
  bool world_ = false;
  State state_;
  std::vector<State> stack_;
};

}  // namespace

bool parse_scene_buffer(const char *data, size_t size, const std::string &name,
                        const std::string &base_dir, bool allow_include, Scene *scene,
                        std::string *err) {
  *scene = Scene();
  Parser p(scene, allow_include);
  if (!data && size) { *err = name + ": NULL data"; return false; }
  return p.parse(data ? data : "", size, name, base_dir, err, 0) && p.finish(err);
}

bool parse_scene_file(const std::string &path, Scene *scene, std::string *err) {
  std::ifstream f(path, std::ios::binary);
  if (!f) { *err = path + ": cannot open"; return false; }
  std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::string dir = path.find('/') == std::string::npos ? "." : path.substr(0, path.rfind('/'));
  return parse_scene_buffer(data.data(), data.size(), path, dir, true, scene, err);
}

bool validate_scene(const Scene &scene, std::string *err) {
  if (scene.boundary.type == BoundaryType::None) {
    *err = "the scene has no medium boundary (a Shape \"sphere\" or box with "
           "MediumInterface and Material \"interface\")";
    return false;
  }
  bool found = false;
  for (const MediumDesc &m : scene.media) found = found || m.name == scene.boundary.medium;
  if (!found) {
    *err = scene.boundary.where + "MediumInterface names medium \"" + scene.boundary.medium +
           "\", which is not defined";
    return false;
  }
  if (scene.lights.empty()) {
    *err = "the scene has no light (LightSource \"distant\" or \"infinite\")";
    return false;
  }
  return true;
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
  std::string msg;
  bool ok = pntr::parse_scene_buffer(data, size, "<buffer>", ".", false, &scene, &msg);
  if (ok && !pntr::validate_scene(scene, &msg)) {
    if (msg.rfind("<buffer>:", 0) != 0) msg = "<buffer>: " + msg;
    ok = false;
  }
  if (err && err_size) std::snprintf(err, err_size, "%s", ok ? "" : msg.c_str());
  return ok ? 0 : 1;
}
