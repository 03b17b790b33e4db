#include "bad_input_fixtures.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "lf/pack.hpp"

namespace lf::test {

namespace fs = std::filesystem;

void write_text_file(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

std::string read_text_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void replace_in_file(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = read_text_file(file);
  const size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << file << " holds no '" << from << "':\n" << text.substr(0, 600);
    return;
  }
  text.replace(at, from.size(), to);
  write_text_file(file, text);
}

Capture bad_input_capture() {
  CaptureOptions o;
  o.rows = 2;
  o.cols = 3;
  o.spacing = 0.05;
  o.width = 16;
  o.height = 12;
  o.st_half_height = 0.375;  // square texels
  return render_capture(synth_backdrop(), o);
}

fs::path grid_view(const fs::path& dir, int row, int col, const std::string& ext) {
  char name[64];
  std::snprintf(name, sizeof name, "views/img_%02d_%02d.%s", row, col, ext.c_str());
  return dir / name;
}

fs::path write_grid_capture(const fs::path& dir, const Capture& cap, const std::string& ext,
                            int png_bits) {
  fs::create_directories(dir / "views");
  for (int v = 0; v < cap.info.view_count(); ++v) {
    const ViewInfo& view = cap.info.views[size_t(v)];
    WriteOptions w;
    w.png_bits = png_bits;
    write_image(grid_view(dir, view.row, view.col, ext), cap.views[size_t(v)], w);
  }
  const std::string space = ext == "exr" ? "linear" : "srgb";
  write_text_file(dir / "capture.json", R"({
  "format": "lfedit-grid",
  "images": "views/img_{row:02}_{col:02}.)" +
                                            ext + R"(",
  "grid": {"rows": )" + std::to_string(cap.info.rows) +
                                            R"(, "cols": )" + std::to_string(cap.info.cols) +
                                            R"(},
  "spacing": 0.05,
  "st": {"depth": 1.0, "half_width": 0.5},
  "color_space": ")" + space + R"(",
  "alpha": "opaque"
}
)");
  return dir / "capture.json";
}

std::string hci_view_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "input_Cam%03d.png", index);
  return name;
}

fs::path write_hci_capture(const fs::path& dir, const Capture& cap) {
  const fs::path scene = dir / "scene";
  fs::create_directories(scene);
  write_text_file(
      scene / "parameters.cfg",
      "[intrinsics]\nfocal_length_mm = 50.0\nimage_resolution_x_px = " +
          std::to_string(cap.info.width) +
          "\nimage_resolution_y_px = " + std::to_string(cap.info.height) +
          "\nsensor_size_mm = 36.0\n\n[extrinsics]\nnum_cams_x = " + std::to_string(cap.info.cols) +
          "\nnum_cams_y = " + std::to_string(cap.info.rows) +
          "\nbaseline_mm = 10.0\nfocus_distance_m = 2.0\n");
  for (int v = 0; v < cap.info.view_count(); ++v)
    write_image(scene / hci_view_name(v), cap.views[size_t(v)]);
  return scene;
}

fs::path write_stanford_capture(const fs::path& dir, const Capture& cap) {
  const fs::path out = dir / "stanford";
  fs::create_directories(out);
  for (int v = 0; v < cap.info.view_count(); ++v) {
    const Vec3 p = cap.info.camera_position(v);
    char name[96];
    std::snprintf(name, sizeof name, "out_%02d_%02d_%f_%f_.png", cap.info.views[size_t(v)].row,
                  cap.info.views[size_t(v)].col, -p.y * 1000.0, p.x * 1000.0);
    write_image(out / name, cap.views[size_t(v)]);
  }
  return out;
}

RigFiles write_rig_capture(const fs::path& dir, const Capture& cap) {
  RigFiles rf{dir / "rig.json", dir / "raw"};
  fs::create_directories(rf.images);
  std::string cameras;
  for (int v = 0; v < cap.info.view_count(); ++v) {
    const ViewInfo& view = cap.info.views[size_t(v)];
    const Vec3 eye = cap.info.camera_position(v);
    const std::string name = "cam" + std::to_string(v);
    write_image(rf.images / (name + ".png"), cap.views[size_t(v)]);
    char text[512];
    std::snprintf(text, sizeof text,
                  "%s{\"name\": \"%s\", \"image\": \"%s.png\", \"row\": %d, \"col\": %d, "
                  "\"position\": [%.17g, %.17g], "
                  "\"homography\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}",
                  v ? ",\n    " : "", name.c_str(), name.c_str(), view.row, view.col, eye.x, eye.y);
    cameras += text;
  }
  write_text_file(
      rf.rig, "{\"format\": \"lfedit-rig\", \"grid\": {\"rows\": " + std::to_string(cap.info.rows) +
                  ", \"cols\": " + std::to_string(cap.info.cols) +
                  "},\n  \"st\": {\"depth\": 1.0, \"half_width\": 0.5, "
                  "\"half_height\": 0.375},\n  \"view_size\": {\"width\": " +
                  std::to_string(cap.info.width) +
                  ", \"height\": " + std::to_string(cap.info.height) +
                  "},\n  \"cameras\": [\n    " + cameras + "]}\n");
  return rf;
}

