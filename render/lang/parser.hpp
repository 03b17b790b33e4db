// The scene language's parser: tokens to a syntax tree (render/lang/LANGUAGE.md, "Statements").
//
// A scene is a sequence of statements, each starting with a keyword: a type keyword
// (`lightfield image point vector plane lens transform warp number`), `param`, `glsl` or
// `render`. Statements need no separator, and an expression may run over several lines: it ends
// at the first token that cannot continue it, and that token must start the next statement.
// Because no statement starts with an operator or a bracket, this is never ambiguous.
//
// Precedence, tightest first: calls and other primaries; unary `-`; `* /`; `+ -`; `at` (left
// associative); `over in out atop xor` (one level, right associative). The body of
// `sum(i in lens) body` is a whole expression, so it reaches as far right as it can.
#pragma once

#include "diagnostics.hpp"
#include "syntax.hpp"

namespace lf::lang {

// Parses the whole scene. Throws lf::Error (a diagnostic) at the first syntax error, including a
// missing or second `render` statement.
Program parse_program(const SourceText& source);

}  // namespace lf::lang
