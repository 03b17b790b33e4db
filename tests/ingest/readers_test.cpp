// Capture readers on synthetic data made here: a Stanford archive folder (plain and
// lawnmower-ordered) and a grid manifest of the same views ingest to the same light field as
// the capture they came from; a rig of raw camera images with known homographies rectifies back
// to the ground truth; and bad input fails with an lf::Error naming the file and field, leaving
// no output behind.
#include "lf/readers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "ingest_support.hpp"
#include "lf/error.hpp"
#include "lf/synthetic.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

// 3 rows x 4 columns (so that a row/column mix-up shows) of 32 x 24 opaque views.
Capture small_capture() {
  CaptureOptions o;
  o.rows = 3;
  o.cols = 4;
  o.spacing = 0.05;
  o.width = 32;
  o.height = 24;
  o.st_half_height = 0.375;  // square texels
  return render_capture(synth_backdrop(), o);
}

// The archive's names: out_RR_CC_Y_X_.png, Y growing with RR (as the gantry runs), in mm.
// `lawnmower`: odd rows were shot right to left, so their CC index runs backwards.
fs::path write_stanford(const Capture& cap, const fs::path& dir, bool lawnmower) {
  fs::create_directories(dir);
  const LightFieldInfo& info = cap.info;
  for (int v = 0; v < info.view_count(); ++v) {
    const int row = info.views[size_t(v)].row, col = info.views[size_t(v)].col;
    const Vec3 p = info.camera_position(v);
    const int cc = lawnmower && row % 2 == 1 ? info.cols - 1 - col : col;
    char name[96];
    std::snprintf(name, sizeof name, "out_%02d_%02d_%f_%f_.png", row, cc, -p.y * 1000.0,
                  p.x * 1000.0);
    write_image(dir / name, cap.views[size_t(v)]);
  }
  return dir;
}

// The same capture with the archive's other conventions: JPEG files, X falling with CC and Y
// falling with RR, positions with a gantry offset (negative numbers in the names).
fs::path write_stanford_jpeg(const Capture& cap, const fs::path& dir) {
  fs::create_directories(dir);
  const LightFieldInfo& info = cap.info;
  for (int v = 0; v < info.view_count(); ++v) {
    const Vec3 p = info.camera_position(v);
    char name[96];
    std::snprintf(name, sizeof name, "out_%02d_%02d_%f_%f_.jpg", info.views[size_t(v)].row,
                  info.views[size_t(v)].col, p.y * 1000.0 - 859.738525,
                  -p.x * 1000.0 - 1022.898743);
    write_image(dir / name, cap.views[size_t(v)]);
  }
  return dir;
}

fs::path stanford_file(const fs::path& dir, int rr, int cc) {
  char prefix[32];
  std::snprintf(prefix, sizeof prefix, "out_%02d_%02d_", rr, cc);
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(prefix, 0) == 0) return e.path();
  ADD_FAILURE() << "no " << prefix << " in " << dir;
  return {};
}

fs::path write_grid(const Capture& cap, const fs::path& dir) {
  fs::create_directories(dir / "views");
  for (int v = 0; v < cap.info.view_count(); ++v) {
    char name[64];
    std::snprintf(name, sizeof name, "views/img_%02d_%02d.png", cap.info.views[size_t(v)].row,
                  cap.info.views[size_t(v)].col);
    write_image(dir / name, cap.views[size_t(v)]);
  }
  write_text(dir / "capture.json", R"({
    "format": "lfedit-grid",
    "images": "views/img_{row:02}_{col:02}.png",
    "grid": {"rows": 3, "cols": 4},
    "spacing": 0.05,
    "st": {"depth": 1.0, "half_width": 0.5},
    "color_space": "srgb",
    "alpha": "opaque"
  })");
  return dir / "capture.json";
}

void expect_rect_near(const Rect& a, const Rect& b, const char* what) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.origin[i], b.origin[i], 1e-9) << what;
    EXPECT_NEAR(a.right[i], b.right[i], 1e-9) << what;
    EXPECT_NEAR(a.up[i], b.up[i], 1e-9) << what;
  }
}

