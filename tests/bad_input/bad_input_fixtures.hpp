// Builders of the bad-input corpus (tests/bad_input/bad_input_test.cpp): small, valid inputs
// made from synthetic captures (a grid manifest, an HCI folder, a Stanford folder, a rig, a
// light field, a packed light field, a scene) that each test then breaks in one way.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lf/synthetic.hpp"

namespace lf::test {

void write_text_file(const std::filesystem::path& file, const std::string& text);
std::string read_text_file(const std::filesystem::path& file);
// Replaces the first `from` in `file` with `to`; a test failure when `from` is not there.
void replace_in_file(const std::filesystem::path& file, const std::string& from,
                     const std::string& to);

// A 2x3 opaque capture of 16x12 views (synth_backdrop), premultiplied linear in memory.
Capture bad_input_capture();

// dir/views/img_RR_CC.EXT and dir/capture.json ("images": pattern, opaque sRGB); returns the
// manifest. EXT is png, tif (16-bit) or exr (half float); `png_bits` 16 for 16-bit PNGs.
std::filesystem::path write_grid_capture(const std::filesystem::path& dir, const Capture& cap,
                                         const std::string& ext = "png", int png_bits = 8);
// The file of view (row, col) of write_grid_capture.
std::filesystem::path grid_view(const std::filesystem::path& dir, int row, int col,
                                const std::string& ext = "png");

// An HCI-format folder dir/scene: parameters.cfg and input_CamNNN.png of the capture.
std::filesystem::path write_hci_capture(const std::filesystem::path& dir, const Capture& cap);
std::string hci_view_name(int index);

// A Stanford archive folder dir/stanford: out_RR_CC_Y_X_.png, positions in mm.
std::filesystem::path write_stanford_capture(const std::filesystem::path& dir, const Capture& cap);

// A rig: dir/rig.json (identity homographies, view_size of the capture) and dir/raw/camN.png.
struct RigFiles {
  std::filesystem::path rig, images;
};
RigFiles write_rig_capture(const std::filesystem::path& dir, const Capture& cap);

// dir/s.lf: a 3x3 light field of 8x8 views with soft alpha (synth_spheres).
std::filesystem::path write_small_lf(const std::filesystem::path& dir);
// dir/p.lf: the same light field packed (BC3 for its alpha) into texture.ktx2.
std::filesystem::path write_packed_lf(const std::filesystem::path& dir);

// dir/NAME.lfs rendering `expr` of the light field loaded from `lf` (relative to dir).
std::filesystem::path write_scene(const std::filesystem::path& dir, const std::string& name,
                                  const std::string& lf, const std::string& expr = "project(s)");

// Little-endian fields of a file, for corrupting binary headers in place.
uint32_t read_u32(const std::filesystem::path& file, uint64_t at);
void write_u32(const std::filesystem::path& file, uint64_t at, uint32_t value);
void write_u64(const std::filesystem::path& file, uint64_t at, uint64_t value);

// A PNG whose header claims w x h RGB pixels and whose chunks are whole (IHDR, a 4-byte IDAT,
// IEND, each with its CRC): only the header lies about the size.
void write_lying_png(const std::filesystem::path& file, uint32_t w, uint32_t h);

// A 32-bit float RGB EXR of w x h written with OpenImageIO directly (write_image refuses what
// is not finite): pixel (x, y) channel c is value(x, y, c).
void write_float_exr(const std::filesystem::path& file, int w, int h,
                     float (*value)(int x, int y, int c));

// Every path under `dir` (relative, sorted), folders included: what a run must leave as it was.
std::vector<std::string> tree_listing(const std::filesystem::path& dir);

}  // namespace lf::test
