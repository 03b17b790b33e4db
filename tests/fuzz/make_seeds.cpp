// Writes the generated part of the seed corpora (tests/fuzz/corpus/) with lfedit's own writers:
// KTX2 textures (encode_ktx2), ray tables (build_sphere_table + write_ray_table), light field
// manifests (write_lightfield of a synthetic capture), view images of every format the view
// loader reads (write_image, OpenImageIO's writers) and PFM files (neither lfedit nor this
// OpenImageIO writes PFM: the header and floats are written here). A one-off: run
//   build-fuzz/fuzz/fuzz_make_seeds tests/fuzz/corpus
// and commit the files; the hand-written seeds (scenes, grid and rig manifests, parameters.cfg)
// are committed as they are.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/ktx2.hpp"
#include "lf/lightfield.hpp"
#include "lf/pack.hpp"
#include "lf/raytable.hpp"
#include "lf/synthetic.hpp"

namespace fs = std::filesystem;

namespace {

void write_bytes(const fs::path& file, const std::string& bytes) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) throw lf::Error(file.string() + ": cannot write");
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

lf::Image test_image(int w, int h, bool alpha) {
  lf::Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float a = alpha ? float(x + 1) / float(w) : 1.0f;
      im.at(x, y) = lf::Rgba(a * float(x) / float(w), a * float(y) / float(h), a * 0.5f, a);
    }
  return im;
}

void ktx2_seeds(const fs::path& dir) {
  struct Case {
    const char* name;
    lf::TextureFormat format;
    int width, height, layers;
    bool premultiplied;
  };
  const Case cases[] = {{"rgba8_4x4x2.ktx2", lf::TextureFormat::Rgba8Srgb, 4, 4, 2, false},
                        {"bc1_8x8.ktx2", lf::TextureFormat::Bc1Srgb, 8, 8, 1, false},
                        {"bc3_4x8x3.ktx2", lf::TextureFormat::Bc3Srgb, 4, 8, 3, true}};
  for (const Case& c : cases) {
    lf::Ktx2Texture tex;
    tex.format = c.format;
    tex.width = c.width;
    tex.height = c.height;
    tex.layers = c.layers;
    tex.alpha_premultiplied = c.premultiplied;
    tex.data.resize(tex.layer_bytes() * size_t(c.layers));
    for (size_t i = 0; i < tex.data.size(); ++i) tex.data[i] = uint8_t(i * 37 + 11);
    tex.key_values = {{"lfedit.lightfield", "{\"rows\": 1}"}};
    write_bytes(dir / c.name, lf::encode_ktx2(tex));
  }
}

void lut_seeds(const fs::path& dir) {
  lf::SphereTableOptions o;
  o.sphere.radius = 0.5;
  o.sphere.center = lf::Vec3(0.0, 0.0, -2.0);
  o.position_resolution = 2;
  o.slope_resolution = 2;
  fs::create_directories(dir);
  lf::write_ray_table(dir / "refract_2x2.lut", lf::build_sphere_table(o));
  o.reflect = true;
  o.position_resolution = 3;
  o.max_angle_deg = 10.0;
  lf::write_ray_table(dir / "reflect_3x2.lut", lf::build_sphere_table(o));
}

// PF (RGB) or Pf (grey), scale negative for little-endian; rows bottom first.
std::string pfm(bool rgb, int w, int h, bool little, float base) {
  std::string s = std::string(rgb ? "PF" : "Pf") + "\n" + std::to_string(w) + " " +
                  std::to_string(h) + "\n" + (little ? "-1.0" : "1.0") + "\n";
  const int n = w * h * (rgb ? 3 : 1);
  for (int i = 0; i < n; ++i) {
    const float v = base + 0.01f * float(i);
    uint8_t b[4];
    std::memcpy(b, &v, 4);
    if (!little) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
    s.append(reinterpret_cast<const char*>(b), 4);
  }
  return s;
}

void pfm_seeds(const fs::path& dir) {
  write_bytes(dir / "rgb_le_3x2.pfm", pfm(true, 3, 2, true, 0.1f));
  write_bytes(dir / "rgb_be_2x2.pfm", pfm(true, 2, 2, false, 0.5f));
  write_bytes(dir / "grey_le_4x1.pfm", pfm(false, 4, 1, true, 0.25f));
  std::string cut = pfm(true, 2, 2, true, 0.0f);
  cut.resize(cut.size() - 5);
  write_bytes(dir / "truncated.pfm", cut);
  write_bytes(dir / "grey_be_1x3.pfm", pfm(false, 1, 3, false, 0.75f));
}

