// SPDX-License-Identifier: Apache-2.0
// scene_params.cpp — see scene_params.h.
#include "scene_params.h"

#include "text_file.h"

#include <cmath>
#include <sstream>

namespace pntr {
namespace scene_detail {

namespace {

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

// "wavelength value" pairs from a file (through the file guards).
bool read_spd_file(const std::string &path, uint64_t max_bytes, std::vector<double> *l,
                   std::vector<double> *v) {
  std::string text;
  if (read_regular_file(path, max_bytes, &text) != PNT_OK) return false;
  std::istringstream f(text);
  double a, b;
  while (f >> a >> b) {
    l->push_back(a);
    v->push_back(b);
  }
  return !l->empty();
}

bool known_type(const std::string &type) {
  static const char *known[] = {"integer", "float",    "point2",    "vector2", "point3",
                                "vector3", "normal3",  "point",     "vector",  "normal",
                                "rgb",     "spectrum", "blackbody", "bool",    "string",
                                "texture", "color"};
  for (const char *k : known)
    if (type == k) return true;
  return false;
}

}  // namespace

std::string describe(const Token &t) {
  switch (t.kind) {
    case Tok::Word: return "'" + t.text + "'";
    case Tok::String: return "string \"" + Lexer::printable(t.text) + "\"";
    case Tok::Number: return "number " + t.text;
    case Tok::LBracket: return "'['";
    case Tok::RBracket: return "']'";
    default: return "end of file";
  }
}

std::string Params::at(int line) const { return lex_.file() + ":" + std::to_string(line) + ": "; }

// One value or a bracketed list of values of parameter p.
bool Params::read_value_list(Lexer &lex, Token &t, Param *p, std::string *err) {
  if (!lex.next(&t, err)) return false;
  bool bracket = t.kind == Tok::LBracket;
  if (bracket && !lex.next(&t, err)) return false;
  do {
    if (t.kind == Tok::Number) p->numbers.push_back(t.number);
    else if (t.kind == Tok::String) p->strings.push_back(t.text);
    else if (t.kind == Tok::Word && (t.text == "true" || t.text == "false"))
      p->strings.push_back(t.text);
    else if (bracket && t.kind == Tok::RBracket) break;
    else if (bracket && t.kind == Tok::End) {
      *err = at(p->line) + "unterminated '[' in parameter \"" + p->name + "\"";
      return false;
    } else {
      *err = at(p->line) + "parameter \"" + p->type + " " + p->name + "\" has no value (found " +
             describe(t) + ")";
      return false;
    }
    if (!lex.next(&t, err)) return false;
  } while (bracket);
  if (bracket) {
    if (t.kind != Tok::RBracket) {
      *err = at(p->line) + "unterminated '[' in parameter \"" + p->name + "\"";
      return false;
    }
    if (!lex.next(&t, err)) return false;
  }
  return true;
}

bool Params::read(Lexer &lex, Token &t, std::string *err) {
  ps_.clear();
  while (t.kind == Tok::String) {
    Param p;
    p.line = t.line;
    std::istringstream decl(t.text);
    std::string extra;
    if (!(decl >> p.type >> p.name) || (decl >> extra)) {
      *err = at(t.line) + "parameter \"" + Lexer::printable(t.text) +
             "\" is not of the form \"type name\"";
      return false;
    }
    if (!known_type(p.type)) {
      *err = at(t.line) + "unknown parameter type '" + Lexer::printable(p.type) + "'";
      return false;
    }
    if (!read_value_list(lex, t, &p, err)) return false;
    if (!p.numbers.empty() && !p.strings.empty()) {
      *err = at(p.line) + "parameter \"" + p.name + "\" mixes numbers and strings";
      return false;
    }
    ps_.push_back(std::move(p));
  }
  return true;
}

Param *Params::find(const char *name) {
  for (Param &p : ps_)
    if (p.name == name) {
      p.used = true;
      return &p;
    }
  return nullptr;
}

bool Params::get_float(const char *name, float *v, std::string *err) {
  Param *p = find(name);
  if (!p) return true;
  if ((p->type != "float" && p->type != "integer") || p->numbers.size() != 1) {
    *err = at(p->line) + "\"" + name + "\" must be one float";
    return false;
  }
  *v = float(p->numbers[0]);
  return true;
}

bool Params::get_int(const char *name, int *v, std::string *err, int lo, int hi) {
  Param *p = find(name);
  if (!p) return true;
  if (p->type != "integer" || p->numbers.size() != 1 ||
      p->numbers[0] != std::floor(p->numbers[0]) || p->numbers[0] < lo || p->numbers[0] > hi) {
    *err = at(p->line) + "\"" + name + "\" must be one integer in [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]";
    return false;
  }
  *v = int(p->numbers[0]);
  return true;
}

bool Params::get_point(const char *name, Vec3 *v, std::string *err) {
  Param *p = find(name);
  if (!p) return true;
  static const char *kinds[] = {"point3", "point", "vector3", "vector", "normal", "normal3"};
  bool kind_ok = false;
  for (const char *k : kinds) kind_ok = kind_ok || p->type == k;
  if (p->numbers.size() != 3 || !kind_ok) {
    *err = at(p->line) + "\"" + name + "\" must be a point3 of 3 numbers";
    return false;
  }
  *v = Vec3(float(p->numbers[0]), float(p->numbers[1]), float(p->numbers[2]));
  return true;
}

bool Params::get_string(const char *name, std::string *v, std::string *err) {
  Param *p = find(name);
  if (!p) return true;
  if ((p->type != "string" && p->type != "texture") || p->strings.size() != 1) {
    *err = at(p->line) + "\"" + name + "\" must be one string";
    return false;
  }
  *v = p->strings[0];
  return true;
}

// "spectrum": a named illuminant, a file of pairs, or inline pairs.
bool Params::spectrum_color(const Param &p, const std::string &pre, bool illuminant, Rgb *v,
                            std::string *err) {
  std::vector<double> l, val;
  if (!p.strings.empty()) {
    const std::string &s = p.strings[0];
    if (s.rfind("stdillum-", 0) == 0 || s == "illum-acesD60") {
      *v = Rgb(1.0f);  // a white illuminant, normalised to 1 nit
      warnings_->push_back(at(p.line) + "named spectrum \"" + s +
                           "\" reduced to white RGB (1,1,1)");
      return true;
    }
    std::string path = (!s.empty() && s[0] == '/') ? s : files_.base_dir + "/" + s;
    if (!files_.allowed || !read_spd_file(path, files_.max_bytes, &l, &val)) {
      *err = pre + "unknown named spectrum or unreadable file \"" + Lexer::printable(s) + "\"";
      return false;
    }
  } else {
    if (p.numbers.size() < 2 || p.numbers.size() % 2) {
      *err = pre + "needs (wavelength value) pairs";
      return false;
    }
    for (size_t i = 0; i < p.numbers.size(); i += 2) {
      l.push_back(p.numbers[i]);
      val.push_back(p.numbers[i + 1]);
    }
  }
  for (size_t i = 1; i < l.size(); ++i)
    if (!(l[i] > l[i - 1])) {
      *err = pre + "wavelengths must increase";
      return false;
    }
  *v = band_average(l, val);
  if (illuminant) *v = normalize_luminance(*v);
  return true;
}

bool Params::get_color(const char *name, bool illuminant, Rgb *v, std::string *err) {
  Param *p = find(name);
  if (!p) return true;
  std::string pre = at(p->line) + "\"" + p->type + " " + name + "\": ";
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
    if (!spectrum_color(*p, pre, illuminant, v, err)) return false;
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

void Params::report_unused(const std::string &what) {
  for (const Param &p : ps_)
    if (!p.used)
      warnings_->push_back(at(p.line) + what + ": parameter \"" + p.type + " " + p.name +
                           "\" ignored");
}

}  // namespace scene_detail
}  // namespace pntr
