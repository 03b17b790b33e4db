// rig.json (`lfedit ingest rig RIG.json IMAGES -o OUT.lf`): the whole ingest_rig path (fields,
// lens, homographies, coverage, the warp) on a scratch images folder of four 16 x 12 camera
// images (cam0.png .. cam3.png), writing a light field (force, quiet) to a scratch OUT.lf.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "lf/image.hpp"
#include "lf/readers.hpp"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("LFEDIT_MEMORY_LIMIT", "64M", 1);  // refused by lfedit's check, not the fuzzer's limit
  setenv("LFEDIT_THREADS", "1", 1);
  const fs::path images = lf::fuzz::scratch() / "images";
  fs::create_directories(images);
  for (int v = 0; v < 4; ++v) {
    lf::Image im(16, 12);
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        im.at(x, y) = lf::Rgba(float(x) / 16, float(y) / 12, float(v) / 4, 1.0f);
    lf::write_image(images / ("cam" + std::to_string(v) + ".png"), im);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fs::path rig = lf::fuzz::write_input("rig.json", data, size);
  lf::IngestOptions options;
  options.quiet = true;
  options.force = true;
  std::vector<std::string> warnings;
  options.warnings = &warnings;
  lf::fuzz::expect_errors_only([&] {
    lf::RigReport report;
    (void)lf::ingest_rig(rig, lf::fuzz::scratch() / "images", lf::fuzz::scratch() / "out.lf",
                         options, &report);
    lf::fuzz::expect_readable_lightfield(lf::fuzz::scratch() / "out.lf");
  });
  return 0;
}
