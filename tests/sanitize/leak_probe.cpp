// A test-only program for tests/sanitize/sanitizer_test.cpp (issue 22): under the settings of the
// sanitized runs it renders a small refocus on the GPU (context, shader compile, draw, read-back:
// the driver's own process-lifetime allocations, which tests/fuzz/lsan.supp suppresses by library),
// then, with --leak, loses four blocks of its own the way lfedit code could: operator new, malloc,
// calloc and realloc. LeakSanitizer must report exactly those four and nothing of the driver's.
//
//   lf_leak_probe [--leak]      exit 0 after the render; LeakSanitizer decides the exit code after
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

#include "eval_support.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"

namespace {

// The pointers are written here and then overwritten, so that nothing the program can still
// reach holds them when LeakSanitizer looks at exit.
volatile std::uintptr_t g_sink = 0;

struct Lost {
  double payload[16];
};

__attribute__((noinline)) void lfedit_probe_leak_new() {
  Lost* p = new Lost{};
  p->payload[0] = 1.0;
  g_sink = reinterpret_cast<std::uintptr_t>(p);
  g_sink = 0;
}

__attribute__((noinline)) void lfedit_probe_leak_malloc() {
  void* p = std::malloc(200);
  std::memset(p, 1, 200);
  g_sink = reinterpret_cast<std::uintptr_t>(p);
  g_sink = 0;
}

__attribute__((noinline)) void lfedit_probe_leak_calloc() {
  void* p = std::calloc(30, 10);
  g_sink = reinterpret_cast<std::uintptr_t>(p);
  g_sink = 0;
}

__attribute__((noinline)) void lfedit_probe_leak_realloc() {
  void* p = std::malloc(16);
  std::memset(p, 2, 16);
  p = std::realloc(p, 128);
  g_sink = reinterpret_cast<std::uintptr_t>(p);
  g_sink = 0;
}

// Overwrites the stack below the caller, where the lost pointers' copies may linger (LeakSanitizer
// scans every thread's stack, and a stale copy would make a block look reachable).
__attribute__((noinline)) void clear_stack() {
  volatile char scratch[16384];
  for (std::size_t i = 0; i < sizeof scratch; ++i) scratch[i] = 0;
}

int render_on_the_gpu() {
  lf::SynthScene scene = lf::synth_backdrop();
  lf::LightFieldMap lfs{{"/mem/l.lf", lf::test::synthetic_lightfield(scene, 3, 16)}};
  lf::RenderOptions o;
  o.width = o.height = 16;
  o.quiet = true;
  o.backend = lf::Backend::Gpu;
  const std::string text =
      "lightfield L = load(\"/mem/l.lf\")\n"
      "render sum(i in cameras(L)) project(i, plane(center: (0, 0, -1), right: (0.5, 0, 0), "
      "up: (0, 0.5, 0)), L)\n";
  lf::Image im = lf::render_scene_text(text, "/mem/probe.lfs", lfs, o);
  return im.width == 16 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const bool leak = argc > 1 && std::strcmp(argv[1], "--leak") == 0;
  int rc = 0;
  try {
    rc = render_on_the_gpu();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lf_leak_probe: %s\n", e.what());
    return 3;
  }
  if (leak) {
    lfedit_probe_leak_new();
    lfedit_probe_leak_malloc();
    lfedit_probe_leak_calloc();
    lfedit_probe_leak_realloc();
    clear_stack();
  }
  // Flushed now: LeakSanitizer ends a leaking process with _exit, past stdio's buffers.
  std::printf("lf_leak_probe: rendered%s\n", leak ? ", four blocks lost" : "");
  std::fflush(stdout);
  return rc;
}
