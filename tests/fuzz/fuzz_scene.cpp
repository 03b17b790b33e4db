// The scene language: lexer, parser, checker and the glslang check of every GLSL body
// (parse_scene_text, what `lfedit render` and `lfedit info` load scenes with). No GL context.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "lf/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lf::fuzz::expect_errors_only([&] {
    lf::Scene scene = lf::parse_scene_text(text, "/fuzz/input.lfs");
    // A param assignment as --set gives it, on whatever params the scene declares.
    for (size_t i = 0; i < scene.params.size() && i < 2; ++i)
      lf::set_param_assignment(scene, scene.params[i].name + "=0.5");
  });
  return 0;
}
