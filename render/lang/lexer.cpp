#include "lexer.hpp"

#include <charconv>
#include <cstdio>
#include <map>

#include "lf/error.hpp"

namespace lf::lang {

namespace {

const std::map<std::string_view, TokenKind>& keywords() {
  static const std::map<std::string_view, TokenKind> table = {
      {"lightfield", TokenKind::KwLightfield},
      {"image", TokenKind::KwImage},
      {"point", TokenKind::KwPoint},
      {"vector", TokenKind::KwVector},
      {"plane", TokenKind::KwPlane},
      {"lens", TokenKind::KwLens},
      {"transform", TokenKind::KwTransform},
      {"warp", TokenKind::KwWarp},
      {"number", TokenKind::KwNumber},
      {"param", TokenKind::KwParam},
      {"glsl", TokenKind::KwGlsl},
      {"render", TokenKind::KwRender},
      {"in", TokenKind::KwIn},
      {"at", TokenKind::KwAt},
      {"over", TokenKind::KwOver},
      {"out", TokenKind::KwOut},
      {"atop", TokenKind::KwAtop},
      {"xor", TokenKind::KwXor},
      {"sum", TokenKind::KwSum},
  };
  return table;
}

constexpr std::pair<char, TokenKind> kPunctuation[] = {
    {'(', TokenKind::LParen},   {')', TokenKind::RParen}, {'[', TokenKind::LBracket},
    {']', TokenKind::RBracket}, {'{', TokenKind::LBrace}, {'}', TokenKind::RBrace},
    {',', TokenKind::Comma},    {':', TokenKind::Colon},  {'=', TokenKind::Equals},
    {'+', TokenKind::Plus},     {'-', TokenKind::Minus},  {'*', TokenKind::Star},
    {'/', TokenKind::Slash},
};

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_word_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_word_char(char c) { return is_word_start(c) || is_digit(c); }

// The code point starting at `s[0]` and its length in bytes (1 for a malformed sequence).
std::pair<unsigned, size_t> decode_utf8(std::string_view s) {
  const auto byte = [&](size_t i) { return static_cast<unsigned char>(s[i]); };
  unsigned c = byte(0);
  size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 1;
  if (n == 1 || n > s.size()) return {c, 1};
  unsigned cp = c & (0x7F >> n);
  for (size_t i = 1; i < n; ++i) {
    if ((byte(i) & 0xC0) != 0x80) return {c, 1};
    cp = (cp << 6) | (byte(i) & 0x3F);
  }
  return {cp, n};
}

}  // namespace

bool is_keyword(TokenKind kind) { return kind >= TokenKind::KwLightfield; }

std::string describe(const Token& token) {
  switch (token.kind) {
    case TokenKind::End:
      return "the end of the file";
    case TokenKind::String:
      return "the string " + std::string(token.spelling);
    default:
      return quote(token.spelling);
  }
}

Lexer::Lexer(const SourceText& source) : source_(source), text_(source.text()) {}

char Lexer::peek(size_t ahead) const {
  return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
}

void Lexer::advance() {
  char c = text_[pos_++];
  if (c == '\n') {
    ++line_;
    column_ = 1;
  } else if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) {
    ++column_;  // continuation bytes belong to the character already counted
  }
}

void Lexer::skip_space_and_comments() {
  while (pos_ < text_.size()) {
    char c = peek();
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
      advance();
    } else if (c == '#') {
      while (pos_ < text_.size() && peek() != '\n') advance();
    } else {
      break;
    }
  }
}

Token Lexer::make(TokenKind kind, size_t begin, const SourceLoc& start) const {
  Token t;
  t.kind = kind;
  t.spelling = text_.substr(begin, pos_ - begin);
  t.loc = start;
  t.loc.length = column_ - start.column;  // tokens never span lines
  t.offset = begin;
  return t;
}

Token Lexer::next() {
  skip_space_and_comments();
  const SourceLoc start = here();
  const size_t begin = pos_;
  if (pos_ >= text_.size()) return make(TokenKind::End, begin, start);

  char c = peek();
  if (is_digit(c) || (c == '.' && is_digit(peek(1)))) return lex_number();
  if (c == '"') return lex_string();
  if (is_word_start(c)) return lex_word();

  for (const auto& [spelling, kind] : kPunctuation) {
    if (c != spelling) continue;
    advance();
    return make(kind, begin, start);
  }
  stray_character();
}

