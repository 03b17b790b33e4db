// lfedit: one program, one subcommand per stage. Each library's commands folder contributes its
// entries to the table (ingest_commands(), render_commands(), calib_commands(),
// matting_commands()); this file only joins them and dispatches. `lfedit help NAME` and `lfedit
// NAME -h|--help` print that command's usage.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "args.hpp"
#include "bench_matte.hpp"
#include "bench_view.hpp"
#include "calib_commands.hpp"
#include "demo.hpp"
#include "ingest_commands.hpp"
#include "lf/error.hpp"
#include "matting_commands.hpp"
#include "render_commands.hpp"
#include "view_commands.hpp"

namespace {

// `lfedit bench` is the render commands' (bench render, bench pack); benchmarks of libraries the
// render commands do not depend on join it here.
int run_bench_calib_stage(const std::vector<std::string>& args) {
  return lf::run_bench_calib(std::vector<std::string>(args.begin() + 1, args.end()));
}
int run_bench_view_stage(const std::vector<std::string>& args) {
  return lf::run_bench_view(std::vector<std::string>(args.begin() + 1, args.end()));
}
int run_bench_matte_stage(const std::vector<std::string>& args) {
  return lf::matting::run_bench_matte(std::vector<std::string>(args.begin() + 1, args.end()));
}

std::vector<lf::Command> command_table() {
  std::vector<lf::Command> table = lf::ingest_commands();
  for (const lf::Command& c : lf::render_commands()) table.push_back(c);
  for (const lf::Command& c : lf::view_commands()) table.push_back(c);
  for (const lf::Command& c : lf::calib_commands()) table.push_back(c);
  for (const lf::Command& c : lf::matting_commands()) table.push_back(c);
  table.push_back({"demo", lf::run_demo, "run the whole pipeline on built-in synthetic captures",
                   lf::kDemoUsageText});
  return table;
}

// The command that runs `args` (bench calib is routed to calibration, bench matte to matting),
// and its usage text.
lf::Command resolve(const lf::Command& c, const std::vector<std::string>& args) {
  if (std::string(c.name) != "bench") return c;
  static const std::string usage = std::string(c.usage) + lf::kBenchCalibUsageText +
                                   lf::matting::kBenchMatteUsageText + lf::kBenchViewUsageText;
  lf::Command bench = c;
  bench.usage = usage.c_str();
  if (!args.empty() && args[0] == "calib") bench.run = run_bench_calib_stage;
  if (!args.empty() && args[0] == "matte") bench.run = run_bench_matte_stage;
  if (!args.empty() && args[0] == "view") bench.run = run_bench_view_stage;
  return bench;
}

void usage(FILE* to, const std::vector<lf::Command>& table) {
  std::fprintf(to, "usage: lfedit COMMAND [ARGS...]\n\ncommands:\n");
  for (const auto& c : table) std::fprintf(to, "  %-8s %s\n", c.name, c.summary);
  std::fprintf(to,
               "\n'lfedit help COMMAND' or 'lfedit COMMAND --help' prints a command's usage; "
               "every command takes -q/--quiet.\n");
}

const lf::Command* find(const std::vector<lf::Command>& table, const std::string& name) {
  for (const auto& c : table)
    if (name == c.name) return &c;
  return nullptr;
}

// -h or --help anywhere before a "--" (which ends the options).
bool asks_for_help(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a == "--") return false;
    if (a == "-h" || a == "--help") return true;
  }
  return false;
}

int unknown(const std::string& name, const std::vector<lf::Command>& table) {
  std::fprintf(stderr, "lfedit: unknown command '%s'\n", name.c_str());
  usage(stderr, table);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<lf::Command> table = command_table();
  const std::vector<std::string> all(argv + 1, argv + argc);
  if (all.empty()) {
    usage(stderr, table);
    return 2;
  }
  const std::string& name = all[0];
  const std::vector<std::string> args(all.begin() + 1, all.end());
  if (name == "-h" || name == "--help") {
    usage(stdout, table);
    return 0;
  }
  if (name == "help") {
    if (args.empty()) {
      usage(stdout, table);
      return 0;
    }
    const lf::Command* c = find(table, args[0]);
    if (!c) return unknown(args[0], table);
    std::fputs(resolve(*c, {}).usage, stdout);
    return 0;
  }
  const lf::Command* found = find(table, name);
  if (!found) return unknown(name, table);
  const lf::Command c = resolve(*found, args);
  if (asks_for_help(args)) {
    std::fputs(c.usage, stdout);
    return 0;
  }
  try {
    return c.run(args);
  } catch (const lf::Error& e) {
    std::fprintf(stderr, "lfedit %s: %s\n", c.name, e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lfedit %s: %s\n", c.name, e.what());
    return 3;
  }
}
