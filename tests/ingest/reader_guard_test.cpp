// Readers that never guess silently: HCI's view files against its grid, HCI without
// parameters.cfg, a config's missing keys all at once, Stanford's holes and stray images, rig
// images RIG.json does not name, existing outputs refused unless --force (and then replaced
// whole), and provenance that records the input as the user gave it.
#include <gtest/gtest.h>

#include <cstdio>

#include "ingest_support.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

std::string guard_cam_name(int i) {
  char name[32];
  std::snprintf(name, sizeof name, "input_Cam%03d.png", i);
  return name;
}

std::string cfg_text(int cams_x, int cams_y, int width, int height) {
  return "[intrinsics]\nfocal_length_mm = 50.0\nimage_resolution_x_px = " + std::to_string(width) +
         "\nimage_resolution_y_px = " + std::to_string(height) +
         "\nsensor_size_mm = 36.0\n[extrinsics]\nnum_cams_x = " + std::to_string(cams_x) +
         "\nnum_cams_y = " + std::to_string(cams_y) +
         "\nbaseline_mm = 10.0\nfocus_distance_m = 2.0\n";
}

// Camera i's view: every texel holds the 8-bit value of i (exact through PNG), so a view read
// back names the file it came from.
float cam_value(int i) { return srgb8_to_linear_table()[(i * 3 + 7) % 256]; }
Rgba cam_pixel(int i, int x, int y) {
  const float* t = srgb8_to_linear_table();
  return Rgba(cam_value(i), t[(x * 30) % 256], t[(y * 40) % 256], 1.0f);
}

// An HCI-format folder of `count` views of w x h, with a parameters.cfg when cfg is not empty.
fs::path hci_folder(const fs::path& scene, int count, int w, int h, const std::string& cfg) {
  fs::create_directories(scene);
  if (!cfg.empty()) write_text(scene / "parameters.cfg", cfg);
  for (int i = 0; i < count; ++i) {
    Image im(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) im.at(x, y) = cam_pixel(i, x, y);
    write_image(scene / guard_cam_name(i), im);
  }
  return scene;
}

IngestOptions quiet_with(std::vector<std::string>* warnings) {
  IngestOptions o;
  o.quiet = true;
  o.warnings = warnings;
  return o;
}

// The working directory changed for one test and put back.
struct InDirectory {
  fs::path old = fs::current_path();
  explicit InDirectory(const fs::path& dir) { fs::current_path(dir); }
  ~InDirectory() { fs::current_path(old); }
};

// The issue's case: parameters.cfg says 7 cameras across (a 9x7 grid of 63) beside 81 views.
TEST(HciGuard, NineBySevenOverEightyOneViewsListsTheEighteenExtras) {
  const fs::path dir = scratch_dir();
  const fs::path scene = hci_folder(dir / "scene", 81, 4, 3, cfg_text(7, 9, 4, 3));
  std::vector<std::string> warnings;
  const std::string msg =
      error_of([&] { ingest_hci(scene, dir / "out.lf", quiet_with(&warnings)); });
  EXPECT_EQ(msg, scene.string() +
                     ": 18 input_CamNNN.png files beyond the 9x7 capture (parameters.cfg: "
                     "num_cams_y = 9, num_cams_x = 7): input_Cam063.png \u2026 input_Cam080.png "
                     "(check the grid; --allow-extra ingests the first 63 and leaves them out)");
  EXPECT_FALSE(fs::exists(dir / "out.lf"));
  EXPECT_TRUE(warnings.empty());

  // --allow-extra: a warning naming them, and a 9x7 light field of the first 63, row-major.
  IngestOptions extra = quiet_with(&warnings);
  extra.allow_extra = true;
  const LightFieldInfo info = ingest_hci(scene, dir / "out.lf", extra);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], scene.string() +
                             ": 18 input_CamNNN.png files beyond the 9x7 capture (parameters.cfg: "
                             "num_cams_y = 9, num_cams_x = 7): input_Cam063.png \u2026 "
                             "input_Cam080.png, left out");
  EXPECT_EQ(info.rows, 9);
  EXPECT_EQ(info.cols, 7);
  auto lf = LightField::open(dir / "out.lf");
  lf->load_all_views(Channels::Rgb);
  ASSERT_EQ(lf->info().view_count(), 63);
  for (int v = 0; v < 63; ++v) {
    const ViewInfo& view = lf->info().views[size_t(v)];
    EXPECT_EQ(view.row * 7 + view.col, v);
    EXPECT_EQ(lf->view_image(v).at(1, 1).r, cam_value(v)) << "view " << v;
  }
  EXPECT_TRUE(hidden_entries(dir).empty());

  // The same through the program: exit 1 with the message, then 0 with the warning.
  const std::string cmd =
      "ingest hci '" + scene.string() + "' -o '" + (dir / "cli.lf").string() + "' --quiet";
  CommandResult r = run_lfedit(cmd);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("lfedit ingest: " + msg), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "cli.lf"));
  r = run_lfedit(cmd + " --allow-extra");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: " + warnings[0]), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("9x7 views of 4x3"), std::string::npos) << r.output;
}