Token Lexer::lex_number() {
  const SourceLoc start = here();
  const size_t begin = pos_;
  while (is_digit(peek())) advance();
  if (peek() == '.') {
    advance();
    while (is_digit(peek())) advance();
  }
  if (peek() == 'e' || peek() == 'E') {
    size_t sign = (peek(1) == '+' || peek(1) == '-') ? 1 : 0;
    if (is_digit(peek(1 + sign))) {
      for (size_t i = 0; i < 1 + sign; ++i) advance();
      while (is_digit(peek())) advance();
    }
  }
  // A number runs straight into a letter or a second '.' ("2x", "1.2.3", "1e"): one malformed
  // token, reported whole, rather than a number followed by a puzzling name.
  if (is_word_char(peek()) || peek() == '.') {
    while (is_word_char(peek()) || peek() == '.') advance();
    Token bad = make(TokenKind::Number, begin, start);
    source_.error(bad.loc, "malformed number '" + std::string(bad.spelling) + "'");
  }
  Token t = make(TokenKind::Number, begin, start);
  auto [end, ec] = std::from_chars(t.spelling.data(), t.spelling.data() + t.spelling.size(),
                                   t.number, std::chars_format::general);
  if (ec == std::errc::result_out_of_range)
    source_.error(t.loc, "number '" + std::string(t.spelling) + "' is out of range");
  LF_CHECK(ec == std::errc() && end == t.spelling.data() + t.spelling.size(),
           "the number pattern and from_chars disagree on '" + std::string(t.spelling) + "'");
  return t;
}

Token Lexer::lex_string() {
  const SourceLoc start = here();
  const size_t begin = pos_;
  std::string value;
  advance();  // the opening quote
  for (;;) {
    char c = peek();
    if (pos_ >= text_.size() || c == '\n' || (c == '\\' && (peek(1) == '\n' || peek(1) == '\0'))) {
      SourceLoc loc = start;  // underline from the opening quote to the end of the line
      loc.length = std::max(1, count_chars(source_.line(start.line)) - start.column + 1);
      source_.error(loc, "unterminated string: expected a closing '\"' before the end of the line");
    }
    if (c == '"') break;
    if (c == '\\') {
      char escaped = peek(1);
      if (escaped != '"' && escaped != '\\') {
        SourceLoc loc = here();
        loc.length = 2;
        size_t n = decode_utf8(text_.substr(pos_ + 1)).second;
        source_.error(loc, "unknown escape '\\" + std::string(text_.substr(pos_ + 1, n)) +
                               "' in a string: only \\\" and \\\\ are allowed");
      }
      advance();
      c = escaped;
    }
    value += c;
    advance();
  }
  advance();  // the closing quote
  Token t = make(TokenKind::String, begin, start);
  t.value = std::move(value);
  return t;
}

Token Lexer::lex_word() {
  const SourceLoc start = here();
  const size_t begin = pos_;
  while (is_word_char(peek())) advance();
  Token t = make(TokenKind::Identifier, begin, start);
  auto kw = keywords().find(t.spelling);
  if (kw != keywords().end()) t.kind = kw->second;
  return t;
}

void Lexer::stray_character() {
  auto [cp, n] = decode_utf8(text_.substr(pos_));
  std::string what;
  if (cp >= 0x20 && cp != 0x7F) {
    what = quote(text_.substr(pos_, n));
  }
  if (cp >= 0x80 || what.empty()) {
    char code[16];
    std::snprintf(code, sizeof code, "U+%04X", cp);
    what += what.empty() ? code : std::string(" (") + code + ")";
  }
  std::string message = "unexpected character " + what;
  if (cp == ';') message += " (the language has no ';': statements simply follow each other)";
  source_.error(here(), message);
}

void Lexer::seek_past(const Token& token) {
  pos_ = token.offset + token.spelling.size();
  line_ = token.loc.line;
  column_ = token.loc.column + token.loc.length;
}

bool Lexer::read_balanced(char open, char close, RawText* raw) {
  LF_CHECK((open == '(' && close == ')') || (open == '{' && close == '}'),
           "read_balanced() takes () or {}");
  raw->loc = here();
  const size_t begin = pos_;
  int depth = 1;
  while (pos_ < text_.size()) {
    char c = peek();
    if (c == '/' && peek(1) == '/') {
      while (pos_ < text_.size() && peek() != '\n') advance();
    } else if (c == '/' && peek(1) == '*') {
      SourceLoc comment = here();
      comment.length = 2;
      advance();
      advance();
      while (pos_ < text_.size() && !(peek() == '*' && peek(1) == '/')) advance();
      if (pos_ >= text_.size()) source_.error(comment, "unterminated '/*' comment in GLSL code");
      advance();
      advance();
    } else {
      if (c == open) ++depth;
      if (c == close && --depth == 0) {
        raw->text = text_.substr(begin, pos_ - begin);
        raw->close_kind = close == ')' ? TokenKind::RParen : TokenKind::RBrace;
        raw->close_loc = here();
        raw->close_offset = pos_;
        advance();
        return true;
      }
      advance();
    }
  }
  return false;
}

}  // namespace lf::lang
