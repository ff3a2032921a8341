/* SPDX-License-Identifier: Apache-2.0 */
// scene_params.h — a directive's parameter list ("type name" value ...) and
// typed access to it, with the checks and "file:line: ..." messages of the
// scene format. Spectral values (rgb, spectrum, blackbody) reduce to RGB.
// Private to the scene parser.
#ifndef PNT_RENDER_SCENE_PARAMS_H
#define PNT_RENDER_SCENE_PARAMS_H

#include "scene.h"
#include "scene_lexer.h"

#include <string>
#include <vector>

namespace pntr {
namespace scene_detail {

struct Param {
  std::string type, name;
  std::vector<double> numbers;
  std::vector<std::string> strings;
  int line = 0;
  bool used = false;
};

// Where parameter values may come from besides the scene text.
struct ParamFiles {
  bool allowed = false;  // spectrum files (off when fuzzing)
  std::string base_dir;  // relative file names start here
  uint64_t max_bytes = 0;
};

class Params {
 public:
  Params(const Lexer &lex, std::vector<std::string> *warnings, const ParamFiles &files)
      : lex_(lex), warnings_(warnings), files_(files) {}

  // Reads "type name" value pairs until the next directive (t holds it).
  bool read(Lexer &lex, Token &t, std::string *err);

  // The parameter called name (marked used), or nullptr.
  Param *find(const char *name);
  // Each getter leaves *v alone when the parameter is absent; false with
  // *err when it is present but of the wrong type, count or range.
  bool get_float(const char *name, float *v, std::string *err);
  bool get_int(const char *name, int *v, std::string *err, int lo, int hi);
  bool get_point(const char *name, Vec3 *v, std::string *err);
  bool get_string(const char *name, std::string *v, std::string *err);
  // rgb / spectrum / blackbody / float -> RGB; illuminants are scaled to
  // luminance 1 as pbrt-v4 does. Values must be finite and >= 0.
  bool get_color(const char *name, bool illuminant, Rgb *v, std::string *err);
  // Warns about every parameter no getter asked for.
  void report_unused(const std::string &what);

  std::string at(int line) const;

 private:
  bool read_value_list(Lexer &lex, Token &t, Param *p, std::string *err);
  bool spectrum_color(const Param &p, const std::string &pre, bool illuminant, Rgb *v,
                      std::string *err);

  const Lexer &lex_;
  std::vector<std::string> *warnings_;
  ParamFiles files_;
  std::vector<Param> ps_;
};

// A token for messages: 'word', string "...", number 1.5, '[' ...
std::string describe(const Token &t);

}  // namespace scene_detail
}  // namespace pntr

#endif
