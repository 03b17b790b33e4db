// NAME.lf/lightfield.json: the light field manifest reader (read_manifest), its texture layout
// included. The input is written to a scratch file and read back as every command reads it.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "lf/lightfield.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = lf::fuzz::write_input("lightfield.json", data, size);
  lf::fuzz::expect_errors_only([&] {
    const lf::LightFieldInfo info = lf::read_manifest(file);
    (void)lf::manifest_to_json(info);
    for (size_t v = 0; v < info.views.size() && v < 4; ++v) (void)lf::view_label(info, v);
  });
  return 0;
}
