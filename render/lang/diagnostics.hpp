// Source text and diagnostics for the scene language's front end.
//
// Every user error from the lexer, the parser and the checker is an lf::Error whose message is a
// diagnostic in one form (the one Scene::diagnostic documents):
//
//   FILE:LINE:COL: error: MESSAGE
//     the source line
//     ^~~~
//
// optionally followed by notes in the same form ("FILE:LINE:COL: note: ..."). Columns count
// characters (UTF-8 code points), not bytes, and the caret line copies the tabs of the source
// line so that the caret stands under the place whatever the terminal's tab width.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "ir.hpp"
#include "lf/scene.hpp"

namespace lf::lang {

// A scene's text with an index of its lines. It views text owned elsewhere (the Scene), which
// must outlive it.
class SourceText {
 public:
  SourceText(std::filesystem::path file, std::string_view text);

  const std::filesystem::path& file() const { return file_; }
  std::string_view text() const { return text_; }

  // Line `line` (1-based) without its line break; empty past the end.
  std::string_view line(int line) const;
  // The location from the start of `first` to the end of `last`. A SourceLoc underlines one line,
  // so when `last` is on a later line the span runs to the end of `first`'s line.
  SourceLoc span(const SourceLoc& first, const SourceLoc& last) const;
  // The source text under `loc` (one line at most), for messages that quote a form.
  std::string_view text_at(const SourceLoc& loc) const;

  // "FILE:LINE:COL: SEVERITY: MESSAGE" plus the line and the caret; "FILE: SEVERITY: MESSAGE"
  // when `loc` has no line. A line longer than kShownChars characters is shown as a window of
  // that many around the place, "..." where it is cut.
  static constexpr int kShownChars = 160;
  std::string format(const SourceLoc& loc, std::string_view severity,
                     std::string_view message) const;

  // Throw lf::Error with an error diagnostic, and optionally a note at a second place.
  [[noreturn]] void error(const SourceLoc& loc, const std::string& message) const;
  [[noreturn]] void error(const SourceLoc& loc, const std::string& message,
                          const SourceLoc& note_loc, const std::string& note) const;

 private:
  std::filesystem::path file_;
  std::string_view text_;
  std::vector<size_t> line_starts_;  // byte offset of each line's first character
};

// "LINE:COL", for messages that refer to a second place ("opened at 3:12").
std::string where(const SourceLoc& loc);

// `text` in single quotes, as messages quote names and forms: 'flower'.
std::string quote(std::string_view text);

// A param range as messages show it: "[0.5, 10]".
std::string format_range(double min, double max);

// A number as the shortest text that reads back to the same double ("0.175", "2", "1e-06").
std::string format_number(double value);

// The candidate closest to `name` by edit distance, when it is close enough to be a likely typo;
// empty otherwise.
std::string closest_name(std::string_view name, const std::vector<std::string>& candidates);

// Number of characters (UTF-8 code points) in `text`.
int count_chars(std::string_view text);

}  // namespace lf::lang