fs::path write_small_lf(const fs::path& dir) {
  CaptureOptions c;
  c.rows = c.cols = 3;
  c.width = c.height = 8;
  const Capture cap = render_capture(synth_spheres(), c);
  write_lightfield(dir / "s.lf", cap.info, cap.views);
  return dir / "s.lf";
}

fs::path write_packed_lf(const fs::path& dir) {
  CaptureOptions c;
  c.rows = c.cols = 3;
  c.width = c.height = 8;
  const Capture cap = render_capture(synth_spheres(), c);
  write_lightfield(dir / "p.lf", cap.info, cap.views);
  PackOptions o;
  o.quiet = true;
  o.encoder = BlockEncoder::SquishRange;
  pack_lightfield(dir / "p.lf", o);
  return dir / "p.lf";
}

fs::path write_scene(const fs::path& dir, const std::string& name, const std::string& lf,
                     const std::string& expr) {
  const fs::path file = dir / (name + ".lfs");
  write_text_file(file, "lightfield s = load(\"" + lf + "\")\nrender " + expr + "\n");
  return file;
}

uint32_t read_u32(const fs::path& file, uint64_t at) {
  std::ifstream in(file, std::ios::binary);
  in.seekg(std::streamoff(at));
  std::array<unsigned char, 4> b{};
  in.read(reinterpret_cast<char*>(b.data()), 4);
  return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
}

namespace {
void write_bytes(const fs::path& file, uint64_t at, uint64_t value, int n) {
  std::fstream io(file, std::ios::binary | std::ios::in | std::ios::out);
  io.seekp(std::streamoff(at));
  for (int i = 0; i < n; ++i) io.put(char((value >> (8 * i)) & 0xFF));
  if (!io) ADD_FAILURE() << "cannot patch " << file << " at " << at;
}

uint32_t crc32(const std::string& bytes) {
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char ch : bytes) {
    c ^= ch;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

std::string be32(uint32_t v) {
  return {char(v >> 24), char((v >> 16) & 0xFF), char((v >> 8) & 0xFF), char(v & 0xFF)};
}
}  // namespace

void write_u32(const fs::path& file, uint64_t at, uint32_t value) {
  write_bytes(file, at, value, 4);
}
void write_u64(const fs::path& file, uint64_t at, uint64_t value) {
  write_bytes(file, at, value, 8);
}

void write_lying_png(const fs::path& file, uint32_t w, uint32_t h) {
  std::string png = "\x89PNG\r\n\x1a\n";
  const std::string ihdr = "IHDR" + be32(w) + be32(h) + std::string("\x08\x02\x00\x00\x00", 5);
  png += be32(13) + ihdr + be32(crc32(ihdr));
  // Whole chunks (a few bytes of IDAT, then IEND): only the header lies.
  const std::string idat = "IDAT" + std::string("\x78\x9c\x01\x02", 4);
  png += be32(4) + idat + be32(crc32(idat));
  png += be32(0) + "IEND" + be32(crc32("IEND"));
  write_text_file(file, png);
}

void write_float_exr(const fs::path& file, int w, int h, float (*value)(int x, int y, int c)) {
  std::vector<float> pixels(size_t(w) * size_t(h) * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        pixels[(size_t(y) * size_t(w) + size_t(x)) * 3 + size_t(c)] = value(x, y, c);
  auto out = OIIO::ImageOutput::create(file.string());
  ASSERT_TRUE(out) << OIIO::geterror();
  const OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::FLOAT);
  ASSERT_TRUE(out->open(file.string(), spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data())) << out->geterror();
  out->close();
}

std::vector<std::string> tree_listing(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it =
           fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    out.push_back(it->path().lexically_relative(dir).string());
    // Symlinks are listed, never followed (loops are part of the corpus).
    if (it->is_symlink()) it.disable_recursion_pending();
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace lf::test
