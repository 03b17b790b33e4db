// PFM (portable float map) through the view loader (read_image), float RGB or grey, either
// byte order, bottom row first; non-finite pixels must be refused.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "lf/image.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // lfedit's memory check refuses headers beyond this before anything is allocated; small, so
  // that the fuzzer spends its time on decoding rather than on allocating what a header claims.
  setenv("LFEDIT_MEMORY_LIMIT", "32M", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = lf::fuzz::write_input("view.pfm", data, size);
  lf::fuzz::expect_errors_only([&] { (void)lf::read_image_header(file); });
  lf::fuzz::expect_errors_only([&] { (void)lf::read_image(file); });
  return 0;
}
