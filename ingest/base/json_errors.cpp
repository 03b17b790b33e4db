// JSON parser messages in lfedit's words (see json_errors.hpp).
#include "json_errors.hpp"

#include <algorithm>

namespace lf {

namespace {

// "at line 7, column 15" of the byte offset `at` (0-based) in `text`.
std::string place(const std::string& text, size_t at) {
  const size_t line = 1 + size_t(std::count(text.begin(), text.begin() + long(at), '\n'));
  const size_t line_start = text.rfind('\n', at == 0 ? 0 : at - 1);
  const size_t column = line_start == std::string::npos || at == 0 ? at + 1 : at - line_start;
  return "at line " + std::to_string(line) + ", column " + std::to_string(column);
}

// The non-JSON number a hand-edited file may hold (NaN, Infinity, -inf, ...) starting at or
// just before the parser's last byte, or "".
std::string non_finite_word(const std::string& text, size_t byte, size_t* start) {
  static const char* const words[] = {"-Infinity", "Infinity", "-inf", "inf",
                                      "NaN",       "nan",      "-NaN", "-nan"};
  // The parser stops on the word's first letter, or on the letter after its sign: the sign
  // first, so that -Infinity is not taken for Infinity.
  for (size_t back : {size_t(1), size_t(0)}) {
    if (back + 1 > byte) continue;
    const size_t at = byte - 1 - back;
    for (const char* w : words) {
      const std::string word(w);
      if (text.compare(at, word.size(), word) != 0) continue;
      *start = at;
      return word;
    }
  }
  return "";
}

}  // namespace

std::string json_error_text(const std::string& text, const std::string& what, size_t byte) {
  std::string why = what;
  if (const size_t close = why.find("] ");
      why.rfind("[json.exception", 0) == 0 && close != std::string::npos)
    why = why.substr(close + 2);
  // "number overflow parsing '1e999'": no position; the first occurrence of the number is it.
  const std::string overflow = "number overflow parsing '";
  if (why.rfind(overflow, 0) == 0 && why.size() > overflow.size() + 1 && why.back() == '\'') {
    const std::string number = why.substr(overflow.size(), why.size() - overflow.size() - 1);
    const size_t at = text.find(number);
    const std::string what_is =
        "the number " + number + " does not fit a double (JSON numbers must be finite)";
    if (at == std::string::npos) return what_is;
    return place(text, at) + ": " + what_is;
  }
  // A hand-edited NaN or Infinity, which JSON does not have: said so, at its place, instead of
  // the parser's "invalid literal".
  size_t start = 0;
  if (byte > 0 && byte <= text.size() && why.rfind("parse error", 0) == 0) {
    if (const std::string word = non_finite_word(text, byte, &start); !word.empty())
      return place(text, start) + ": " + word +
             " is not a JSON number (JSON numbers must be finite; write a finite value)";
  }
  // A file cut short (a half-copied or half-written manifest): said in words, with its place.
  if (why.find("unexpected end of input") != std::string::npos && byte > 0 &&
      byte <= text.size() + 1)
    return "at byte " + std::to_string(byte) + " (" + place(text, byte - 1).substr(3) +
           "): the file ends before its JSON is complete (is it cut short?)";
  return "at byte " + std::to_string(byte) + ": " + why;
}

}  // namespace lf
