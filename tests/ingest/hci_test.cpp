// HCI benchmark ingest: parameters.cfg, the geometry it implies, ingest of a small HCI-format
// folder made here and of the real cotton scene (when ../shared/data is present), errors for
// missing, truncated and wrong-sized views, and the `lfedit ingest` / `lfedit info` commands.
#include <gtest/gtest.h>

#include <cstdio>

#include "ingest_support.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

std::string cam_name(int i) {
  char name[32];
  std::snprintf(name, sizeof name, "input_Cam%03d.png", i);
  return name;
}

const char* kSmallCfg =
    "[intrinsics]\n"
    "focal_length_mm = 50.0\n"
    "image_resolution_x_px = 8\n"
    "image_resolution_y_px = 6\n"
    "sensor_size_mm = 36.0   ; the larger side\n"
    "\n"
    "[extrinsics]\n"
    "num_cams_x = 3\n"
    "num_cams_y = 2\n"
    "baseline_mm = 10.0\n"
    "focus_distance_m = 2.0\n"
    "# extra keys are ignored\n"
    "fstop = 100.0\n";

Rgba small_pixel(int cam, int x, int y) {
  const float* t = srgb8_to_linear_table();
  return Rgba(t[(cam * 40 + x * 7) % 256], t[(y * 41) % 256], t[(x * y * 5 + cam) % 256], 1.0f);
}

// A 2 x 3 camera HCI-format scene of 8 x 6 views with exact 8-bit colours.
fs::path small_hci(const fs::path& dir) {
  const fs::path scene = dir / "scene";
  fs::create_directories(scene);
  write_text(scene / "parameters.cfg", kSmallCfg);
  for (int cam = 0; cam < 6; ++cam) {
    Image im(8, 6);
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 8; ++x) im.at(x, y) = small_pixel(cam, x, y);
    write_image(scene / cam_name(cam), im);
  }
  return scene;
}

HciParameters cotton_parameters() {
  HciParameters p;
  p.focal_length_mm = 100.0;
  p.sensor_size_mm = 35.0;
  p.width = p.height = 512;
  p.cams_x = p.cams_y = 9;
  p.baseline_mm = 25.0;
  p.focus_distance_m = 4.25;
  return p;
}

TEST(HciParameters, ReadsTheSmallScene) {
  const fs::path scene = small_hci(scratch_dir());
  const HciParameters p = read_hci_parameters(scene / "parameters.cfg");
  EXPECT_EQ(p.focal_length_mm, 50.0);
  EXPECT_EQ(p.sensor_size_mm, 36.0);
  EXPECT_EQ(p.width, 8);
  EXPECT_EQ(p.height, 6);
  EXPECT_EQ(p.cams_x, 3);
  EXPECT_EQ(p.cams_y, 2);
  EXPECT_EQ(p.baseline_mm, 10.0);
  EXPECT_EQ(p.focus_distance_m, 2.0);
}

TEST(HciParameters, ReadsCotton) {
  LF_REQUIRE_DATA("hci/cotton");
  const HciParameters p = read_hci_parameters(shared_data() / "hci" / "cotton" / "parameters.cfg");
  const HciParameters want = cotton_parameters();
  EXPECT_EQ(p.focal_length_mm, want.focal_length_mm);
  EXPECT_EQ(p.sensor_size_mm, want.sensor_size_mm);
  EXPECT_EQ(p.width, 512);
  EXPECT_EQ(p.height, 512);
  EXPECT_EQ(p.cams_x, 9);
  EXPECT_EQ(p.cams_y, 9);
  EXPECT_EQ(p.baseline_mm, 25.0);
  EXPECT_EQ(p.focus_distance_m, 4.25);
}