void expect_same_geometry(const LightFieldInfo& a, const LightFieldInfo& b) {
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.cols, b.cols);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  expect_rect_near(a.uv, b.uv, "uv");
  expect_rect_near(a.st, b.st, "st");
  ASSERT_EQ(a.views.size(), b.views.size());
  for (size_t i = 0; i < a.views.size(); ++i) {
    EXPECT_NEAR(a.views[i].a, b.views[i].a, 1e-9) << "view " << i;
    EXPECT_NEAR(a.views[i].b, b.views[i].b, 1e-9) << "view " << i;
  }
}

void expect_same_texels(const fs::path& a_dir, const fs::path& b_dir) {
  auto a = LightField::open(a_dir);
  auto b = LightField::open(b_dir);
  a->load_all_views(Channels::Rgba);
  b->load_all_views(Channels::Rgba);
  ASSERT_EQ(a->info().view_count(), b->info().view_count());
  for (int v = 0; v < a->info().view_count(); ++v)
    EXPECT_EQ(max_abs_diff(a->view_image(v), b->view_image(v)), 0.0f) << "view " << v;
}

TEST(ReadersTest, StanfordAndGridRoundTripToTheSameLightField) {
  const fs::path dir = scratch_dir();
  const Capture cap = small_capture();
  const fs::path plain = write_stanford(cap, dir / "stanford", false);
  const fs::path mowed = write_stanford(cap, dir / "lawnmower", true);
  const fs::path manifest = write_grid(cap, dir / "grid");

  IngestOptions quiet;
  quiet.quiet = true;
  StanfordOptions st;  // mm, ST plane 1 m away, half width 0.5 m: the capture's own
  const LightFieldInfo a = ingest_stanford(plain, dir / "a.lf", st, quiet);
  const LightFieldInfo b = ingest_stanford(mowed, dir / "b.lf", st, quiet);
  const LightFieldInfo c = ingest_grid(manifest, dir / "c.lf", quiet);
  expect_same_geometry(a, cap.info);
  expect_same_geometry(b, cap.info);
  expect_same_geometry(c, cap.info);
  EXPECT_EQ(a.alpha, AlphaMode::Opaque);
  EXPECT_EQ(c.alpha, AlphaMode::Opaque);
  expect_same_texels(dir / "a.lf", dir / "b.lf");
  expect_same_texels(dir / "a.lf", dir / "c.lf");
  // And the texels are the capture's, to 8-bit precision.
  auto lf = LightField::open(dir / "b.lf");
  lf->load_all_views(Channels::Rgba);
  for (int v = 0; v < cap.info.view_count(); ++v)
    EXPECT_GT(psnr_srgb(lf->view_image(v), cap.views[size_t(v)]), 45.0) << "view " << v;
}

TEST(ReadersTest, StanfordTakesJpegOffsetsAndEitherDirection) {
  const fs::path dir = scratch_dir();
  const Capture cap = small_capture();
  const fs::path in = write_stanford_jpeg(cap, dir / "in");
  EXPECT_TRUE(fs::exists(in / "out_00_00_-809.738525_-947.898743_.jpg"));
  const LightFieldInfo info = ingest_stanford(in, dir / "out.lf", {}, IngestOptions{true, {}});
  // The gantry's origin is arbitrary: the grid is centred in front of the ST rectangle.
  expect_same_geometry(info, cap.info);
  auto lf = LightField::open(dir / "out.lf");
  lf->load_all_views(Channels::Rgb);
  for (int v = 0; v < cap.info.view_count(); ++v)
    // Lossy JPEG (the writer's default quality) of a textured backdrop at 32 x 24 texels.
    EXPECT_GT(psnr_srgb(lf->view_image(v), cap.views[size_t(v)]), 24.0) << "view " << v;
}

