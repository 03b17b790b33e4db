// Ray tables (.lut files, `lut()` in scenes): read_ray_table, header only and whole, then
// lookups of a few rays through what was read.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "lf/raytable.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = lf::fuzz::write_input("table.lut", data, size);
  lf::fuzz::expect_errors_only([&] { (void)lf::read_ray_table(file, /*header_only=*/true); });
  lf::fuzz::expect_errors_only([&] {
    const lf::RayTable table = lf::read_ray_table(file);
    for (int i = 0; i < 9; ++i) {
      lf::Ray ray;
      ray.origin = table.center + table.axis_z * 2.0 + table.axis_x * (0.3 * (i % 3 - 1)) +
                   table.axis_y * (0.3 * (i / 3 - 1));
      ray.dir = -table.axis_z + table.axis_x * (0.1 * (i % 3 - 1));
      (void)lf::sample_ray_table(table, ray);
    }
  });
  return 0;
}
