// Render benchmark (CPU backend): the same measurements as `lfedit bench render`, as a program
// of its own so it can be run from the build tree: build/bench_render [--quick] [--csv FILE].
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "lf/cli.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args = {"render"};
  args.insert(args.end(), argv + 1, argv + argc);
  try {
    return lf::run_bench(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
  }
}