TEST(HciGuard, MissingViewsAreListedAllAtOnceAndAllowExtraDoesNotHideThem) {
  const fs::path dir = scratch_dir();
  const fs::path scene = hci_folder(dir / "scene", 9, 4, 3, cfg_text(3, 3, 4, 3));
  for (int i : {1, 2, 3, 7}) fs::remove(scene / guard_cam_name(i));
  IngestOptions extra = quiet_with(nullptr);
  extra.allow_extra = true;
  EXPECT_EQ(error_of([&] { ingest_hci(scene, dir / "out.lf", extra); }),
            scene.string() +
                ": 4 views of the 3x3 capture (parameters.cfg: num_cams_y = 3, num_cams_x = 3) "
                "missing: input_Cam001.png \u2026 input_Cam003.png, input_Cam007.png");
  EXPECT_FALSE(fs::exists(dir / "out.lf"));

  // A view of another size is named before anything is decoded or written.
  hci_folder(scene, 9, 4, 3, "");
  write_image(scene / guard_cam_name(5), Image(3, 4, Rgba(1.0f)));
  EXPECT_EQ(error_of([&] { ingest_hci(scene, dir / "out.lf", extra); }),
            (scene / guard_cam_name(5)).string() + ": the view is 3x4 but parameters.cfg says 4x3");
  EXPECT_FALSE(fs::exists(dir / "out.lf"));
  EXPECT_TRUE(hidden_entries(dir).empty());
}

TEST(HciGuard, ConfigMissingThreeKeysIsOneMessageNamingAllThree) {
  const fs::path dir = scratch_dir();
  std::string text = cfg_text(3, 3, 4, 3);
  for (const std::string line :
       {"focal_length_mm = 50.0\n", "baseline_mm = 10.0\n", "focus_distance_m = 2.0\n"}) {
    text.erase(text.find(line), line.size());
  }
  const fs::path scene = hci_folder(dir / "scene", 9, 4, 3, text);
  const fs::path cfg = scene / "parameters.cfg";
  EXPECT_EQ(error_of([&] { ingest_hci(scene, dir / "out.lf", quiet_with(nullptr)); }),
            cfg.string() +
                ": missing keys 'focal_length_mm', 'baseline_mm', 'focus_distance_m' (add them to "
                "the file, or give --focal-mm MM, --baseline-mm MM, --focus-m M on the command "
                "line)");
  EXPECT_EQ(error_of([&] { read_hci_parameters(cfg); }),
            cfg.string() + ": missing keys 'focal_length_mm', 'baseline_mm', 'focus_distance_m'");
  // Flags fill what the file lacks; what is still missing is named alone.
  HciOverrides two;
  two.focal_length_mm = 50.0;
  two.focus_distance_m = 2.0;
  EXPECT_EQ(error_of([&] { ingest_hci(scene, dir / "out.lf", quiet_with(nullptr), two); }),
            cfg.string() +
                ": missing key 'baseline_mm' (add it to the file, or give --baseline-mm MM on the "
                "command line)");
  two.baseline_mm = 10.0;
  const LightFieldInfo info = ingest_hci(scene, dir / "out.lf", quiet_with(nullptr), two);
  EXPECT_EQ(info.rows, 3);
  EXPECT_NEAR(info.st.right.x, 2 * 2.0 * 18.0 / 50.0, 1e-12);  // half width focus * 18 / 50
  EXPECT_NEAR(info.uv.right.x, 3 * 0.010, 1e-15);

  // One grid key without the other is not guessed around.
  std::string one = cfg_text(3, 3, 4, 3);
  one.erase(one.find("num_cams_y = 3\n"), std::string("num_cams_y = 3\n").size());
  write_text(cfg, one);
  EXPECT_EQ(error_of([&] { ingest_hci(scene, dir / "one.lf", quiet_with(nullptr)); }),
            cfg.string() +
                ": has num_cams_x but not num_cams_y: add it, or give the grid with --grid "
                "ROWSxCOLS");
  EXPECT_FALSE(fs::exists(dir / "one.lf"));
}

