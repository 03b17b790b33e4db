// The argument parser the lfedit commands share, and the type of the program's command table.
// Private to the commands libraries (lf_base_private); not part of the public API. Each command
// is a short function over its folder's library: no algorithm lives in one.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace lf {

// Parsed command-line arguments: positionals in order, options by name ("-o", "--size").
// Options named in `repeatable` may appear several times; `flags` take no value. Every command
// also takes --quiet (alias -q), whether listed or not: flag("--quiet") then says so. -h and
// --help are the program's (it prints the command's usage before the command runs).
class Args {
 public:
  Args(const std::vector<std::string>& argv, const std::vector<std::string>& with_value,
       const std::vector<std::string>& flags, const std::vector<std::string>& repeatable = {});
  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const;
  std::optional<std::string> value(const std::string& name) const;
  std::vector<std::string> values(const std::string& name) const;
  // The positional at `i`, or an lf::Error naming `what` when missing.
  const std::string& need(size_t i, const std::string& what) const;
  std::string need_value(const std::string& name) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::vector<std::string>> values_;
  std::map<std::string, bool> flags_;
};

// Option values: the whole text must be a finite number / a whole number (/ one >= 1), else an
// lf::Error names the option and what was given.
double parse_number(const std::string& text, const std::string& option);
int parse_int(const std::string& text, const std::string& option);
int parse_positive_int(const std::string& text, const std::string& option);

// Parses "WxH" (e.g. "512x512"); an lf::Error names the option otherwise.
void parse_size(const std::string& text, const std::string& option, int* width, int* height);

// One entry of the lfedit program's command table. Each commands library contributes its own
// entries (ingest_commands(), render_commands()); render/app/ joins them into the program.
// `run` gets the arguments after the command's name and returns the exit code; bad input is an
// lf::Error, caught by the program. -h/--help is answered by the program with `usage` before
// `run` is called, and every Args accepts -q/--quiet.
struct Command {
  const char* name;
  int (*run)(const std::vector<std::string>& args);
  const char* summary;  // one line, for `lfedit --help`
  const char* usage;    // the full usage text, for `lfedit help NAME` and `lfedit NAME --help`
};

}  // namespace lf
