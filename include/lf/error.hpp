// Errors in lfedit come in two kinds:
//  - lf::Error: the user's input is wrong (a file, a scene, an option). The message names
//    the place (file, field, line and column where there is one) and what was expected.
//    Commands catch it, print it and exit non-zero.
//  - LF_CHECK: an invariant of lfedit itself is broken. It throws lf::InternalError with the
//    source location; that is a bug in lfedit, never the user's fault.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace lf {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] inline void internal_error(const char* file, int line, const std::string& what) {
  std::ostringstream s;
  s << "internal error at " << file << ":" << line << ": " << what << " (this is a bug in lfedit)";
  throw InternalError(s.str());
}

}  // namespace lf

#define LF_CHECK(cond, what)                                       \
  do {                                                             \
    if (!(cond)) ::lf::internal_error(__FILE__, __LINE__, (what)); \
  } while (0)
