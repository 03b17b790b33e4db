// glslang checks of user GLSL and of whole fragment shaders (glsl_check.hpp).
#include "glsl_check.hpp"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>

#include <algorithm>
#include <cctype>
#include <optional>
#include <string_view>

#include "diagnostics.hpp"
#include "lf/error.hpp"

namespace lf::glsl {

const char* const kGlslPrelude = "struct Ray { vec3 origin; vec3 dir; };\n";

namespace {

// How the generated program calls a user function of one kind. The harness makes the same call,
// so a function that passes the check fits the generator's call too.
struct Signature {
  const char* kind;     // as the scene spells it: "apply"
  const char* returns;  // the return type the generator declares
  const char* takes;    // the parameter types, for messages
  const char* call;     // the harness's call, with %s for the function's name
  const char* use;      // a statement that writes the result `r` to the output
};

const Signature& signature_of(GlslFunction::Kind kind) {
  static const Signature kApply{"apply", "vec4", "vec4, vec4", "vec4 r = %s(vec4(0.0), vec4(0.0));",
                                "lf_color = r;"};
  static const Signature kWarp{"warp", "Ray", "Ray",
                               "Ray r = %s(Ray(vec3(0.0), vec3(0.0, 0.0, -1.0)));",
                               "lf_color = vec4(r.origin + r.dir, 1.0);"};
  static const Signature kBlend{"blend", "float", "vec4", "float r = %s(vec4(0.0));",
                                "lf_color = vec4(r);"};
  switch (kind) {
    case GlslFunction::Kind::Apply:
      return kApply;
    case GlslFunction::Kind::Warp:
      return kWarp;
    case GlslFunction::Kind::Blend:
      return kBlend;
  }
  internal_error(__FILE__, __LINE__, "unknown glsl function kind");
}

std::string line_directive(int line, int source) {
  return "#line " + std::to_string(line) + " " + std::to_string(source) + "\n";
}

// "vec4 user_f(PARAMS)" under a #line that puts it on the scene line of the function's name. The
// front end keeps no place for the parameter list, so it is taken to start on that line: a scene
// that breaks the line between the name and '(' gets messages about its parameters a line early.
std::string declaration(const GlslFunction& fn) {
  return line_directive(fn.loc.line, kSceneSource) + signature_of(fn.kind).returns + " " +
         mangled_name(fn) + "(" + fn.params + ")";
}

// A fragment shader that declares `fn` (only its prototype when `with_body` is false) and calls
// it from main() as the generated program does.
std::string harness(const GlslFunction& fn, bool with_body) {
  std::string text = "#version 450 core\n";
  text += kGlslPrelude;
  text += with_body ? user_function_source(fn) : declaration(fn) + ";\n";
  // Back to the harness's own line numbers, so that a message about main() names its real line.
  const int next_line = int(std::count(text.begin(), text.end(), '\n')) + 2;
  text += line_directive(next_line, kGeneratedSource);

  const Signature& sig = signature_of(fn.kind);
  std::string call = sig.call;
  call.replace(call.find("%s"), 2, mangled_name(fn));
  text += "layout(location = 0) out vec4 lf_color;\n";
  text += "void main() {\n  " + call + "\n  " + sig.use + "\n}\n";
  return text;
}

void initialize_glslang() {
  // InitializeProcess builds glslang's shared built-in symbol tables: once per process, before
  // any shader, and thread-safe here through the static's initialization. FinalizeProcess is
  // never called, since checks may run until the program exits.
  static const bool initialized = glslang::InitializeProcess();
  LF_CHECK(initialized, "glslang::InitializeProcess failed");
}

std::vector<GlslMessage> errors_in(const std::string& log) {
  std::vector<GlslMessage> errors = parse_info_log(log);
  std::erase_if(errors, [](const GlslMessage& m) { return !m.error; });
  return errors;
}

// Compiles `source` as a fragment shader and, when `link` is set, links it as a program.
std::vector<GlslMessage> compile(const std::string& source, bool link) {
  initialize_glslang();
  glslang::TShader shader(EShLangFragment);
  const char* text = source.c_str();
  shader.setStrings(&text, 1);
  // No client or target is set: glslang then applies the rules of GLSL for OpenGL itself, as the
  // driver will, not those of SPIR-V (which would demand a location on every variable).
  const bool parsed = shader.parse(GetDefaultResources(), 450, ECoreProfile,
                                   /*forceDefaultVersionAndProfile=*/false,
                                   /*forwardCompatible=*/false, EShMsgDefault);
  std::vector<GlslMessage> errors = errors_in(shader.getInfoLog());
  if (!parsed || !link) {
    if (!parsed && errors.empty()) errors.push_back({true, 0, 0, "glslang rejected the shader"});
    return errors;
  }
  glslang::TProgram program;
  program.addShader(&shader);
  const bool linked = program.link(EShMsgDefault);
  std::vector<GlslMessage> link_errors = errors_in(program.getInfoLog());
  if (!linked && link_errors.empty())
    link_errors.push_back({true, 0, 0, "glslang could not link the shader"});
  errors.insert(errors.end(), link_errors.begin(), link_errors.end());
  return errors;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool is_word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// Reads "DIGITS:" from the front of `s`.
std::optional<int> take_number(std::string_view& s) {
  size_t n = 0;
  while (n < s.size() && n < 9 && std::isdigit(static_cast<unsigned char>(s[n]))) ++n;
  if (n == 0 || n >= s.size() || s[n] != ':') return std::nullopt;
  int value = std::stoi(std::string(s.substr(0, n)));
  s.remove_prefix(n + 1);
  return value;
}

// The token glslang quotes at the front of a message: "'foo' : undeclared identifier" -> foo.
std::string_view quoted_token(std::string_view text) {
  if (text.empty() || text.front() != '\'') return {};
  size_t close = text.find('\'', 1);
  return close == std::string_view::npos ? std::string_view{} : text.substr(1, close - 1);
}

// The spelling of the token a syntax error names ("unexpected RETURN" -> "return"), or empty
// when the token has no fixed spelling (IDENTIFIER, INTCONSTANT, ...). glslang's syntax errors
// quote no token, so the bison token name is the only hint of the place.
std::string unexpected_token(std::string_view text) {
  static constexpr std::string_view kMarker = "unexpected ";
  size_t at = text.find(kMarker);
  if (at == std::string_view::npos) return {};
  std::string_view rest = text.substr(at + kMarker.size());
  size_t n = 0;
  while (n < rest.size() && is_word_char(rest[n])) ++n;
  const std::string_view name = rest.substr(0, n);

  struct Punctuation {
    std::string_view name, spelling;
  };
  static constexpr Punctuation kPunctuation[] = {
      {"LEFT_PAREN", "("},     {"RIGHT_PAREN", ")"}, {"LEFT_BRACKET", "["}, {"RIGHT_BRACKET", "]"},
      {"LEFT_BRACE", "{"},     {"RIGHT_BRACE", "}"}, {"DOT", "."},          {"COMMA", ","},
      {"COLON", ":"},          {"EQUAL", "="},       {"SEMICOLON", ";"},    {"BANG", "!"},
      {"DASH", "-"},           {"TILDE", "~"},       {"PLUS", "+"},         {"STAR", "*"},
      {"SLASH", "/"},          {"PERCENT", "%"},     {"LEFT_ANGLE", "<"},   {"RIGHT_ANGLE", ">"},
      {"VERTICAL_BAR", "|"},   {"CARET", "^"},       {"AMPERSAND", "&"},    {"QUESTION", "?"},
      {"LEFT_OP", "<<"},       {"RIGHT_OP", ">>"},   {"INC_OP", "++"},      {"DEC_OP", "--"},
      {"LE_OP", "<="},         {"GE_OP", ">="},      {"EQ_OP", "=="},       {"NE_OP", "!="},
      {"AND_OP", "&&"},        {"OR_OP", "||"},      {"XOR_OP", "^^"},      {"MUL_ASSIGN", "*="},
      {"DIV_ASSIGN", "/="},    {"ADD_ASSIGN", "+="}, {"MOD_ASSIGN", "%="},  {"LEFT_ASSIGN", "<<="},
      {"RIGHT_ASSIGN", ">>="}, {"AND_ASSIGN", "&="}, {"XOR_ASSIGN", "^="},  {"OR_ASSIGN", "|="},
      {"SUB_ASSIGN", "-="},
  };
  for (const auto& p : kPunctuation)
    if (p.name == name) return std::string(p.spelling);
  // Keywords and type names are the upper-cased spelling (RETURN, VEC4); the names of token
  // classes are not spellings.
  if (name.empty() || name == "IDENTIFIER" || name == "TYPE_NAME" ||
      name.find("CONSTANT") != std::string_view::npos || name.find('_') != std::string_view::npos)
    return {};
  std::string spelling(name);
  for (char& c : spelling) c = char(std::tolower(static_cast<unsigned char>(c)));
  return spelling;
}

// glslang's message made easier to read in a diagnostic: no empty "'' : " in front of syntax
// errors, no space after an opening quote (glslang writes "' const float'"), single spaces.
std::string tidy(std::string_view text) {
  if (text.starts_with("'' :")) text = trim(text.substr(4));
  std::string out;
  bool in_quote = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\'') in_quote = !in_quote;
    const bool after_open_quote = in_quote && !out.empty() && out.back() == '\'';
    if (c == ' ' && (after_open_quote || (!out.empty() && out.back() == ' '))) continue;
    out += c;
  }
  return std::string(trim(out));
}

// Byte offset of 1-based character `column` in `line` (its size past the end).
size_t byte_of_column(std::string_view line, int column) {
  int col = 1;
  for (size_t i = 0; i < line.size(); ++i) {
    if ((static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) continue;
    if (col == column) return i;
    ++col;
  }
  return line.size();
}

int column_of_byte(std::string_view line, size_t byte) {
  return lang::count_chars(line.substr(0, byte)) + 1;
}

bool is_operator_char(char c) {
  return std::string_view("=<>!+-*/%&|^~").find(c) != std::string_view::npos;
}

// The byte offset of the first occurrence of `token` in `line` at or after `from` that stands
// alone: a word not inside a longer word, an operator not inside a longer operator ('=' is not
// the first half of '=='). When no occurrence stands alone, the first occurrence.
std::optional<size_t> find_token(std::string_view line, std::string_view token, size_t from) {
  if (token.empty()) return std::nullopt;
  const bool word = is_word_char(token.front());
  auto stands_alone = [&](size_t at) {
    auto joins = [&](char c) { return word ? is_word_char(c) : is_operator_char(c); };
    const size_t end = at + token.size();
    return (at == 0 || !joins(line[at - 1])) && (end >= line.size() || !joins(line[end]));
  };
  std::optional<size_t> first;
  for (size_t at = line.find(token, from); at != std::string_view::npos;
       at = line.find(token, at + 1)) {
    if (stands_alone(at)) return at;
    if (!first) first = at;
  }
  return first;
}

// Which part of a user function a message is about: its parameter list (the prototype check) or
// its body (the full check).
enum class Part { Params, Body };

// The place on scene line `line` that a glslang message about `fn` points at.
SourceLoc place_on_line(const lang::SourceText& source, const GlslFunction& fn, Part part, int line,
                        const GlslMessage& message) {
  const std::string_view text = source.line(line);
  // Only what belongs to the part is searched: on the name's line, what follows the name; on the
  // body's first line, what follows its '{'.
  int start_column = 1;
  if (part == Part::Params && line == fn.loc.line) start_column = fn.loc.column + fn.loc.length;
  if (part == Part::Body && line == fn.body_loc.line) start_column = fn.body_loc.column;
  const size_t from = byte_of_column(text, start_column);

  std::string token(quoted_token(message.text));
  // glslang names the assignment operator by a word in its conversion and l-value errors.
  if (token == "assign") token = "=";
  if (token.empty()) token = unexpected_token(message.text);
  if (std::optional<size_t> at = find_token(text, token, from))
    return SourceLoc{line, column_of_byte(text, *at), lang::count_chars(token)};

  if (part == Part::Params && line == fn.loc.line) {
    // No token to find in a parameter list: underline all of it.
    size_t open = text.find('(', from);
    if (open != std::string_view::npos) {
      size_t close = text.find(')', open);
      size_t end = close == std::string_view::npos ? text.size() : close + 1;
      return SourceLoc{line, column_of_byte(text, open),
                       lang::count_chars(text.substr(open, end - open))};
    }
  }
  size_t first = from;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
  if (first >= text.size()) first = std::min(from, text.size());
  return SourceLoc{line, column_of_byte(text, first), 1};
}

std::string label(const GlslFunction& fn) {
  return std::string("glsl ") + signature_of(fn.kind).kind + " '" + fn.name + "'";
}

std::string required_signature(const GlslFunction& fn) {
  const Signature& sig = signature_of(fn.kind);
  return std::string("a glsl ") + sig.kind + " function takes (" + sig.takes + ") and returns " +
         sig.returns;
}

// The parameter list as one line, for a message that quotes it.
std::string one_line(std::string_view text) {
  std::string out;
  for (char c : trim(text)) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

// `text` with the function's GLSL name replaced by the name the scene gave it, which is the only
// one the user knows ("function does not return a value: user_f").
std::string scene_names(std::string text, const GlslFunction& fn) {
  const std::string mangled = mangled_name(fn);
  size_t at = 0;
  while ((at = text.find(mangled, at)) != std::string::npos) {
    const size_t end = at + mangled.size();
    const bool whole_word = (at == 0 || !is_word_char(text[at - 1])) &&
                            (end == text.size() || !is_word_char(text[end]));
    if (!whole_word) {
      at = end;
      continue;
    }
    text.replace(at, mangled.size(), fn.name);
    at += fn.name.size();
  }
  return text;
}

[[noreturn]] void fail(const Scene& scene, const SourceLoc& loc, const std::string& message) {
  throw Error(scene.diagnostic(loc, message));
}

// Reports the first of `errors`, a non-empty list from checking `part` of `fn`.
[[noreturn]] void report(const Scene& scene, const lang::SourceText& source, const GlslFunction& fn,
                         Part part, const std::vector<GlslMessage>& errors) {
  const GlslMessage& first = errors.front();
  std::string message = "in " + label(fn) + ": " + scene_names(tidy(first.text), fn);
  if (first.source == kSceneSource && first.line > 0) {
    // The return type is the one the generator declares, which the scene never spells: messages
    // about returning say which it is. A missing return is the function's fault as a whole
    // (glslang puts it on the line of the '{'), so it is shown at the name.
    const std::string returns = std::string(" (a glsl ") + signature_of(fn.kind).kind +
                                " function returns " + signature_of(fn.kind).returns + ")";
    if (first.text.find("does not return a value") != std::string::npos)
      fail(scene, fn.loc, message + returns);
    if (quoted_token(first.text) == "return") message += returns;
    fail(scene, place_on_line(source, fn, part, first.line, first), message);
  }
  // The harness's own code is fine, so a message about it means the call in main() does not
  // fit the parameters the scene gave.
  if (part == Part::Params)
    fail(scene, fn.loc,
         label(fn) + " takes (" + one_line(fn.params) + "), but " + required_signature(fn));
  // Anything else the body did to the code around it (a #define that leaks, recursion found at
  // link time) has no place of its own: it is shown at the function's name.
  fail(scene, fn.loc, message);
}

void check_function(const Scene& scene, const lang::SourceText& source, const GlslFunction& fn) {
  // The parameters first, against a prototype: a body written for the wrong parameters fails in
  // ways that hide the real mistake (a warp taking vec4 fails at "c.origin"), and glslang stops
  // at the first error in a body.
  std::vector<GlslMessage> errors = compile(harness(fn, /*with_body=*/false), /*link=*/false);
  if (!errors.empty()) report(scene, source, fn, Part::Params, errors);
  errors = check_fragment_shader(harness(fn, /*with_body=*/true));
  if (!errors.empty()) report(scene, source, fn, Part::Body, errors);
}

}  // namespace

std::string mangled_name(const GlslFunction& fn) { return "user_" + fn.name; }

std::string user_function_source(const GlslFunction& fn) {
  return declaration(fn) + "\n" + line_directive(fn.body_loc.line, kSceneSource) + "{" + fn.body +
         "}\n";
}

std::vector<GlslMessage> parse_info_log(const std::string& log) {
  struct Severity {
    std::string_view prefix;
    bool error;
  };
  static constexpr Severity kSeverities[] = {
      {"ERROR: ", true},    {"INTERNAL ERROR: ", true}, {"UNIMPLEMENTED: ", true},
      {"WARNING: ", false}, {"NOTE: ", false},
  };
  std::vector<GlslMessage> messages;
  std::string_view rest = log;
  while (!rest.empty()) {
    size_t end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
    if (trim(line).empty()) continue;

    const Severity* severity = nullptr;
    for (const auto& s : kSeverities)
      if (line.starts_with(s.prefix)) severity = &s;
    if (!severity) {
      // A line of its own continues the message before it ("Recursion detected:" and the calls).
      if (messages.empty()) {
        messages.push_back({true, 0, 0, std::string(trim(line))});
      } else {
        messages.back().text += " ";
        messages.back().text += trim(line);
      }
      continue;
    }
    line.remove_prefix(severity->prefix.size());

    GlslMessage m;
    m.error = severity->error;
    std::string_view text = line;
    std::optional<int> source = take_number(text);
    std::optional<int> number = source ? take_number(text) : std::nullopt;
    if (source && number) {
      m.source = *source;
      m.line = *number;
      line = text;
    }
    m.text = std::string(trim(line));
    // The count glslang closes a failed compile with repeats what the messages say.
    if (m.text.find(" compilation errors.") != std::string::npos && std::isdigit(m.text[0]))
      continue;
    messages.push_back(std::move(m));
  }
  return messages;
}

std::vector<GlslMessage> check_fragment_shader(const std::string& source) {
  return compile(source, /*link=*/true);
}

void check_user_functions(const Scene& scene, const std::vector<int>& used) {
  const lang::SourceText source(scene.file, scene.source);
  if (used.empty()) {
    for (const GlslFunction& fn : scene.glsl) check_function(scene, source, fn);
    return;
  }
  for (int index : used) {
    LF_CHECK(index >= 0 && size_t(index) < scene.glsl.size(),
             "check_user_functions: index outside scene.glsl");
    check_function(scene, source, scene.glsl[size_t(index)]);
  }
}

}  // namespace lf::glsl
