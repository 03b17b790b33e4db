// What a JSON parser's exception says, in lfedit's words (lf_base_private): the tag the parser
// puts first is dropped, and a number too large for a double (1e999, which the parser refuses
// with no position) is found in the text so that the message says where it is.
#pragma once

#include <string>

namespace lf {

// `text` is the whole file, `what` the exception's what(), `byte` its byte offset (0 when the
// exception gives none). Returns e.g. "at line 7, column 15: the number 1e999 does not fit a
// double (JSON numbers must be finite)" or "at byte 12: parse error at line 1, column 12: ...".
std::string json_error_text(const std::string& text, const std::string& what, size_t byte);

}  // namespace lf