// Without parameters.cfg: the error says what is needed and how to give it; the four flags
// (and --grid where the view count is not square) give the same light field as the file.
TEST(HciGuard, NoConfigPlusTheFourFlagsMatchesTheConfig) {
  const fs::path dir = scratch_dir();
  const fs::path with = hci_folder(dir / "with", 6, 8, 6, cfg_text(3, 2, 8, 6));
  const fs::path bare = hci_folder(dir / "bare", 6, 8, 6, "");
  const LightFieldInfo want = ingest_hci(with, dir / "with.lf", quiet_with(nullptr));

  EXPECT_EQ(error_of([&] { ingest_hci(bare, dir / "bare.lf", quiet_with(nullptr)); }),
            bare.string() +
                ": no parameters.cfg; the HCI geometry needs 'focal_length_mm', 'sensor_size_mm', "
                "'baseline_mm', 'focus_distance_m': give --focal-mm MM, --sensor-mm MM, "
                "--baseline-mm MM, --focus-m M on the command line (the image size comes from "
                "the views, the grid from --grid ROWSxCOLS or a square view count), or write " +
                (bare / "parameters.cfg").string() + " with those keys");
  const std::string flags = " --focal-mm 50 --sensor-mm 36 --baseline-mm 10 --focus-m 2 --quiet";
  const std::string cmd =
      "ingest hci '" + bare.string() + "' -o '" + (dir / "bare.lf").string() + "'" + flags;
  CommandResult r = run_lfedit(cmd);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("lfedit ingest: " + bare.string() +
                          ": 6 input_CamNNN.png views are not a square grid, and there is no "
                          "parameters.cfg: give the grid with --grid ROWSxCOLS"),
            std::string::npos)
      << r.output;
  r = run_lfedit(cmd + " --grid 2x3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const LightFieldInfo got = read_manifest(dir / "bare.lf" / "lightfield.json");
  EXPECT_EQ(manifest_to_json(got).substr(0, manifest_to_json(got).find("\"provenance\"")),
            manifest_to_json(want).substr(0, manifest_to_json(want).find("\"provenance\"")));
  EXPECT_EQ(got.rows, 2);
  EXPECT_EQ(got.cols, 3);
  EXPECT_EQ(got.width, 8);
  EXPECT_EQ(got.height, 6);

  // A square count needs no --grid: 9 views are 3x3, the same as a config saying so.
  const fs::path square = hci_folder(dir / "square", 9, 4, 4, "");
  const fs::path square_cfg = hci_folder(dir / "square_cfg", 9, 4, 4, cfg_text(3, 3, 4, 4));
  HciOverrides four;
  four.focal_length_mm = 50.0;
  four.sensor_size_mm = 36.0;
  four.baseline_mm = 10.0;
  four.focus_distance_m = 2.0;
  const LightFieldInfo a = ingest_hci(square, dir / "a.lf", quiet_with(nullptr), four);
  const LightFieldInfo b = ingest_hci(square_cfg, dir / "b.lf", quiet_with(nullptr));
  EXPECT_EQ(manifest_to_json(a).substr(0, manifest_to_json(a).find("\"provenance\"")),
            manifest_to_json(b).substr(0, manifest_to_json(b).find("\"provenance\"")));
  // A flag overrides the file.
  four.baseline_mm = 20.0;
  const LightFieldInfo c = ingest_hci(square_cfg, dir / "c.lf", quiet_with(nullptr), four);
  EXPECT_NEAR(c.uv.right.x, 2 * b.uv.right.x, 1e-15);
}

