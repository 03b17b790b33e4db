// lfedit: one program, one subcommand per stage. The table below is the whole dispatcher; each
// command is a short function in the folder that owns it.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "lf/cli.hpp"
#include "lf/error.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(const std::vector<std::string>&);
  const char* summary;
};

const Command kCommands[] = {
    {"ingest", lf::run_ingest, "turn a capture into a light field: ingest hci DIR -o NAME.lf"},
    {"info", lf::run_info_with_gpu, "describe a light field or the GPU: info NAME.lf, info --gpu"},
    {"pack", lf::run_pack, "tile and compress the views into NAME.lf/texture.ktx2: pack NAME.lf"},
    {"render", lf::run_render, "render a scene: render SCENE.lfs -o OUT.png --size WxH"},
    {"demo", lf::run_demo, "run the whole pipeline on a built-in synthetic capture: demo OUTDIR"},
    {"bench", lf::run_bench, "measure error against run time: bench render|pack [...]"},
};

void usage(FILE* to) {
  std::fprintf(to, "usage: lfedit COMMAND [ARGS...]\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(to, "  %-8s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "--help")) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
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
  std::fprintf(stderr, "lfedit: unknown command '%s'\n", name.c_str());
  usage(stderr);
  return 2;
}
