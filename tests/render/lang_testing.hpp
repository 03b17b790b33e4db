// Helpers shared by the language front end's tests (tests/render/lang_*.cpp).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "ir.hpp"
#include "lf/error.hpp"
#include "lf/scene.hpp"
#include "parser.hpp"
#include "syntax.hpp"
#include "test_support.hpp"

namespace lf::test {

// Scenes in tests are named t.lfs, in no folder: diagnostics start "t.lfs:" and relative paths
// stay as written.
inline const char* const kSceneName = "t.lfs";

inline Scene scene_of(const std::string& text) { return parse_scene_text(text, kSceneName); }

// The diagnostic that parsing and checking `text` throws; empty (and a test failure) when it
// parses.
inline std::string scene_error(const std::string& text) {
  try {
    scene_of(text);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an error from:\n" << text;
  return "";
}

// The syntax tree of the render statement's expression in `text`, printed.
inline std::string syntax_of_render(const std::string& text) {
  lang::SourceText source(kSceneName, text);
  lang::Program program = lang::parse_program(source);
  for (const auto& s : program.statements)
    if (const auto* r = s->as<lang::RenderStmt>()) return lang::print(*r->expr);
  return "";
}

}  // namespace lf::test
