// JSON parser messages in lfedit's words (see json_errors.hpp).
#include "json_errors.hpp"

#include <algorithm>

namespace lf {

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
    const size_t line = 1 + size_t(std::count(text.begin(), text.begin() + long(at), '\n'));
    const size_t line_start = text.rfind('\n', at == 0 ? 0 : at - 1);
    const size_t column = line_start == std::string::npos || at == 0 ? at + 1 : at - line_start;
    return "at line " + std::to_string(line) + ", column " + std::to_string(column) + ": " +
           what_is;
  }
  return "at byte " + std::to_string(byte) + ": " + why;
}

}  // namespace lf
