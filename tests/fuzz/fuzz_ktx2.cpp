// KTX 2.0 textures (NAME.lf/texture.ktx2): the file reader `lfedit render` and `lfedit info`
// use (Ktx2File: header, index, DFD, key/value data, level index, length; then layers by
// pread), the in-memory parser (parse_ktx2), and the CPU S3TC decoder on what they return.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "lf/ktx2.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = lf::fuzz::write_input("texture.ktx2", data, size);
  lf::fuzz::expect_errors_only([&] {
    const lf::Ktx2File in(file);
    const lf::Ktx2Texture& tex = in.texture();
    if (tex.layers > 0) (void)in.read_layer(tex.layers - 1);
  });
  lf::fuzz::expect_errors_only([&] {
    const lf::Ktx2Texture tex =
        lf::parse_ktx2(std::string(reinterpret_cast<const char*>(data), size), file.string());
    (void)lf::decode_layer(tex, 0);
  });
  return 0;
}
