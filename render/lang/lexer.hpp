// The scene language's lexer: tokens on demand, plus raw capture of GLSL text.
//
// The lexer is pulled by the parser one token at a time rather than run over the whole file,
// because a `glsl` declaration's parameter list and body are not scene-language tokens: once
// the parser has read `glsl KIND NAME (`, it asks for the raw text up to the balancing `)`,
// and later up to the `}` that closes the body.
#pragma once

#include <string>
#include <string_view>

#include "diagnostics.hpp"
#include "lf/scene.hpp"

namespace lf::lang {

enum class TokenKind {
  End,
  Number,
  String,
  Identifier,
  // Punctuation.
  LParen,
  RParen,
  LBracket,
  RBracket,
  LBrace,
  RBrace,
  Comma,
  Colon,
  Equals,
  Plus,
  Minus,
  Star,
  Slash,
  // Keywords.
  KwLightfield,
  KwImage,
  KwPoint,
  KwVector,
  KwPlane,
  KwLens,
  KwTransform,
  KwWarp,
  KwNumber,
  KwParam,
  KwGlsl,
  KwRender,
  KwIn,
  KwAt,
  KwOver,
  KwOut,
  KwAtop,
  KwXor,
  KwSum,
};

bool is_keyword(TokenKind kind);

struct Token {
  TokenKind kind = TokenKind::End;
  std::string_view spelling;  // the token as written (a string with its quotes)
  std::string value;          // String: the contents with escapes decoded
  double number = 0.0;        // Number: its value
  SourceLoc loc;              // the token's characters (End: just past the last one)
  size_t offset = 0;          // byte offset of its first character
};

// How a token is named in "found ..." messages: "'over'", "the end of the file".
std::string describe(const Token& token);

// GLSL text captured verbatim between a bracket and its balancing partner.
struct RawText {
  std::string_view text;
  SourceLoc loc;  // the first character after the opening bracket
  // The closing bracket.
  TokenKind close_kind = TokenKind::End;
  SourceLoc close_loc;
  size_t close_offset = 0;
};

class Lexer {
 public:
  explicit Lexer(const SourceText& source);

  // The next token, skipping whitespace and `#` comments. Malformed input (an unterminated
  // string, a stray character, a bad number) throws lf::Error at its place.
  Token next();

  // Moves to just after `token`, a token this lexer returned, forgetting anything scanned beyond
  // it (the parser's lookahead).
  void seek_past(const Token& token);

  // Reads raw GLSL from the current position up to the `close` character that balances an
  // already-consumed `open` ('(' and ')', or '{' and '}'), skipping `//` and `/* */` comments
  // (brackets in them do not count), and leaves the lexer just after it. Returns false at the end
  // of the file without a balance.
  bool read_balanced(char open, char close, RawText* raw);

 private:
  char peek(size_t ahead = 0) const;
  void advance();  // past one byte, keeping line and column
  SourceLoc here() const { return SourceLoc{line_, column_, 1}; }
  void skip_space_and_comments();
  Token lex_number();
  Token lex_string();
  Token lex_word();
  Token make(TokenKind kind, size_t begin, const SourceLoc& start) const;
  [[noreturn]] void stray_character();

  const SourceText& source_;
  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

}  // namespace lf::lang
