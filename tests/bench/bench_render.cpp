// Render benchmark (CPU backend): the same measurements as `lfedit bench render`, as a program
// of its own so it can be run from the build tree: build/bench_render [--quick] [--csv FILE].
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "render_commands.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args = {"render"};
  args.insert(args.end(), argv + 1, argv + argc);
  // The HCI cotton scene beside the source tree, for the OpenCV peer, unless given.
  bool has_hci = false;
  for (const auto& a : args) has_hci |= a == "--hci";
  const std::string cotton = std::string(LF_SOURCE_DIR) + "/../shared/data/hci/cotton";
  if (!has_hci) args.insert(args.end(), {"--hci", cotton});
  try {
    return lf::run_bench(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
  }
}