TEST(HciParameters, ErrorsNameFileLineAndKey) {
  const fs::path dir = scratch_dir();
  const fs::path cfg = dir / "parameters.cfg";
  auto with = [&](const std::string& from, const std::string& to) {
    std::string text = kSmallCfg;
    const size_t pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
    write_text(cfg, text);
    return error_of([&] { read_hci_parameters(cfg); });
  };
  const std::string f = cfg.string();
  EXPECT_EQ(with("baseline_mm = 10.0\n", ""), f + ": missing key 'baseline_mm'");
  EXPECT_EQ(with("focus_distance_m = 2.0", "focus_distance_m = far"),
            f + ":11: focus_distance_m: expected a number, got 'far'");
  EXPECT_EQ(with("num_cams_x = 3", "num_cams_x = 2.5"),
            f + ":8: num_cams_x: expected a whole number, got 2.5");
  EXPECT_EQ(with("num_cams_x = 3", "num_cams_x = 1000000"),
            f + ": num_cams_x x num_cams_y = 1000000 x 2 = 2000000 cameras, more than the 2^20 "
                "(1048576) lfedit takes");
  EXPECT_EQ(with("focal_length_mm = 50.0", "focal_length_mm = -50"),
            f + ":2: focal_length_mm: must be positive, got -50");
  EXPECT_EQ(with("[extrinsics]", "extrinsics"), f + ":7: expected 'key = value', got 'extrinsics'");
  EXPECT_EQ(error_of([&] { read_hci_parameters(dir / "absent.cfg"); }),
            (dir / "absent.cfg").string() + ": cannot open the HCI parameters file");
}

TEST(HciGeometry, CottonCamerasAndPlanes) {
  const LightFieldInfo info = hci_geometry(cotton_parameters());
  ASSERT_NO_THROW(info.validate("cotton"));
  ASSERT_EQ(info.view_count(), 81);
  EXPECT_EQ(info.color_space, ColorSpace::Srgb);
  EXPECT_EQ(info.alpha, AlphaMode::Opaque);
  // Camera 40 at the origin; camera (row, col) at x = (col - 4) * 0.025, y = (4 - row) * 0.025.
  const Vec3 c40 = info.camera_position(40);
  EXPECT_NEAR(glm::length(c40), 0.0, 1e-15);
  for (int row = 0; row < 9; ++row) {
    for (int col = 0; col < 9; ++col) {
      const Vec3 c = info.camera_position(row * 9 + col);
      EXPECT_NEAR(c.x, (col - 4) * 0.025, 1e-15);
      EXPECT_NEAR(c.y, (4 - row) * 0.025, 1e-15);
      EXPECT_EQ(c.z, 0.0);
    }
  }
  // UV: the camera box grown by half a baseline.
  EXPECT_NEAR(info.uv.origin.x, -0.1125, 1e-15);
  EXPECT_NEAR(info.uv.right.x, 0.225, 1e-15);
  EXPECT_NEAR(info.uv.up.y, 0.225, 1e-15);
  EXPECT_DOUBLE_EQ(info.views[0].a, 0.5 / 9);
  EXPECT_DOUBLE_EQ(info.views[0].b, 1.0 - 0.5 / 9);
  EXPECT_DOUBLE_EQ(info.views[8].a, 8.5 / 9);
  EXPECT_DOUBLE_EQ(info.views[80].b, 0.5 / 9);
  // ST at z = -4.25, half width 4.25 * 17.5 / 100.
  EXPECT_NEAR(info.st.origin.x, -0.74375, 1e-15);
  EXPECT_NEAR(info.st.origin.y, -0.74375, 1e-15);
  EXPECT_EQ(info.st.origin.z, -4.25);
  EXPECT_NEAR(info.st.right.x, 2 * 0.74375, 1e-15);
  EXPECT_NEAR(info.st.up.y, 2 * 0.74375, 1e-15);
}

TEST(HciGeometry, NonSquareImagesScaleTheShorterSide) {
  HciParameters p = cotton_parameters();
  p.width = 640;
  p.height = 480;
  const LightFieldInfo info = hci_geometry(p);
  EXPECT_NEAR(info.st.right.x, 2 * 0.74375, 1e-15);
  EXPECT_NEAR(info.st.up.y, 2 * 0.74375 * 0.75, 1e-15);
  p.width = 480;
  p.height = 640;
  const LightFieldInfo tall = hci_geometry(p);
  EXPECT_NEAR(tall.st.right.x, 2 * 0.74375 * 0.75, 1e-15);
  EXPECT_NEAR(tall.st.up.y, 2 * 0.74375, 1e-15);
}

