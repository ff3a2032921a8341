/* SPDX-License-Identifier: Apache-2.0 */
// scene_lexer.h — the tokens of pnt-render's pbrt-v4 subset: words,
// quoted strings, numbers (must fit a float), brackets; '#' comments.
// Malformed input is an error "file:line: ...". Private to the parser.
#ifndef PNT_RENDER_SCENE_LEXER_H
#define PNT_RENDER_SCENE_LEXER_H

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

namespace pntr {
namespace scene_detail {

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

}  // namespace scene_detail
}  // namespace pntr

#endif