// Re-ingesting onto an existing NAME.lf: refused without --force (nothing touched, the packed
// texture still there); with --force a failed ingest leaves the old one whole, a good one
// replaces it whole (the old texture gone, no temporaries left).
TEST(IngestForce, ExistingOutputIsRefusedUnlessForceAndThenReplacedWhole) {
  const fs::path dir = scratch_dir();
  const fs::path scene = hci_folder(dir / "scene", 9, 8, 8, cfg_text(3, 3, 8, 8));
  const fs::path out = dir / "out.lf";
  const std::string ingest =
      "ingest hci '" + scene.string() + "' -o '" + out.string() + "' --quiet";
  ASSERT_EQ(run_lfedit(ingest).exit_code, 0);
  ASSERT_EQ(run_lfedit("pack '" + out.string() + "' --format rgba8 --quiet").exit_code, 0);
  ASSERT_TRUE(fs::exists(out / "texture.ktx2"));
  const std::string manifest = read_text(out / "lightfield.json");
  const std::string texture = read_text(out / "texture.ktx2");

  CommandResult r = run_lfedit(ingest);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("lfedit ingest: " + out.string() + " exists; --force replaces it"),
            std::string::npos)
      << r.output;
  // Every kind refuses before reading its input (here none of them exists).
  for (const std::string& kind : {std::string("grid nowhere.json"), std::string("stanford nowhere"),
                                  std::string("rig nowhere.json nowhere")}) {
    r = run_lfedit("ingest " + kind + " -o '" + out.string() + "/'");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("lfedit ingest: " + out.string() + " exists; --force replaces it"),
              std::string::npos)
        << kind << ": " << r.output;
  }
  EXPECT_EQ(error_of([&] { ingest_hci(scene, out, quiet_with(nullptr)); }),
            out.string() + " exists; --force replaces it");
  EXPECT_EQ(read_text(out / "lightfield.json"), manifest);
  EXPECT_EQ(read_text(out / "texture.ktx2"), texture);

  // --force with a view that cannot be decoded: the old light field stays as it was.
  const std::string good = read_text(scene / guard_cam_name(8));
  write_text(scene / guard_cam_name(8), good.substr(0, good.size() / 2));
  r = run_lfedit(ingest + " --force");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(read_text(out / "lightfield.json"), manifest);
  EXPECT_EQ(read_text(out / "texture.ktx2"), texture);
  EXPECT_TRUE(hidden_entries(dir).empty());

  // --force with a good capture (another baseline): replaced, the old texture gone.
  write_text(scene / guard_cam_name(8), good);
  r = run_lfedit(ingest + " --force --baseline-mm 20");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "texture.ktx2"));
  const LightFieldInfo now = read_manifest(out / "lightfield.json");
  EXPECT_FALSE(now.texture.has_value());
  EXPECT_NEAR(now.uv.right.x, 3 * 0.020, 1e-15);
  EXPECT_TRUE(hidden_entries(dir).empty());
  auto lf = LightField::open(out);
  lf->load_all_views(Channels::Rgb);
  for (int v = 0; v < 9; ++v) EXPECT_EQ(lf->view_image(v).at(3, 3).r, cam_value(v)) << v;
}

// A 2x3 Stanford folder of 4x3 views: out_RR_CC_Y_X_.png, positions in mm.
fs::path stanford_folder(const fs::path& in) {
  fs::create_directories(in);
  for (int rr = 0; rr < 2; ++rr) {
    for (int cc = 0; cc < 3; ++cc) {
      char name[64];
      std::snprintf(name, sizeof name, "out_%02d_%02d_%d.000000_%d.000000_.png", rr, cc, -50 * rr,
                    50 * cc);
      Image im(4, 3);
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 4; ++x) im.at(x, y) = cam_pixel(rr * 3 + cc, x, y);
      write_image(in / name, im);
    }
  }
  return in;
}

TEST(StanfordGuard, HolesAreListedAndStrayImagesNeedAllowExtra) {
  const fs::path dir = scratch_dir();
  const fs::path in = stanford_folder(dir / "in");
  write_image(in / "thumbnail.png", Image(2, 2, Rgba(1.0f)));
  write_text(in / "README.txt", "not an image, not a view");
  std::vector<std::string> warnings;
  EXPECT_EQ(error_of([&] { ingest_stanford(in, dir / "out.lf", {}, quiet_with(&warnings)); }),
            in.string() +
                ": 1 image file not named out_RR_CC_Y_X_: thumbnail.png (--allow-extra leaves "
                "them out)");
  IngestOptions extra = quiet_with(&warnings);
  extra.allow_extra = true;
  const LightFieldInfo info = ingest_stanford(in, dir / "out.lf", {}, extra);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            in.string() + ": 1 image file not named out_RR_CC_Y_X_: thumbnail.png, left out");
  EXPECT_EQ(info.rows, 2);
  EXPECT_EQ(info.cols, 3);

  fs::remove(in / "out_00_01_0.000000_50.000000_.png");
  fs::remove(in / "out_01_02_-50.000000_100.000000_.png");
  EXPECT_EQ(error_of([&] { ingest_stanford(in, dir / "holes.lf", {}, extra); }),
            in.string() +
                ": the 2x3 grid (every RR with every CC found) misses 2 views: out_00_01_*, "
                "out_01_02_*");
  EXPECT_FALSE(fs::exists(dir / "holes.lf"));
}