// fuzz_image's inputs: byte 0 the extension (its list, in order), byte 1 the read options.
void image_seeds(const fs::path& dir, const fs::path& scratch) {
  const char* const exts[] = {".png", ".jpg",  ".exr", ".hdr", ".tif",  ".bmp",
                              ".tga", ".webp", ".pfm", ".ppm", ".jpeg", ".tiff"};
  for (int e = 0; e < 12; ++e) {
    for (bool alpha : {false, true}) {
      if (alpha && (e == 1 || e == 3 || e == 8 || e == 9 || e == 10)) continue;  // no alpha
      const fs::path file = scratch / (std::string("v") + exts[e]);
      try {
        lf::write_image(file, test_image(5, 3, alpha));
      } catch (const lf::Error& err) {
        std::fprintf(stderr, "skipped: %s\n", err.what());
        continue;
      }
      const std::string prefix{char(e), char(alpha ? 4 + 8 : 0)};
      write_bytes(dir / (std::string(alpha ? "alpha" : "opaque") + exts[e]),
                  prefix + read_bytes(file));
    }
  }
  write_bytes(dir / "rgb_le.pfm", std::string{char(8), char(0)} + pfm(true, 3, 2, true, 0.1f));
  // 16-bit PNG, read as 8-bit views.
  const fs::path file = scratch / "v16.png";
  lf::WriteOptions w;
  w.png_bits = 16;
  lf::write_image(file, test_image(3, 3, true), w);
  write_bytes(dir / "png16.png", std::string{char(0), char(1)} + read_bytes(file));
}

void manifest_seeds(const fs::path& dir, const fs::path& ktx2_dir, const fs::path& scratch) {
  lf::CaptureOptions o;
  o.rows = 2;
  o.cols = 3;
  o.width = 4;
  o.height = 4;
  lf::write_synthetic_capture(scratch / "opaque.lf", lf::synth_backdrop(), o, true);
  write_bytes(dir / "opaque.json", read_bytes(scratch / "opaque.lf" / "lightfield.json"));
  o.color_space = lf::ColorSpace::Linear;
  lf::write_synthetic_capture(scratch / "alpha.lf", lf::synth_spheres(), o, false);
  write_bytes(dir / "alpha_linear.json", read_bytes(scratch / "alpha.lf" / "lightfield.json"));
  // Packed (a texture layout in the manifest), BC1 and BC3, and the textures they pack into.
  lf::PackOptions p;
  p.encoder = lf::BlockEncoder::StbHq;
  lf::pack_lightfield(scratch / "opaque.lf", p);
  write_bytes(dir / "packed_bc1.json", read_bytes(scratch / "opaque.lf" / "lightfield.json"));
  write_bytes(ktx2_dir / "packed_bc1.ktx2", read_bytes(scratch / "opaque.lf" / "texture.ktx2"));
  p.max_layers = 2;  // tiles several views to a layer
  lf::pack_lightfield(scratch / "alpha.lf", p);
  write_bytes(dir / "packed_bc3_tiled.json", read_bytes(scratch / "alpha.lf" / "lightfield.json"));
  write_bytes(ktx2_dir / "packed_bc3_tiled.ktx2",
              read_bytes(scratch / "alpha.lf" / "texture.ktx2"));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds CORPUS_DIR (tests/fuzz/corpus)\n");
    return 2;
  }
  try {
    const fs::path corpus = argv[1];
    const fs::path scratch = fs::temp_directory_path() / "lfedit-make-seeds";
    fs::remove_all(scratch);
    fs::create_directories(scratch);
    ktx2_seeds(corpus / "fuzz_ktx2");
    lut_seeds(corpus / "fuzz_lut");
    pfm_seeds(corpus / "fuzz_pfm");
    image_seeds(corpus / "fuzz_image", scratch);
    manifest_seeds(corpus / "fuzz_manifest", corpus / "fuzz_ktx2", scratch);
    fs::remove_all(scratch);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
