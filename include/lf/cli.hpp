// The lfedit program's subcommands and the small argument parser they share. Each command is a
// short function over its folder's library (STYLE.md, item 4); no algorithm lives here.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace lf {

// Parsed command-line arguments: positionals in order, options by name ("-o", "--size").
// Options named in `repeatable` may appear several times; `flags` take no value.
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

// Each returns the process exit code; bad input is an lf::Error, caught by main.
int run_ingest(const std::vector<std::string>& args);  // lfedit ingest hci DIR -o OUT.lf
int run_info(const std::vector<std::string>& args);    // lfedit info NAME.lf
int run_render(const std::vector<std::string>& args);  // lfedit render SCENE.lfs -o OUT ...
int run_demo(const std::vector<std::string>& args);    // lfedit demo OUTDIR
int run_bench(const std::vector<std::string>& args);   // lfedit bench render ...
int run_pack(const std::vector<std::string>& args);    // lfedit pack NAME.lf [--format F] ...
// lfedit bench pack [--hci DIR] [--csv FILE]: the arguments after "pack"; run_bench calls it.
int run_bench_pack(const std::vector<std::string>& args);
// lfedit info [NAME.lf] [--gpu]: run_info, plus the GPU's description with --gpu. It lives in
// render/ because ingest, which owns run_info, does not depend on the GPU layer.
int run_info_with_gpu(const std::vector<std::string>& args);

// The GPU lfedit renders on (renderer, OpenGL version, how it was reached, limits, memory), as
// several lines of text; or "GPU: none (why)" when no OpenGL 4.5 core context can be made.
std::string gpu_description();

}  // namespace lf