TEST(ReadersTest, GridTakesPositionsFieldOfViewAndMattes) {
  const fs::path dir = scratch_dir();
  const Capture cap = small_capture();
  write_grid(cap, dir);
  fs::create_directories(dir / "mattes");
  std::string positions;
  for (int v = 0; v < cap.info.view_count(); ++v) {
    const Vec3 p = cap.info.camera_position(v);
    positions += (v ? ", [" : "[") + std::to_string(p.x) + ", " + std::to_string(p.y) + "]";
    // Code 64 in the file (the writer sRGB-encodes what it is given).
    const float code64 = srgb8_to_linear_table()[64];
    Image matte(cap.info.width, cap.info.height, Rgba(code64, code64, code64, 1.0f));
    char name[64];
    std::snprintf(name, sizeof name, "img_%02d_%02d.png", cap.info.views[size_t(v)].row,
                  cap.info.views[size_t(v)].col);
    write_image(dir / "mattes" / name, matte);
  }
  write_text(dir / "fov.json", R"({"images": "views/img_{row:02}_{col:02}.png",
    "grid": {"rows": 3, "cols": 4}, "positions": [)" +
                                   positions + R"(],
    "st": {"depth": 1.0, "fov_deg": 53.13010235415598}})");
  IngestOptions options;
  options.quiet = true;
  options.alpha_dir = dir / "mattes";
  const LightFieldInfo info = ingest_grid(dir / "fov.json", dir / "out.lf", options);
  expect_same_geometry(info, cap.info);
  EXPECT_EQ(info.alpha, AlphaMode::Straight);
  auto lf = LightField::open(dir / "out.lf");
  lf->load_all_views(Channels::Rgba);
  // Coverage is the code read linearly, not sRGB-decoded: 64 / 255.
  EXPECT_NEAR(lf->texel(5, 3, 3).a, 64.0f / 255.0f, 1.0f / 255.0f);
}

TEST(ReadersTest, GridPatternFields) {
  EXPECT_EQ(expand_grid_pattern("v/{row}_{col:03}_{index:02}.png", 2, 7, 10, "m"),
            "v/2_007_27.png");
  EXPECT_NE(error_of([] {
              expand_grid_pattern("{row:2}", 0, 0, 1, "m.json: images");
            }).find("m.json: images"),
            std::string::npos);
  EXPECT_NE(error_of([] { expand_grid_pattern("{cam}", 0, 0, 1, "m"); }).find("{cam}"),
            std::string::npos);
  EXPECT_NE(error_of([] { expand_grid_pattern("{row", 0, 0, 1, "m"); }).find("unmatched"),
            std::string::npos);
}

TEST(ReadersTest, StanfordMissingViewIsNamedAndNothingIsWritten) {
  const fs::path dir = scratch_dir();
  const fs::path in = write_stanford(small_capture(), dir / "in", true);
  fs::remove(stanford_file(in, 1, 2));
  const std::string msg = error_of([&] {
    ingest_stanford(in, dir / "out.lf", {}, IngestOptions{true, {}});
  });
  EXPECT_NE(msg.find("out_01_02_"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir / "out.lf"));
  EXPECT_TRUE(hidden_entries(dir).empty());
}

