// HCI benchmark parameters.cfg (read_hci_parameters) and the geometry it gives (hci_geometry),
// as `lfedit ingest hci` reads them before any view.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "lf/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = lf::fuzz::write_input("parameters.cfg", data, size);
  lf::fuzz::expect_errors_only([&] {
    const lf::HciParameters p = lf::read_hci_parameters(file);
    const lf::LightFieldInfo info = lf::hci_geometry(p);
    (void)lf::manifest_to_json(info);
  });
  return 0;
}
