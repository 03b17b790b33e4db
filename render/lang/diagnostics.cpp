#include "diagnostics.hpp"

#include <algorithm>
#include <charconv>
#include <sstream>

#include "lf/error.hpp"

namespace lf::lang {

namespace {

bool is_continuation_byte(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

// Byte offset in `line` of the character at 1-based `column` (the line's size past its end).
size_t byte_of_column(std::string_view line, int column) {
  int col = 1;
  for (size_t i = 0; i < line.size(); ++i) {
    if (is_continuation_byte(line[i])) continue;
    if (col == column) return i;
    ++col;
  }
  return line.size();
}

}  // namespace

int count_chars(std::string_view text) {
  int n = 0;
  for (char c : text)
    if (!is_continuation_byte(c)) ++n;
  return n;
}

SourceText::SourceText(std::filesystem::path file, std::string_view text)
    : file_(std::move(file)), text_(text) {
  line_starts_.push_back(0);
  for (size_t i = 0; i < text_.size(); ++i)
    if (text_[i] == '\n') line_starts_.push_back(i + 1);
}

std::string_view SourceText::line(int line) const {
  if (line < 1 || size_t(line) > line_starts_.size()) return {};
  size_t begin = line_starts_[size_t(line) - 1];
  size_t end = size_t(line) < line_starts_.size() ? line_starts_[size_t(line)] - 1 : text_.size();
  std::string_view s = text_.substr(begin, end - begin);
  if (!s.empty() && s.back() == '\r') s.remove_suffix(1);  // CRLF files
  return s;
}

SourceLoc SourceText::span(const SourceLoc& first, const SourceLoc& last) const {
  SourceLoc loc = first;
  if (last.line == first.line) {
    loc.length = std::max(1, last.column + last.length - first.column);
  } else {
    loc.length = std::max(1, count_chars(line(first.line)) - first.column + 1);
  }
  return loc;
}

std::string_view SourceText::text_at(const SourceLoc& loc) const {
  std::string_view l = line(loc.line);
  size_t begin = byte_of_column(l, loc.column);
  size_t end = byte_of_column(l, loc.column + loc.length);
  return l.substr(begin, end - begin);
}

std::string SourceText::format(const SourceLoc& loc, std::string_view severity,
                               std::string_view message) const {
  std::ostringstream s;
  s << file_.string() << ":";
  if (loc.line > 0) s << loc.line << ":" << loc.column << ":";
  s << " " << severity << ": " << message;
  if (loc.line <= 0) return s.str();

  const std::string_view whole = line(loc.line);
  // A long line (a generated scene, random bytes) shows a window of kShownChars characters
  // around the place, "..." marking what is cut, so that an error is a few lines whatever the
  // line's length.
  const int chars = count_chars(whole);
  int first = 1, last = chars;
  if (chars > kShownChars) {
    first = std::max(1, loc.column - kShownChars / 3);
    last = std::min(chars, first + kShownChars - 1);
    first = std::max(1, last - kShownChars + 1);
  }
  const size_t begin = byte_of_column(whole, first);
  const std::string_view l = whole.substr(begin, byte_of_column(whole, last + 1) - begin);
  const char* cut_before = first > 1 ? "..." : "";
  s << "\n  " << cut_before << l << (last < chars ? "..." : "") << "\n  "
    << std::string(std::char_traits<char>::length(cut_before), ' ');
  // The caret line: a tab where the source has one, a space for every other character, so the
  // caret lines up under any tab width.
  int col = first;
  for (size_t i = 0; i < l.size() && col < loc.column; ++i) {
    if (is_continuation_byte(l[i])) continue;
    s << (l[i] == '\t' ? '\t' : ' ');
    ++col;
  }
  for (; col < loc.column; ++col) s << ' ';  // a place just past the end of the line
  int room = last - loc.column + 1;          // characters from the caret to the shown end
  int length = std::max(1, std::min(loc.length, room));
  s << '^' << std::string(size_t(length - 1), '~');
  return s.str();
}

void SourceText::error(const SourceLoc& loc, const std::string& message) const {
  throw Error(format(loc, "error", message));
}

void SourceText::error(const SourceLoc& loc, const std::string& message, const SourceLoc& note_loc,
                       const std::string& note) const {
  throw Error(format(loc, "error", message) + "\n" + format(note_loc, "note", note));
}

std::string where(const SourceLoc& loc) {
  return std::to_string(loc.line) + ":" + std::to_string(loc.column);
}

std::string format_number(double value) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  LF_CHECK(ec == std::errc(), "to_chars of a double");
  return std::string(buf, end);
}

// Built by appending: GCC 12 misreports `"'" + std::string(...)` under -Werror=restrict.
std::string quote(std::string_view text) {
  std::string out = "'";
  out += text;
  out += '\'';
  return out;
}

std::string format_range(double min, double max) {
  std::string out = "[";
  out += format_number(min);
  out += ", ";
  out += format_number(max);
  out += ']';
  return out;
}

namespace {

size_t edit_distance(std::string_view a, std::string_view b) {
  // Levenshtein distance with one row of the table.
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string closest_name(std::string_view name, const std::vector<std::string>& candidates) {
  // One edit for short names, two for longer ones: further than that a suggestion is a guess.
  const size_t allowed = name.size() <= 4 ? 1 : 2;
  std::string best;
  size_t best_distance = allowed + 1;
  for (const auto& c : candidates) {
    if (c == name) continue;
    size_t d = edit_distance(name, c);
    if (d < best_distance && d < c.size()) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace lf::lang