// A 2x2 rig of 8x8 images whose homographies are the identity, in `images`.
fs::path rig_files(const fs::path& dir, const fs::path& images) {
  fs::create_directories(images);
  std::string cameras;
  for (int v = 0; v < 4; ++v) {
    const std::string name = "cam" + std::to_string(v) + ".png";
    Image im(8, 8);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) im.at(x, y) = cam_pixel(v, x, y);
    write_image(images / name, im);
    char cam[256];
    std::snprintf(cam, sizeof cam,
                  "%s{\"image\": \"%s\", \"row\": %d, \"col\": %d, \"position\": [%g, %g], "
                  "\"homography\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}",
                  v ? ", " : "", name.c_str(), v / 2, v % 2, v % 2 ? 0.05 : -0.05,
                  v / 2 ? -0.05 : 0.05);
    cameras += cam;
  }
  const fs::path rig = dir / "RIG.json";
  write_text(rig, std::string(R"({"grid": {"rows": 2, "cols": 2},
    "st": {"depth": 1.0, "half_width": 0.5, "half_height": 0.5},
    "view_size": {"width": 8, "height": 8}, "cameras": [)") +
                      cameras + "]}\n");
  return rig;
}

TEST(RigGuard, ImagesRigJsonDoesNotNameAreAWarningNamingThem) {
  const fs::path dir = scratch_dir();
  const fs::path images = dir / "images";
  const fs::path rig = rig_files(dir, images);
  std::vector<std::string> warnings;
  ingest_rig(rig, images, dir / "clean.lf", quiet_with(&warnings));
  EXPECT_TRUE(warnings.empty()) << warnings[0];

  write_image(images / "shot_b.png", Image(8, 8, Rgba(1.0f)));
  write_image(images / "board_01.png", Image(8, 8, Rgba(1.0f)));
  write_text(images / "matte.json", "{}");  // not an image: not named
  const LightFieldInfo info = ingest_rig(rig, images, dir / "out.lf", quiet_with(&warnings));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], images.string() + ": 2 images that " + rig.string() +
                             " does not name, left out: board_01.png, shot_b.png");
  EXPECT_EQ(info.rows, 2);
  EXPECT_EQ(info.cols, 2);
}

// Found with fuzz_rig under UBSan: a grid of 10^6 x 10^6 cameras overflowed int while the
// camera count was being compared and reported. The grid is bounded as the grid reader's is.
TEST(RigGuard, AGridOfAbsurdlyManyCamerasIsAnErrorNamingTheGrid) {
  const fs::path dir = scratch_dir();
  const fs::path images = dir / "images";
  const fs::path rig = rig_files(dir, images);
  std::string json = read_text(rig);
  json.replace(json.find(R"("rows": 2, "cols": 2)"), 20, R"("rows": 1000000, "cols": 1000000)");
  write_text(rig, json);
  EXPECT_EQ(error_of([&] { ingest_rig(rig, images, dir / "out.lf", quiet_with(nullptr)); }),
            rig.string() + ": grid: more than 2^20 cameras");
  EXPECT_FALSE(fs::exists(dir / "out.lf"));
}

// Provenance records the input as given: relative stays relative (lexically normal), never the
// machine's absolute path.
TEST(ProvenanceSource, RecordsTheInputAsTheUserGaveIt) {
  const fs::path dir = scratch_dir();
  hci_folder(dir / "scene", 9, 4, 4, cfg_text(3, 3, 4, 4));
  stanford_folder(dir / "stanford");
  rig_files(dir / "rig", dir / "rig" / "images");
  const InDirectory here(dir);
  EXPECT_EQ(ingest_hci("./scene/../scene/", "hci.lf", quiet_with(nullptr)).provenance.source,
            "hci:scene");
  EXPECT_EQ(ingest_stanford("stanford", "stanford.lf", {}, quiet_with(nullptr)).provenance.source,
            "stanford:stanford");
  EXPECT_EQ(
      ingest_rig("rig/./RIG.json", "rig/images", "rig.lf", quiet_with(nullptr)).provenance.source,
      "rig:rig/RIG.json");
  EXPECT_EQ(read_manifest(dir / "hci.lf" / "lightfield.json").provenance.source, "hci:scene");
  // The program says the same.
  const CommandResult r = run_lfedit("ingest hci '" + (dir / "scene").string() + "' -o '" +
                                     (dir / "abs.lf").string() + "' --quiet");
  EXPECT_NE(r.output.find("from hci:" + (dir / "scene").string()), std::string::npos) << r.output;
  const CommandResult rel = run_lfedit("ingest hci scene/ -o rel.lf --quiet");
  EXPECT_EQ(rel.exit_code, 0) << rel.output;
  EXPECT_NE(rel.output.find("from hci:scene\n"), std::string::npos) << rel.output;
  EXPECT_EQ(read_manifest(dir / "rel.lf" / "lightfield.json").provenance.source, "hci:scene");
}

}  // namespace
}  // namespace lf::test
