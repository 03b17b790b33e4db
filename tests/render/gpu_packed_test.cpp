// Packed light fields (NAME.lf/texture.ktx2): the GPU uploads the layers as they are, the CPU
// decodes them itself, and both see the same texels.
#include <gtest/gtest.h>

#include "eval_support.hpp"
#include "lf/ktx2.hpp"

namespace lf::test {
namespace {

// Packs `dir` (one view per layer) by hand: RGBA8 texels as stored, or BC1 blocks of each 4x4
// block's first texel (a crude encoder, but the same blocks for both backends).
void pack_by_hand(const std::filesystem::path& dir, TextureFormat format) {
  auto lf = LightField::open(dir);
  lf->load_all_views(Channels::Rgba);
  const LightFieldInfo& info = lf->info();
  Ktx2Texture tex;
  tex.format = format;
  tex.width = info.width;
  tex.height = info.height;
  tex.layers = info.view_count();
  tex.alpha_premultiplied = true;
  for (int v = 0; v < info.view_count(); ++v) {
    const auto& t = lf->view_texels(v).srgb8;
    if (format == TextureFormat::Rgba8Srgb) {
      tex.data.insert(tex.data.end(), t.begin(), t.end());
      continue;
    }
    for (int by = 0; by < info.height / 4; ++by)
      for (int bx = 0; bx < info.width / 4; ++bx) {
        const uint8_t* p = &t[(size_t(by * 4) * info.width + size_t(bx * 4)) * 4];
        uint16_t c = uint16_t(((p[0] >> 3) << 11) | ((p[1] >> 2) << 5) | (p[2] >> 3));
        uint16_t c0 = c < 0xFFFF ? uint16_t(c + 1) : c, c1 = c < 0xFFFF ? c : uint16_t(c - 1);
        // c0 > c1: four-colour mode; index 1 (c1) everywhere.
        uint8_t block[8] = {uint8_t(c0 & 0xFF),
                            uint8_t(c0 >> 8),
                            uint8_t(c1 & 0xFF),
                            uint8_t(c1 >> 8),
                            0x55,
                            0x55,
                            0x55,
                            0x55};
        tex.data.insert(tex.data.end(), block, block + 8);
      }
  }
  write_ktx2(dir / "texture.ktx2", tex);
  LightFieldInfo packed = info;
  PackedTexture texture;
  texture.encoder = format == TextureFormat::Rgba8Srgb ? "none" : "squish-range";
  TextureLayout& layout = texture.layout;
  layout.format = format;
  layout.layers = info.view_count();
  layout.tile_width = layout.layer_width = info.width;
  layout.tile_height = layout.layer_height = info.height;
  packed.texture = texture;
  write_file_atomic(dir / "lightfield.json", manifest_to_json(packed));
}

TEST(PackedLightField, BothBackendsReadTheSameTexels) {
  for (TextureFormat format : {TextureFormat::Rgba8Srgb, TextureFormat::Bc1Srgb}) {
    auto dir = scratch_dir() / format_name(format);
    std::filesystem::create_directories(dir);
    CaptureOptions c;
    c.rows = c.cols = 3;
    c.width = c.height = 16;
    c.spacing = 0.02;
    Capture cap = render_capture(synth_backdrop(), c);
    write_lightfield(dir / "w.lf", cap.info, cap.views);
    Image unpacked_cpu;
    const std::string scene =
        "lightfield W = load(\"w.lf\")\n"
        "render sum(i in cameras(W)) project(i, plane(center: (0,0,-0.9), "
        "right: (0.45,0,0), up: (0,0.45,0)), W)\n";
    write_file_atomic(dir / "s.lfs", scene);
    RenderOptions o;
    o.width = o.height = 16;
    o.quiet = true;
    o.backend = Backend::Cpu;
    unpacked_cpu = render_scene_file(dir / "s.lfs", o);
    pack_by_hand(dir / "w.lf", format);
    ASSERT_TRUE(LightField::open(dir / "w.lf")->packed());
    Image cpu = render_scene_file(dir / "s.lfs", o);
    o.backend = Backend::Gpu;
    Image gpu = render_scene_file(dir / "s.lfs", o);
    EXPECT_GE(psnr_rgba(gpu, cpu), 45.0) << format_name(format);
    if (format == TextureFormat::Rgba8Srgb) {
      EXPECT_GE(psnr_rgba(cpu, unpacked_cpu), 60.0);
    }
    // The view files are not what a packed light field reads: removing them changes nothing.
    std::filesystem::remove_all(dir / "w.lf" / "views");
    o.backend = Backend::Cpu;
    EXPECT_GE(psnr_rgba(render_scene_file(dir / "s.lfs", o), cpu), 100.0) << format_name(format);
  }
}

}  // namespace
}  // namespace lf::test
