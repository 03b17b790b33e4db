// Image decoding through the view loader (read_image, read_image_header), every format the
// readers take. The first input byte picks the file's extension (so OpenImageIO's reader for
// it), the second how colour and alpha are read; the rest are the file's bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "lf/image.hpp"

namespace {

const char* const kExtensions[] = {".png", ".jpg",  ".exr", ".hdr", ".tif",  ".bmp",
                                   ".tga", ".webp", ".pfm", ".ppm", ".jpeg", ".tiff"};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // lfedit's memory check refuses headers beyond this before anything is allocated; small, so
  // that the fuzzer spends its time on decoding rather than on allocating what a header claims.
  setenv("LFEDIT_MEMORY_LIMIT", "32M", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const size_t n = sizeof kExtensions / sizeof kExtensions[0];
  const std::string name = std::string("view") + kExtensions[data[0] % n];
  const auto file = lf::fuzz::write_input(name, data + 2, size - 2);
  lf::ReadOptions options;
  const int o = data[1];
  if (o & 1) options.color_space = (o & 2) ? lf::ColorSpace::Linear : lf::ColorSpace::Srgb;
  if (o & 4) {
    const int a = (o >> 3) % 3;
    options.alpha = a == 0   ? lf::AlphaMode::Opaque
                    : a == 1 ? lf::AlphaMode::Straight
                             : lf::AlphaMode::Premultiplied;
  }
  lf::fuzz::expect_errors_only([&] { (void)lf::read_image_header(file); });
  lf::fuzz::expect_errors_only([&] { (void)lf::read_image(file, options); });
  return 0;
}