TEST(ReadersTest, StanfordViewsOfDifferentSizesAreNamed) {
  const fs::path dir = scratch_dir();
  const fs::path in = write_stanford(small_capture(), dir / "in", false);
  const fs::path odd = stanford_file(in, 2, 1);
  write_image(odd, Image(32, 20, Rgba(0.5f, 0.5f, 0.5f, 1.0f)));
  const std::string msg = error_of([&] {
    ingest_stanford(in, dir / "out.lf", {}, IngestOptions{true, {}});
  });
  EXPECT_NE(msg.find(odd.filename().string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("32x20"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir / "out.lf"));
  EXPECT_TRUE(hidden_entries(dir).empty());
}

TEST(ReadersTest, GridManifestBadFieldsAreNamed) {
  const fs::path dir = scratch_dir();
  const fs::path manifest = write_grid(small_capture(), dir);
  const std::string good = read_text(manifest);
  struct Case {
    std::string from, to, field;
  };
  const std::vector<Case> cases = {
      {R"("rows": 3)", R"("rows": "three")", "grid.rows"},
      {R"("spacing": 0.05)", R"("spacing": -0.05)", "spacing"},
      {R"("spacing": 0.05)", R"("spacing": [0.05])", "spacing"},
      {R"("depth": 1.0)", R"("depth": 0)", "st.depth"},
      {R"("alpha": "opaque")", R"("alpha": "none")", "alpha"},
      {R"({row:02})", R"({row:2})", "images"},
      {R"("half_width": 0.5)", R"("fov": 50)", "st"},
      // JSON has no infinity; the parser refuses 1e999 without a place: the message finds it.
      {R"("spacing": 0.05)", R"("spacing": 1e999)", "invalid JSON at line 5, column "},
      {R"("spacing": 0.05)", R"("spacing": -1e999)", "the number -1e999 does not fit a double"},
  };
  for (const Case& c : cases) {
    std::string text = good;
    text.replace(text.find(c.from), c.from.size(), c.to);
    write_text(manifest, text);
    const std::string msg = error_of([&] {
      ingest_grid(manifest, dir / "out.lf", IngestOptions{true, {}});
    });
    EXPECT_NE(msg.find(manifest.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.field), std::string::npos) << c.to << ": " << msg;
    EXPECT_FALSE(fs::exists(dir / "out.lf"));
  }
}

TEST(ReadersTest, IngestCommandsRun) {
  const fs::path dir = scratch_dir();
  const Capture cap = small_capture();
  const fs::path in = write_stanford(cap, dir / "in", true);
  const fs::path manifest = write_grid(cap, dir / "grid");
  CommandResult r = run_lfedit("ingest stanford '" + in.string() + "' -o '" +
                               (dir / "s.lf").string() + "' --units mm --st-depth 1 --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = run_lfedit("ingest grid '" + manifest.string() + "' -o '" + (dir / "g.lf").string() +
                 "' --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  expect_same_texels(dir / "s.lf", dir / "g.lf");
  r = run_lfedit("ingest stanford '" + in.string() + "' -o '" + (dir / "x.lf").string() +
                 "' --units furlongs");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--units"), std::string::npos) << r.output;
}

// The light field `lfedit ingest stanford IN -o OUT OPTIONS` writes, or null (a test failure).
std::shared_ptr<LightField> ingest_stanford_cli(const fs::path& in, const fs::path& out,
                                                const std::string& options) {
  const CommandResult r = run_lfedit("ingest stanford '" + in.string() + "' -o '" + out.string() +
                                     "' --quiet " + options);
  EXPECT_EQ(r.exit_code, 0) << options << ": " << r.output;
  if (r.exit_code != 0) return nullptr;
  return LightField::open(out);
}

TEST(ReadersTest, StanfordUnitsAndStHalfWidthScaleTheManifest) {
  const fs::path dir = scratch_dir();
  const Capture cap = small_capture();
  const fs::path in = write_stanford(cap, dir / "in", false);  // positions named in mm
  auto mm = ingest_stanford_cli(in, dir / "mm.lf", "--units mm");
  ASSERT_TRUE(mm);
  const LightFieldInfo& base = mm->info();
  // The same numbers read as cm, m, or 2 mm a unit: camera offsets 10, 1000 and 2 times larger.
  for (const auto& [units, factor] :
       std::vector<std::pair<std::string, double>>{{"cm", 10.0}, {"m", 1000.0}, {"0.002", 2.0}}) {
    auto lf = ingest_stanford_cli(in, dir / ("u" + units + ".lf"), "--units " + units);
    ASSERT_TRUE(lf) << units;
    ASSERT_EQ(lf->info().view_count(), base.view_count());
    for (int v = 1; v < base.view_count(); ++v) {
      const Vec3 want = factor * (base.camera_position(v) - base.camera_position(0));
      const Vec3 got = lf->info().camera_position(v) - lf->info().camera_position(0);
      EXPECT_NEAR(got.x, want.x, 1e-9 * factor) << units << " view " << v;
      EXPECT_NEAR(got.y, want.y, 1e-9 * factor) << units << " view " << v;
    }
  }
  // The ST rectangle's half width: 0.3 m instead of half the 1 m depth; square texels keep the
  // height in proportion.
  auto narrow = ingest_stanford_cli(in, dir / "narrow.lf", "--st-half-width 0.3");
  ASSERT_TRUE(narrow);
  EXPECT_NEAR(glm::length(narrow->info().st.right) / glm::length(base.st.right), 0.6, 1e-9);
  EXPECT_NEAR(glm::length(narrow->info().st.up) / glm::length(base.st.up), 0.6, 1e-9);
  EXPECT_NEAR(glm::length(base.st.right), 1.0, 1e-9);  // 2 x 0.5 m by default
  // The option is only for stanford, and a bad number is named.
  const fs::path manifest = write_grid(cap, dir / "grid");
  CommandResult r = run_lfedit("ingest grid '" + manifest.string() + "' -o '" +
                               (dir / "g.lf").string() + "' --st-half-width 0.3");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--st-half-width: only for lfedit ingest stanford"), std::string::npos)
      << r.output;
  r = run_lfedit("ingest stanford '" + in.string() + "' -o '" + (dir / "b.lf").string() +
                 "' --st-half-width wide");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--st-half-width: expected a number, got 'wide'"), std::string::npos)
      << r.output;
}

TEST(ReadersTest, GridAlphaFolderFromTheCommandLine) {
  const fs::path dir = scratch_dir();
  const Capture cap = small_capture();
  const fs::path manifest = write_grid(cap, dir);
  fs::create_directories(dir / "mattes");
  const float code64 = srgb8_to_linear_table()[64];  // code 64 in the file
  for (int v = 0; v < cap.info.view_count(); ++v) {
    char name[64];
    std::snprintf(name, sizeof name, "img_%02d_%02d.png", cap.info.views[size_t(v)].row,
                  cap.info.views[size_t(v)].col);
    write_image(dir / "mattes" / name,
                Image(cap.info.width, cap.info.height, Rgba(code64, code64, code64, 1.0f)));
  }
  const CommandResult r =
      run_lfedit("ingest grid '" + manifest.string() + "' -o '" + (dir / "out.lf").string() +
                 "' --alpha '" + (dir / "mattes").string() + "' -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("with alpha"), std::string::npos) << r.output;
  auto lf = LightField::open(dir / "out.lf");
  EXPECT_EQ(lf->info().alpha, AlphaMode::Straight);
  lf->load_all_views(Channels::Rgba);
  for (int v = 0; v < lf->info().view_count(); ++v)
    EXPECT_NEAR(lf->texel(v, 7, 5).a, 64.0f / 255.0f, 0.5f / 255.0f) << "view " << v;
  // A missing matte is named.
  fs::remove(dir / "mattes" / "img_01_02.png");
  const CommandResult missing =
      run_lfedit("ingest grid '" + manifest.string() + "' -o '" + (dir / "out2.lf").string() +
                 "' --alpha '" + (dir / "mattes").string() + "' -q");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("img_01_02.png"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(dir / "out2.lf"));
}

// ---- ingest rig -------------------------------------------------------------------------------

using Mat3 = std::array<double, 9>;  // row-major

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        c[size_t(r * 3 + j)] += a[size_t(r * 3 + k)] * b[size_t(k * 3 + j)];
  return c;
}

Mat3 shift(double dx, double dy) { return {1, 0, dx, 0, 1, dy, 0, 0, 1}; }

std::string json_matrix(const Mat3& m) {
  char text[512];
  std::snprintf(text, sizeof text,
                "[[%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g]]", m[0], m[1],
                m[2], m[3], m[4], m[5], m[6], m[7], m[8]);
  return text;
}

constexpr int kRaw = 48;   // raw camera images are 48 x 48
constexpr int kView = 32;  // the ST rectangle is 32 x 32 texels

// A soft-edged, smoothly textured card on the ST plane and a soft sphere in front: alpha and
// parallax, and detail the 32-texel views resolve.
SynthScene rig_scene() {
  SynthScene scene;
  SynthPlane card;
  card.rect = Rect::from_center(Vec3(0.0, 0.0, -1.0), Vec3(0.4, 0.0, 0.0), Vec3(0.0, 0.4, 0.0));
  card.texture.kind = SynthTexture::Kind::Smooth;
  card.texture.color0 = Rgba(0.9f, 0.6f, 0.2f, 1.0f);
  card.texture.color1 = Rgba(0.1f, 0.3f, 0.8f, 1.0f);
  card.texture.period = 0.35;
  card.soft_edge = 0.12;
  card.opacity = 0.9f;
  scene.planes.push_back(card);
  SynthSphere ball;
  ball.center = Vec3(0.05, -0.05, -0.8);
  ball.radius = 0.16;
  ball.texture.kind = SynthTexture::Kind::Smooth;
  ball.texture.color0 = Rgba(0.2f, 0.8f, 0.3f, 1.0f);
  ball.texture.color1 = Rgba(0.9f, 0.9f, 0.9f, 1.0f);
  ball.texture.period = 0.3;
  ball.soft_edge = 0.4;
  scene.spheres.push_back(ball);
  return scene;
}

// Camera v's known homography (raw corner-pixel coordinates to ST texel coordinates): a scale
// of 0.75, a rotation and a keystone that differ per camera, about the image centres.
Mat3 rig_homography(int v) {
  const double angle = (v - 4) * 0.04, scale = 0.75;
  const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
  const Mat3 rotate{c, -s, 0, s, c, 0, 0, 0, 1};
  const Mat3 keystone{1, 0, 0, 0, 1, 0, 0.0015 * ((v % 3) - 1), 0.001 * ((v / 3) - 1), 1};
  return mul(shift(kView / 2.0, kView / 2.0),
             mul(rotate, mul(keystone, shift(-kRaw / 2.0, -kRaw / 2.0))));
}

struct RigCase {
  Capture truth;
  fs::path rig;
  fs::path images;
};

// Raw images are the analytic scene seen through each homography (the inverse warp of the
// ground truth, made without any resampling), and RIG.json holds the forward homographies.
RigCase write_rig(const fs::path& dir, const SynthScene& scene = rig_scene()) {
  RigCase rc;
  CaptureOptions o;
  o.rows = o.cols = 3;
  o.spacing = 0.05;
  o.width = o.height = kView;
  rc.truth = render_capture(scene, o);
  rc.images = dir / "raw";
  fs::create_directories(rc.images);
  const LightFieldInfo& info = rc.truth.info;
  std::string cameras;
  for (int v = 0; v < info.view_count(); ++v) {
    const Mat3 h = rig_homography(v);
    const Vec3 eye = info.camera_position(v);
    Image raw(kRaw, kRaw);
    for (int y = 0; y < kRaw; ++y) {
      for (int x = 0; x < kRaw; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w = h[6] * px + h[7] * py + h[8];
        const double s = (h[0] * px + h[1] * py + h[2]) / w;
        const double t = (h[3] * px + h[4] * py + h[5]) / w;
        const Vec3 target = info.st.at(s / kView, 1.0 - t / kView);
        raw.at(x, y) = scene.radiance(Ray{eye, target - eye});
      }
    }
    char name[32];
    std::snprintf(name, sizeof name, "cam%d.png", v);
    write_image(rc.images / name, raw);
    char head[256];
    std::snprintf(head, sizeof head,
                  "%s{\"name\": \"cam%d\", \"image\": \"%s\", \"row\": %d, \"col\": %d, "
                  "\"position\": [%.17g, %.17g], \"homography\": ",
                  v ? ",\n    " : "", v, name, v / 3, v % 3, eye.x, eye.y);
    cameras += head + json_matrix(h) + "}";
  }
  rc.rig = dir / "rig.json";
  write_text(rc.rig, R"({"format": "lfedit-rig", "grid": {"rows": 3, "cols": 3},
  "st": {"depth": 1.0, "half_width": 0.5, "half_height": 0.5},
  "view_size": {"width": 32, "height": 32}, "calibration_rms_px": 0.25,
  "cameras": [
    )" + cameras + "]}\n");
  return rc;
}

TEST(ReadersTest, RigRectifiesKnownHomographiesToTheGroundTruth) {
  const fs::path dir = scratch_dir();
  const RigCase rc = write_rig(dir);
  RigReport report;
  const LightFieldInfo info =
      ingest_rig(rc.rig, rc.images, dir / "out.lf", IngestOptions{true, {}}, &report);
  const int w = report.x1 - report.x0, h = report.y1 - report.y0;
  // Rotations of up to 9 degrees and the keystones cost a few texels at each side.
  EXPECT_GE(w, 22);
  EXPECT_GE(h, 22);
  EXPECT_LE(w, kView - 2);
  EXPECT_EQ(info.width, w);
  EXPECT_EQ(info.height, h);
  EXPECT_EQ(info.alpha, AlphaMode::Straight);
  ASSERT_TRUE(info.provenance.calibration_rms_px.has_value());
  EXPECT_EQ(*info.provenance.calibration_rms_px, 0.25);
  ASSERT_EQ(report.cameras.size(), 9u);
  for (const RigCameraReport& c : report.cameras) {
    EXPECT_GT(c.coverage, 0.6) << c.name;
    EXPECT_LT(c.condition, 1e4) << c.name;
  }
  // The cropped ST rectangle is the truth's, cut at texel boundaries.
  const Rect& full = rc.truth.info.st;
  const Rect expect{full.at(double(report.x0) / kView, 1.0 - double(report.y1) / kView),
                    full.right * (double(w) / kView), full.up * (double(h) / kView)};
  expect_rect_near(info.st, expect, "st");
  expect_rect_near(info.uv, rc.truth.info.uv, "uv");

  auto lf = LightField::open(dir / "out.lf");
  lf->load_all_views(Channels::Rgba);
  double worst = HUGE_VAL;
  for (int v = 0; v < info.view_count(); ++v) {
    Image truth(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        truth.at(x, y) = rc.truth.views[size_t(v)].at(report.x0 + x, report.y0 + y);
    const double psnr = psnr_srgb(lf->view_image(v), truth);
    EXPECT_GE(psnr, 38.0) << "view " << v;
    worst = std::min(worst, psnr);
  }
  RecordProperty("worst_psnr_db", std::to_string(worst));
  std::printf("rig: common rectangle %dx%d of %dx%d, worst view PSNR %.1f dB\n", w, h, kView, kView,
              worst);
  EXPECT_NE(report.summary().find("common ST rectangle"), std::string::npos);
}

// Warping premultiplied colour filters colour and coverage with the same weights, so a white
// card's soft edge stays white wherever it has coverage: no dark fringe from the clear (and
// colourless) pixels around it, which a warp of straight colour would blend in.
TEST(ReadersTest, RigSoftEdgesTakeNoDarkFringe) {
  SynthScene scene;
  SynthPlane card;
  card.rect = Rect::from_center(Vec3(0.0, 0.0, -1.0), Vec3(0.3, 0.0, 0.0), Vec3(0.0, 0.3, 0.0));
  card.soft_edge = 0.15;
  scene.planes.push_back(card);  // solid white
  const fs::path dir = scratch_dir();
  const RigCase rc = write_rig(dir, scene);
  ingest_rig(rc.rig, rc.images, dir / "out.lf", IngestOptions{true, {}});
  auto lf = LightField::open(dir / "out.lf");
  lf->load_all_views(Channels::Rgba);
  int edge_texels = 0;
  for (int v = 0; v < lf->info().view_count(); ++v) {
    const Image view = lf->view_image(v);
    for (const Rgba& p : view.pixels) {
      if (p.a < 0.05f || p.a > 0.95f) continue;
      ++edge_texels;
      EXPECT_GT(p.r / p.a, 0.97f) << "view " << v << " alpha " << p.a;
    }
  }
  EXPECT_GT(edge_texels, 100);
}

TEST(ReadersTest, RigBadHomographiesAreNamed) {
  const fs::path dir = scratch_dir();
  const RigCase rc = write_rig(dir);
  const std::string good = read_text(rc.rig);
  const std::string old = json_matrix(rig_homography(4));
  ASSERT_NE(good.find(old), std::string::npos);
  struct Case {
    std::string matrix, why;
  };
  const std::vector<Case> cases = {
      {"[[1, 2, 3], [2, 4, 6], [0, 0, 1]]", "singular"},      // rank 2
      {"[[1, 0, 0], [0, 1e-14, 0], [0, 0, 1]]", "singular"},  // condition 1e14
      {"[[1, 0, 0], [0, 1, 0], [0.0625, 0, 1]]",
       "infinity"},  // its horizon s = 16 cuts the rectangle
      {"[[1, 0, 0], [0, 1, 0]]", "3 rows"},
  };
  for (const Case& c : cases) {
    std::string text = good;
    text.replace(text.find(old), old.size(), c.matrix);
    write_text(rc.rig, text);
    const std::string msg = error_of([&] {
      ingest_rig(rc.rig, rc.images, dir / "out.lf", IngestOptions{true, {}});
    });
    EXPECT_NE(msg.find(rc.rig.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("cameras[4].homography"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.why), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(dir / "out.lf"));
  }
}

TEST(ReadersTest, RigCommandPrintsTheCommonRectangle) {
  const fs::path dir = scratch_dir();
  const RigCase rc = write_rig(dir);
  const CommandResult r = run_lfedit("ingest rig '" + rc.rig.string() + "' '" + rc.images.string() +
                                     "' -o '" + (dir / "o.lf").string() + "' --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("common ST rectangle"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "o.lf" / "lightfield.json"));
}

TEST(ReadersTest, RigAlphaFolderFromTheCommandLine) {
  const fs::path dir = scratch_dir();
  const RigCase rc = write_rig(dir);
  // Mattes of the raw images' size and names, coverage 128 / 255 everywhere: rectified, the
  // views' alpha is that, where without them it is the scene's soft edges.
  fs::create_directories(dir / "mattes");
  const float code128 = srgb8_to_linear_table()[128];
  for (int v = 0; v < 9; ++v)
    write_image(dir / "mattes" / ("cam" + std::to_string(v) + ".png"),
                Image(kRaw, kRaw, Rgba(code128, code128, code128, 1.0f)));
  const std::string base =
      "ingest rig '" + rc.rig.string() + "' '" + rc.images.string() + "' -q -o '";
  CommandResult r = run_lfedit(base + (dir / "matte.lf").string() + "' --alpha '" +
                               (dir / "mattes").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_lfedit(base + (dir / "plain.lf").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto matte = LightField::open(dir / "matte.lf"), plain = LightField::open(dir / "plain.lf");
  matte->load_all_views(Channels::Rgba);
  plain->load_all_views(Channels::Rgba);
  EXPECT_EQ(matte->info().alpha, AlphaMode::Straight);
  float worst = 0.0f, plain_spread = 0.0f;
  const int w = matte->info().width, h = matte->info().height;
  for (int v = 0; v < 9; ++v)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        worst = std::max(worst, std::abs(matte->texel(v, x, y).a - 128.0f / 255.0f));
        plain_spread = std::max(plain_spread, std::abs(plain->texel(v, x, y).a - 128.0f / 255.0f));
      }
  EXPECT_LE(worst, 1.0f / 255.0f);
  EXPECT_GT(plain_spread, 0.1f);  // the mattes, not the images, gave that alpha
}

}  // namespace
}  // namespace lf::test