TEST(HciIngest, SmallSceneBecomesALightFieldThatReproducesItsViews) {
  const fs::path dir = scratch_dir();
  const fs::path scene = small_hci(dir);
  IngestOptions quiet;
  quiet.quiet = true;
  const LightFieldInfo info = ingest_hci(scene, dir / "out.lf", quiet);
  EXPECT_EQ(info.rows, 2);
  EXPECT_EQ(info.cols, 3);
  EXPECT_EQ(info.provenance.source, "hci:" + fs::absolute(scene).lexically_normal().string());
  EXPECT_EQ(info.provenance.tool, "lfedit ingest hci");
  EXPECT_EQ(info.alpha, AlphaMode::Opaque);
  // ST: half width 2 * 18 / 50 = 0.72 across the 8 pixels, 0.54 across the 6.
  EXPECT_NEAR(info.st.right.x, 1.44, 1e-12);
  EXPECT_NEAR(info.st.up.y, 1.08, 1e-12);
  auto lf = LightField::open(dir / "out.lf");
  lf->load_all_views(Channels::Rgb);
  for (int cam = 0; cam < 6; ++cam) {
    for (int y = 0; y < 6; ++y) {
      for (int x = 0; x < 8; ++x) {
        ASSERT_EQ(lf->sample(pixel_ray(lf->info(), cam, x, y)), small_pixel(cam, x, y))
            << cam << " " << x << " " << y;
      }
    }
  }
  EXPECT_TRUE(hidden_entries(dir).empty());
}

TEST(HciIngest, MissingTruncatedOrWrongSizedViewsWriteNothing) {
  const fs::path dir = scratch_dir();
  const fs::path scene = small_hci(dir);
  IngestOptions quiet;
  quiet.quiet = true;
  const fs::path out = dir / "out.lf";

  fs::rename(scene / cam_name(4), dir / "aside.png");
  EXPECT_EQ(error_of([&] { ingest_hci(scene, out, quiet); }),
            scene.string() +
                ": 1 view of the 2x3 capture (parameters.cfg: num_cams_y = 2, num_cams_x = 3) "
                "missing: input_Cam004.png (row 1, col 1)");
  EXPECT_FALSE(fs::exists(out));

  const std::string bytes = read_text(dir / "aside.png");
  write_text(scene / cam_name(4), bytes.substr(0, bytes.size() * 2 / 3));
  std::string msg = error_of([&] { ingest_hci(scene, out, quiet); });
  EXPECT_EQ(msg.rfind((scene / "input_Cam004.png").string() + ": cannot read image: ", 0), 0u)
      << msg;
  EXPECT_FALSE(fs::exists(out));

  write_image(scene / cam_name(4), Image(6, 8, Rgba(1.0f)));
  msg = error_of([&] { ingest_hci(scene, out, quiet); });
  EXPECT_EQ(
      msg, (scene / "input_Cam004.png").string() + ": the view is 6x8 but parameters.cfg says 8x6");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(hidden_entries(dir).empty());

  fs::remove(scene / "parameters.cfg");
  msg = error_of([&] { ingest_hci(scene, out, quiet); });
  EXPECT_EQ(msg.rfind(scene.string() + ": no parameters.cfg; the HCI geometry needs", 0), 0u)
      << msg;
  msg = error_of([&] { ingest_hci(dir / "nowhere", out, quiet); });
  EXPECT_NE(msg.find("nowhere: not a folder"), std::string::npos) << msg;
}

