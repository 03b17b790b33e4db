// The grid capture manifest (`lfedit ingest grid MANIFEST.json -o OUT.lf`): the whole ingest_grid
// path on a scratch capture folder holding a 2 x 3 grid of small views (views/img_RR_CC.png,
// 8 x 6 texels, and exr/view.exr), so that manifests naming them ingest for real, and a light field
// is written (force, quiet) to a scratch OUT.lf.
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "fuzz_support.hpp"
#include "lf/image.hpp"
#include "lf/readers.hpp"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("LFEDIT_MEMORY_LIMIT", "64M", 1);  // refused by lfedit's check, not the fuzzer's limit
  setenv("LFEDIT_THREADS", "1", 1);
  const fs::path views = lf::fuzz::scratch() / "views";
  fs::create_directories(views);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) {
      lf::Image im(8, 6);
      for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
          im.at(x, y) = lf::Rgba(float(x) / 8, float(y) / 6, float(r * 3 + c) / 6, 1.0f);
      char name[32];
      std::snprintf(name, sizeof name, "img_%02d_%02d.png", r, c);
      lf::write_image(views / name, im);
    }
  }
  fs::create_directories(lf::fuzz::scratch() / "exr");
  lf::write_image(lf::fuzz::scratch() / "exr" / "view.exr", lf::Image(8, 6, lf::Rgba(0.25f)));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fs::path manifest = lf::fuzz::write_input("capture.json", data, size);
  lf::IngestOptions options;
  options.quiet = true;
  options.force = true;
  std::vector<std::string> warnings;
  options.warnings = &warnings;
  lf::fuzz::expect_errors_only([&] {
    lf::GridReport report;
    (void)lf::ingest_grid(manifest, lf::fuzz::scratch() / "out.lf", options, &report);
    lf::fuzz::expect_readable_lightfield(lf::fuzz::scratch() / "out.lf");
  });
  return 0;
}