// One ingest of the real scene (a few seconds), then its geometry and its pixels.
TEST(HciIngestCotton, IngestKeepsTheGeometryAndReproducesTheViews) {
  LF_REQUIRE_DATA("hci/cotton");
  const fs::path dir = scratch_dir();
  const fs::path cotton = shared_data() / "hci" / "cotton";
  IngestOptions quiet;
  quiet.quiet = true;
  ingest_hci(cotton, dir / "cotton.lf", quiet);
  EXPECT_TRUE(hidden_entries(dir).empty());

  const LightFieldInfo disk = read_manifest(dir / "cotton.lf" / "lightfield.json");
  EXPECT_EQ(disk.rows, 9);
  EXPECT_EQ(disk.cols, 9);
  EXPECT_EQ(disk.width, 512);
  EXPECT_EQ(disk.height, 512);
  EXPECT_NEAR(glm::length(disk.camera_position(40)), 0.0, 1e-15);
  EXPECT_NEAR(disk.st.right.x / 2, 0.74375, 1e-15);
  EXPECT_EQ(disk.st.origin.z, -4.25);
  EXPECT_DOUBLE_EQ(disk.views[0].a, 0.5 / 9);
  EXPECT_DOUBLE_EQ(disk.views[80].a, 8.5 / 9);
  EXPECT_DOUBLE_EQ(disk.views[80].b, 0.5 / 9);
  EXPECT_EQ(disk.provenance.tool, "lfedit ingest hci");
  EXPECT_EQ(disk.provenance.source.rfind("hci:", 0), 0u);
  EXPECT_TRUE(fs::exists(dir / "cotton.lf" / "views" / "r008_c008.png"));

  // The ray from a camera through a pixel centre reads that pixel of the input, in linear light
  // after the 8-bit round trip.
  auto lf = LightField::open(dir / "cotton.lf");
  lf->load_views({40, 0}, Channels::Rgb);
  EXPECT_EQ(lf->views_loaded(), 2);
  for (int cam : {40, 0}) {
    const Image want = read_image(cotton / cam_name(cam));
    float worst = 0.0f;
    for (int y = 0; y < 512; ++y) {
      for (int x = 0; x < 512; ++x) {
        const Rgba got = lf->sample(pixel_ray(lf->info(), cam, x, y));
        for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(got[c] - want.at(x, y)[c]));
      }
    }
    EXPECT_LE(worst, 1e-6f) << "camera " << cam;
  }
}

TEST(HciIngestCotton, AMissingViewIsNamedBeforeAnythingIsDecoded) {
  LF_REQUIRE_DATA("hci/cotton");
  // A copy of the scene made of links, one view left out.
  const fs::path dir = scratch_dir();
  const fs::path cotton = shared_data() / "hci" / "cotton";
  fs::create_directories(dir / "cotton");
  for (const auto& e : fs::directory_iterator(cotton)) {
    if (e.path().filename() == "input_Cam057.png") continue;
    fs::create_symlink(e.path(), dir / "cotton" / e.path().filename());
  }
  IngestOptions quiet;
  quiet.quiet = true;
  const std::string msg = error_of([&] { ingest_hci(dir / "cotton", dir / "out.lf", quiet); });
  EXPECT_EQ(msg, (dir / "cotton").string() +
                     ": 1 view of the 9x9 capture (parameters.cfg: num_cams_y = 9, num_cams_x = "
                     "9) missing: input_Cam057.png (row 6, col 3)");
  EXPECT_FALSE(fs::exists(dir / "out.lf"));
}

TEST(HciCommands, IngestAndInfoThroughTheProgram) {
  const fs::path dir = scratch_dir();
  const fs::path scene = small_hci(dir);
  const fs::path out = dir / "small.lf";
  auto r = run_lfedit("ingest hci '" + scene.string() + "' -o '" + out.string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + out.string() + ": 2x3 views of 8x6"), std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(out / "lightfield.json"));
  r = run_lfedit("info '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("grid          2 x 3 = 6 views"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("view size     8 x 6 texels"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lfedit ingest hci"), std::string::npos) << r.output;

  r = run_lfedit("ingest lytro '" + scene.string() + "' -o '" + (dir / "x.lf").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("unknown capture kind 'lytro' (lfedit ingest knows: hci, grid, "
                          "stanford, rig)"),
            std::string::npos)
      << r.output;
  r = run_lfedit("ingest hci '" + scene.string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("missing option -o"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.lf"));
}

}  // namespace
}  // namespace lf::test
