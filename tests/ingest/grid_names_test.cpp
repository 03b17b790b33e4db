// Grid manifests that name the views as users have them: pattern offsets, "files" lists and
// "match" expressions with the positions in the names, checked against what is on disk. Every
// view is a small constant-colour image of its own, so which file ended in which (row, col) is
// read back from the light field's texels.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "ingest_support.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

// An 8x8 opaque view of a colour of its own for tag k < 729 (channels 1/8 apart in sRGB).
Image tagged_view(int k) {
  auto level = [](int d) { return float(d) / 8.0f; };
  return Image(8, 8, Rgba(level(k % 9), level(k / 9 % 9), level(k / 81 % 9), 1.0f));
}

void write_tagged(const fs::path& file, int k) {
  fs::create_directories(file.parent_path());
  write_image(file, tagged_view(k));
}

IngestOptions quiet_options(bool allow_extra = false) {
  IngestOptions o;
  o.quiet = true;
  o.allow_extra = allow_extra;
  return o;
}

// Every view of `lf_dir` holds the texels of expected[v] (row-major).
void expect_views_from(const fs::path& lf_dir, const std::vector<fs::path>& expected) {
  auto lf = LightField::open(lf_dir);
  ASSERT_EQ(size_t(lf->info().view_count()), expected.size());
  lf->load_all_views(Channels::Rgba);
  for (int v = 0; v < lf->info().view_count(); ++v) {
    EXPECT_LT(max_abs_diff(lf->view_image(v), read_image(expected[size_t(v)])), 2e-3f)
        << "view " << v << " (row " << v / lf->info().cols << ", col " << v % lf->info().cols
        << ") should come from " << expected[size_t(v)];
  }
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string name_rc(const char* prefix, int r, int c, const char* ext = ".png") {
  char name[64];
  std::snprintf(name, sizeof name, "%s%02d_%02d%s", prefix, r, c, ext);
  return name;
}

// 81 files of a 9x9 capture; the manifest says 8x8.
fs::path write_81_over_64(const fs::path& dir) {
  for (int r = 0; r < 9; ++r)
    for (int c = 0; c < 9; ++c) write_tagged(dir / "views" / name_rc("img_", r, c), r * 9 + c);
  write_text(dir / "capture.json", R"({"images": "views/img_{row:02}_{col:02}.png",
    "grid": {"rows": 8, "cols": 8}, "spacing": 0.01, "st": {"depth": 1.0, "half_width": 0.5}})");
  return dir / "capture.json";
}

TEST(GridNamesTest, ExtraFilesAreAnErrorListingThem) {
  const fs::path dir = scratch_dir();
  const fs::path manifest = write_81_over_64(dir);
  const std::string msg = error_of([&] { ingest_grid(manifest, dir / "out.lf", quiet_options()); });
  EXPECT_TRUE(has(msg, manifest.string() + ": images: it names 64 views (8x8) but there are 17 "
                                           "image files in the views' folder that it does not "
                                           "name: img_00_08.png, img_01_08.png"))
      << msg;
  EXPECT_TRUE(has(msg, "img_08_00.png")) << msg;
  EXPECT_TRUE(has(msg, "img_08_08.png")) << msg;
  EXPECT_FALSE(has(msg, "img_07_07.png")) << msg;  // named: not an extra
  EXPECT_TRUE(has(msg, "--allow-extra")) << msg;
  EXPECT_FALSE(fs::exists(dir / "out.lf"));

  // The command line says the same and writes nothing.
  const CommandResult r = run_lfedit("ingest grid '" + manifest.string() + "' -o '" +
                                     (dir / "cli.lf").string() + "' --quiet");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(has(r.output, "17 image files")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "cli.lf"));
}

TEST(GridNamesTest, AllowExtraWarnsNamingThemAndIngestsTheNamedViews) {
  const fs::path dir = scratch_dir();
  const fs::path manifest = write_81_over_64(dir);
  GridReport report;
  testing::internal::CaptureStderr();
  const LightFieldInfo info = ingest_grid(manifest, dir / "out.lf", quiet_options(true), &report);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(info.rows, 8);
  EXPECT_EQ(info.cols, 8);
  EXPECT_EQ(info.view_count(), 64);
  EXPECT_EQ(report.extra.size(), 17u);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_TRUE(has(err, "warning: " + manifest.string() +
                           ": images: ingesting the 64 views (8x8) it names and leaving 17 image "
                           "files in the views' folder that it does not name: img_00_08.png"))
      << err;
  EXPECT_TRUE(has(err, "img_08_08.png")) << err;
  std::vector<fs::path> expected;
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 8; ++c) expected.push_back(dir / "views" / name_rc("img_", r, c));
  expect_views_from(dir / "out.lf", expected);

  const CommandResult cli = run_lfedit("ingest grid '" + manifest.string() + "' -o '" +
                                       (dir / "cli.lf").string() + "' --allow-extra --quiet");
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_TRUE(has(cli.output, "warning: ")) << cli.output;
  EXPECT_TRUE(has(cli.output, "img_08_03.png")) << cli.output;
}

// A Lytro decode's sub-aperture views, numbered from 1: 2067_01_01.png ... 2067_03_03.png.
TEST(GridNamesTest, PatternOffsetsReadOneBasedNames) {
  EXPECT_EQ(expand_grid_pattern("v_{row+1:02}_{col+1}_{index-1:03}.png", 2, 3, 4, "m"),
            "v_03_4_010.png");
  EXPECT_TRUE(has(error_of([] { expand_grid_pattern("{index-1}", 0, 0, 3, "m.json: images"); }),
                  "m.json: images: field {index-1} gives -1 for row 0, col 0"));
  EXPECT_TRUE(has(error_of([] { expand_grid_pattern("{row+x}", 0, 0, 3, "m.json: images"); }),
                  "m.json: images: field {row+x}: expected an offset like {row+1}"));

  const fs::path dir = scratch_dir();
  std::vector<fs::path> expected;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      expected.push_back(dir / name_rc("2067_", r + 1, c + 1));
      write_tagged(expected.back(), r * 3 + c);
    }
  }
  write_text(dir / "lytro.json", R"({"images": "2067_{row+1:02}_{col+1:02}.png",
    "grid": {"rows": 3, "cols": 3}, "spacing": 0.001, "st": {"depth": 1.0, "fov_deg": 40}})");
  GridReport report;
  ingest_grid(dir / "lytro.json", dir / "out.lf", quiet_options(), &report);
  EXPECT_EQ(report.files, expected);
  expect_views_from(dir / "out.lf", expected);

  // The same folder through a 0-based pattern: the views it names that are not there, and the
  // files it does not name, in one message.
  write_text(dir / "zero.json", R"({"images": "2067_{row:02}_{col:02}.png",
    "grid": {"rows": 3, "cols": 3}, "spacing": 0.001, "st": {"depth": 1.0, "fov_deg": 40}})");
  const std::string msg =
      error_of([&] { ingest_grid(dir / "zero.json", dir / "zero.lf", quiet_options(true)); });
  EXPECT_TRUE(has(msg, (dir / "zero.json").string() +
                           ": images: 5 of the 9 views (3x3) it names are missing: "
                           "2067_00_00.png (row 0, col 0), 2067_00_01.png (row 0, col 1)"))
      << msg;
  EXPECT_TRUE(has(msg, "5 image files in the views' folder that it does not name")) << msg;
  EXPECT_TRUE(has(msg, "2067_03_03.png")) << msg;
  EXPECT_FALSE(fs::exists(dir / "zero.lf"));
}

TEST(GridNamesTest, FilesListIsRowMajor) {
  const fs::path dir = scratch_dir();
  const std::vector<std::string> names = {"top left.png", "top right.png", "bottom left.png",
                                          "bottom right.png"};
  std::vector<fs::path> expected;
  for (size_t i = 0; i < names.size(); ++i) {
    expected.push_back(dir / "shots" / names[i]);
    write_tagged(expected.back(), int(i) + 5);
  }
  const std::string head = R"({"folder": "shots", "grid": {"rows": 2, "cols": 2},
    "spacing": [0.02, 0.03], "st": {"depth": 2.0, "half_width": 1.0}, "files": )";
  write_text(dir / "m.json",
             head + R"(["top left.png", "top right.png", "bottom left.png", "bottom right.png"]})");
  GridReport report;
  const LightFieldInfo info = ingest_grid(dir / "m.json", dir / "out.lf", quiet_options(), &report);
  EXPECT_EQ(report.files, expected);
  expect_views_from(dir / "out.lf", expected);
  EXPECT_NEAR(info.camera_position(1).x, 0.01, 1e-9);   // top right
  EXPECT_NEAR(info.camera_position(1).y, 0.015, 1e-9);  // row 0 is the top
  EXPECT_EQ(info.provenance.axes, "x right, y up (from the grid order: col 0 left, row 0 top)");

  struct Case {
    std::string files, part;
  };
  const std::vector<Case> cases = {
      {R"(["top left.png", "top right.png", "bottom left.png"])",
       ": files: expected 4 file names (grid 2x2, row-major), got 3"},
      {R"(["top left.png", "top right.png", "bottom left.png", "top left.png"])",
       ": files[3]: \"top left.png\" is also files[0]"},
      {R"(["top left.png", "top right.png", "bottom left.png", "gone.png"])",
       ": files: 1 of the 4 views (2x2) it names are missing: gone.png (row 1, col 1); there "
       "are 1 image files in the views' folder that it does not name: bottom right.png"},
  };
  for (const Case& c : cases) {
    write_text(dir / "bad.json", head + c.files + "}");
    const std::string msg =
        error_of([&] { ingest_grid(dir / "bad.json", dir / "bad.lf", quiet_options()); });
    EXPECT_TRUE(has(msg, (dir / "bad.json").string() + c.part)) << msg;
    EXPECT_FALSE(fs::exists(dir / "bad.lf"));
  }
}

// A rendered capture of 3 rows x 4 columns, Camera_RR_CC_Y_X_50_36.png with the positions in
// millimetres in the names: camera (r, c) at x = (c - 1.5) * 20 mm, y = (1 - r) * 30 mm (y up),
// shifted by (7, -4) mm so that no axis is symmetric.
struct Rendered {
  static constexpr int rows = 3, cols = 4;
  static double x_mm(int c) { return (c - 1.5) * 20.0 + 7.0; }
  static double y_mm(int r) { return (1 - r) * 30.0 - 4.0; }
};

// Writes the capture; `y_sign` -1 writes y growing downward; `row_number`/`col_number` give the
// numbers in the names. Returns the files in the light field's row-major order.
std::vector<fs::path> write_rendered(const fs::path& dir, double y_sign,
                                     const std::function<int(int, int)>& row_number,
                                     const std::function<int(int, int)>& col_number) {
  std::vector<fs::path> files;
  for (int r = 0; r < Rendered::rows; ++r) {
    for (int c = 0; c < Rendered::cols; ++c) {
      char name[96];
      std::snprintf(name, sizeof name, "Camera_%02d_%02d_%.3f_%.3f_50_36.png", row_number(r, c),
                    col_number(r, c), y_sign * Rendered::y_mm(r), Rendered::x_mm(c));
      files.push_back(dir / name);
      write_tagged(files.back(), r * Rendered::cols + c);
    }
  }
  write_text(dir / "readme.txt", "not a view");
  return files;
}

std::string rendered_manifest(const char* y_axis) {
  return std::string(
             R"({"match": "Camera_(?<row>\\d+)_(?<col>\\d+)_(?<y>-?[0-9.]+)_(?<x>-?[0-9.]+)_.*\\.png",
    "units": 0.001, "axes": {"x": "right", "y": ")") +
         y_axis + R"("}, "st": {"depth": 1.0, "fov_deg": 61.9}})";
}

void expect_rendered_geometry(const LightFieldInfo& info) {
  ASSERT_EQ(info.rows, Rendered::rows);
  ASSERT_EQ(info.cols, Rendered::cols);
  for (int r = 0; r < Rendered::rows; ++r) {
    for (int c = 0; c < Rendered::cols; ++c) {
      const Vec3 p = info.camera_position(info.view_index(r, c));
      EXPECT_NEAR(p.x, Rendered::x_mm(c) * 0.001, 1e-9) << r << ", " << c;
      EXPECT_NEAR(p.y, Rendered::y_mm(r) * 0.001, 1e-9) << r << ", " << c;
    }
  }
}

TEST(GridNamesTest, PositionsInTheNamesUnderBothAxisConventions) {
  const fs::path dir = scratch_dir();
  auto same_r = [](int r, int) { return r; };
  auto same_c = [](int, int c) { return c; };
  const std::vector<fs::path> up = write_rendered(dir / "up", 1.0, same_r, same_c);
  const std::vector<fs::path> down = write_rendered(dir / "down", -1.0, same_r, same_c);
  write_text(dir / "up" / "capture.json", rendered_manifest("up"));
  write_text(dir / "down" / "capture.json", rendered_manifest("down"));

  GridReport up_report, down_report;
  testing::internal::CaptureStderr();
  const LightFieldInfo a =
      ingest_grid(dir / "up" / "capture.json", dir / "up.lf", quiet_options(), &up_report);
  const LightFieldInfo b =
      ingest_grid(dir / "down" / "capture.json", dir / "down.lf", quiet_options(), &down_report);
  const std::string err = testing::internal::GetCapturedStderr();
  expect_rendered_geometry(a);
  expect_rendered_geometry(b);
  EXPECT_TRUE(up_report.warnings.empty());  // the numbers run as the positions do
  EXPECT_TRUE(down_report.warnings.empty());
  expect_views_from(dir / "up.lf", up);
  expect_views_from(dir / "down.lf", down);
  // The top-left view is the camera with the largest y (up), the most negative name (down).
  EXPECT_EQ(a.camera_position(0).y, b.camera_position(0).y);
  EXPECT_EQ(down_report.files[0].filename().string(), "Camera_00_00_-26.000_-23.000_50_36.png");
  EXPECT_EQ(up_report.files[0].filename().string(), "Camera_00_00_26.000_-23.000_50_36.png");
  // The stray file is listed as ignored, the manifest is not.
  ASSERT_EQ(up_report.ignored.size(), 1u);
  EXPECT_EQ(up_report.ignored[0].filename(), "readme.txt");
  EXPECT_TRUE(has(err, "match: 1 files do not match and are ignored: readme.txt")) << err;
  // How x and y were read is in the manifest and in `lfedit info`.
  EXPECT_EQ(b.provenance.axes, "x right, y up (from the names: x right, y down, 0.001 m per unit)");
  EXPECT_EQ(a.provenance.axes, "x right, y up (from the names: x right, y up, 0.001 m per unit)");
  const std::string described = describe_lightfield(*LightField::open(dir / "down.lf"));
  EXPECT_TRUE(
      has(described, "  axes          x right, y up (from the names: x right, y down, 0.001 m"))
      << described;
}

TEST(GridNamesTest, NumbersRunningTheOtherWayAreReorderedAndSaid) {
  const fs::path dir = scratch_dir();
  // Rows numbered from 1 at the bottom, cols numbered from the right.
  const std::vector<fs::path> flipped = write_rendered(
      dir / "flipped", -1.0, [](int r, int) { return Rendered::rows - r; },
      [](int, int c) { return Rendered::cols - 1 - c; });
  write_text(dir / "flipped" / "capture.json", rendered_manifest("down"));
  GridReport report;
  testing::internal::CaptureStderr();
  const LightFieldInfo info =
      ingest_grid(dir / "flipped" / "capture.json", dir / "flipped.lf", quiet_options(), &report);
  const std::string err = testing::internal::GetCapturedStderr();
  expect_rendered_geometry(info);
  expect_views_from(dir / "flipped.lf", flipped);
  ASSERT_EQ(report.warnings.size(), 2u);
  EXPECT_TRUE(has(err,
                  "match: the col numbers in the names grow to the left (x falls with col "
                  "number): the columns are placed by x, col 0 the leftmost camera"))
      << err;
  EXPECT_TRUE(has(err,
                  "match: the row numbers in the names grow upward (y grows with row "
                  "number): the rows are placed by y, row 0 the top camera"))
      << err;
  EXPECT_TRUE(has(info.provenance.axes, "; placed by position, not by the row/col numbers"));

  // Lawnmower rows: the col numbers run backwards on row 1 only.
  const std::vector<fs::path> mowed = write_rendered(
      dir / "mowed", 1.0, [](int r, int) { return r; },
      [](int r, int c) { return r == 1 ? Rendered::cols - 1 - c : c; });
  write_text(dir / "mowed" / "capture.json", rendered_manifest("up"));
  testing::internal::CaptureStderr();
  const LightFieldInfo m =
      ingest_grid(dir / "mowed" / "capture.json", dir / "mowed.lf", quiet_options(), &report);
  const std::string err2 = testing::internal::GetCapturedStderr();
  expect_rendered_geometry(m);
  expect_views_from(dir / "mowed.lf", mowed);
  EXPECT_TRUE(has(err2,
                  "match: 4 of the 12 views are placed by their positions elsewhere than "
                  "their row/col numbers say (e.g. Camera_01_00_-4.000_37.000_50_36.png: "
                  "row 1, col 0 by its numbers, row 1, col 3 of the grid by position)"))
      << err2;
}

TEST(GridNamesTest, NamesThatDoNotFormAGridAreErrorsNamingTheFiles) {
  const fs::path dir = scratch_dir();
  auto same_r = [](int r, int) { return r; };
  auto same_c = [](int, int c) { return c; };
  const fs::path manifest = dir / "v" / "capture.json";
  auto check = [&](const std::string& part) {
    const std::string msg =
        error_of([&] { ingest_grid(manifest, dir / "out.lf", quiet_options()); });
    EXPECT_TRUE(has(msg, manifest.string() + ": match: " + part)) << msg;
    EXPECT_FALSE(fs::exists(dir / "out.lf"));
  };
  std::vector<fs::path> files = write_rendered(dir / "v", 1.0, same_r, same_c);
  write_text(manifest, rendered_manifest("up"));

  // One camera 12 mm (0.6 of a cell) right of its column: it falls among column 3's.
  const fs::path moved = files[6];  // row 1, col 2 at x = 17 mm
  const fs::path shifted = dir / "v" / "Camera_01_02_-4.000_29.000_50_36.png";
  fs::rename(moved, shifted);
  check(
      "the positions in the names do not form a grid of 4 columns of 3 cameras: column 2 (x "
      "from 0.017 to 0.017 m) holds 2: Camera_00_02_26.000_17.000_50_36.png, "
      "Camera_02_02_-34.000_17.000_50_36.png; column 3 (x from 0.029 to 0.037 m) holds 4: "
      "Camera_01_02_-4.000_29.000_50_36.png, Camera_00_03_26.000_37.000_50_36.png");
  fs::rename(shifted, moved);
  // 8 mm (0.4 of a cell) off is more than a quarter cell from its column's mean.
  const fs::path far = dir / "v" / "Camera_01_02_-4.000_25.000_50_36.png";
  fs::rename(moved, far);
  check(
      "the positions in the names do not form a grid of 4 columns of 3 cameras: "
      "Camera_01_02_-4.000_25.000_50_36.png at x = 0.025 m is more than a quarter cell");
  // 4 mm off is jitter: snapped to the column's mean x.
  const fs::path jitter = dir / "v" / "Camera_01_02_-4.000_21.000_50_36.png";
  fs::rename(far, jitter);
  const LightFieldInfo snapped = ingest_grid(manifest, dir / "snapped.lf", quiet_options());
  EXPECT_NEAR(snapped.camera_position(snapped.view_index(1, 2)).x, (17.0 + 17.0 + 21.0) / 3e3,
              1e-9);
  EXPECT_NEAR(snapped.camera_position(snapped.view_index(0, 2)).x, (17.0 + 17.0 + 21.0) / 3e3,
              1e-9);
  fs::rename(jitter, moved);

  // Two cameras at one place (row 1, col 3 moved onto row 1, col 2), each number still a cell.
  const fs::path twin = dir / "v" / "Camera_01_03_-4.000_17.000_50_36.png";
  fs::rename(files[7], twin);
  check(
      "the positions in the names do not form a grid of 4 columns of 3 cameras: column 2 (x "
      "from 0.017 to 0.017 m) holds 4: ");
  fs::rename(twin, files[7]);

  // Two files with one (row, col), and a cell without a file.
  write_tagged(dir / "v" / "Camera_02_01_-34.000_0.000_50_36.png", 99);
  check(
      "Camera_02_01_-34.000_-3.000_50_36.png and Camera_02_01_-34.000_0.000_50_36.png are "
      "both row 2, col 1");
  fs::remove(dir / "v" / "Camera_02_01_-34.000_0.000_50_36.png");
  fs::remove(files[11]);
  check(
      "1 of the 12 views of the 3x4 grid the names give have no file: row 2, col 3 (as the "
      "names number them)");
  write_tagged(files[11], 11);

  // "grid" is checked against the names.
  std::string text = rendered_manifest("up");
  text.insert(1, R"("grid": {"rows": 4, "cols": 4}, )");
  write_text(manifest, text);
  check("grid.rows is 4 but the names give 3 row numbers (0, 1, 2)");
}

TEST(GridNamesTest, BadMatchExpressionsNameTheField) {
  const fs::path dir = scratch_dir();
  write_tagged(dir / "cam_0_0.png", 0);
  struct Case {
    std::string match, part;
  };
  const std::vector<Case> cases = {
      {R"(cam_(?<row>\\d+)_(?<cam>\\d+)\\.png)", "unknown group name (?<cam>...)"},
      {R"(cam_(?<row>\\d+)_(?<col>\\d+\\.png)", "unbalanced parentheses: 1 '(' not closed"},
      {R"(cam_(?<row>\\d+))_(?<col>\\d+)\\.png)", "unbalanced parentheses: a ')' at"},
      {R"(cam_(?<row>\\d+)_\\d+\\.png)", "the groups (?<row>...) and (?<col>...) are both needed"},
      {R"(cam_(?<row>\\d+)_(?<col>\\d+)_(?<x>\\d+)\\.png)",
       "(?<x>...) and (?<y>...) come together"},
      {R"(cam_(?<row>\\d+)_(?<col>\\d+)[.png)", "a '[' is not closed"},
      {R"(cam_(?<row>\\d+)_(?<row>\\d+)\\.png)", "the group (?<row>...) appears twice"},
      {R"(cam_(?<row>\\d+)_(?<col>\\d+)\\.png{3,1})",
       "not a regular expression std::regex accepts"},
      {R"(cam_(?<row>\\d+)_(?<col>\\d+)\\.jpg)", "no file in "},
      {R"(cam_(?<row>[a-z0-9]+)_(?<col>\\d+)\\.png)", ""},  // fine: one view...
  };
  for (const Case& c : cases) {
    write_text(dir / "m.json", R"({"match": ")" + c.match +
                                   R"(", "spacing": 0.01, "st": {"depth": 1, "half_width": 1}})");
    if (c.part.empty()) continue;
    const std::string msg =
        error_of([&] { ingest_grid(dir / "m.json", dir / "out.lf", quiet_options()); });
    EXPECT_TRUE(has(msg, (dir / "m.json").string() + ": match: ")) << msg;
    EXPECT_TRUE(has(msg, c.part)) << c.match << ": " << msg;
  }
  // A row group that matched letters is not a number: the file and the group are named.
  write_tagged(dir / "cam_a_0.png", 1);
  write_text(dir / "m.json",
             R"({"match": "cam_(?<row>[a-z0-9]+)_(?<col>\\d+)\\.png", "spacing": 0.01,
                 "st": {"depth": 1, "half_width": 1}})");
  const std::string msg =
      error_of([&] { ingest_grid(dir / "m.json", dir / "out.lf", quiet_options()); });
  EXPECT_TRUE(has(msg, "cam_a_0.png: the group (?<row>...) matched \"a\", not a whole number (" +
                           (dir / "m.json").string() + ": match)"))
      << msg;
  // Exactly one way of naming the views.
  write_text(dir / "m.json",
             R"({"match": "x", "images": "y", "st": {"depth": 1, "half_width": 1}})");
  EXPECT_TRUE(has(error_of([&] { ingest_grid(dir / "m.json", dir / "out.lf", quiet_options()); }),
                  "expected exactly one of the fields \"images\", \"files\" or \"match\""));
}

// Found with fuzz_grid (a hand-made input run through it): nested repetitions made std::regex's
// default (backtracking) executor take exponential time, about ten times longer per extra letter of
// a file name that fails to match (17 s for seven letters here, minutes for a folder of ordinary
// names). The expression is now matched in polynomial time; back-references, which that cannot do,
// are refused by name.
TEST(GridNamesTest, MatchExpressionsRunInPolynomialTime) {
  const fs::path dir = scratch_dir();
  write_tagged(dir / "v_1_2_aaaaaaa.png", 0);
  write_text(dir / "m.json", R"({"match": "v_(?<row>\\d+)_(?<col>\\d+)_((a*)*)*b\\.png",
                                 "spacing": 0.01, "st": {"depth": 1, "half_width": 1}})");
  const auto t0 = std::chrono::steady_clock::now();
  const std::string msg =
      error_of([&] { ingest_grid(dir / "m.json", dir / "out.lf", quiet_options()); });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 1.0);
  EXPECT_TRUE(has(msg, (dir / "m.json").string() + ": match: no file in ")) << msg;
  // The same names still match an ordinary expression, groups and all.
  write_text(dir / "m.json", R"({"match": "v_(?<row>\\d+)_(?<col>\\d+)_a+\\.png",
                                 "spacing": 0.01, "st": {"depth": 1, "half_width": 1}})");
  EXPECT_EQ(ingest_grid(dir / "m.json", dir / "out.lf", quiet_options()).views.size(), 1u);
  write_text(dir / "m.json", R"({"match": "v_(?<row>\\d+)_(?<col>\\d+)_(a)\\3+\\.png",
                                 "spacing": 0.01, "st": {"depth": 1, "half_width": 1}})");
  const std::string backref =
      error_of([&] { ingest_grid(dir / "m.json", dir / "out2.lf", quiet_options()); });
  EXPECT_TRUE(has(backref, "match: not a regular expression std::regex accepts")) << backref;
}

// The real Lytro decode: view_R_C.png with R, C = 1..7, unpadded. A pattern with offsets and a
// "match" without a grid read the same 49 files into the same cells; a pattern for a smaller
// grid lists the files it leaves, one for a larger grid the views that are not there.
TEST(GridNamesTest, RealLytroViewsByPatternAndByMatch) {
  LF_REQUIRE_DATA("lytro_checker_7x7");
  const fs::path data = shared_data() / "lytro_checker_7x7";
  const fs::path dir = scratch_dir();
  const std::string rest = R"(, "spacing": 0.0002, "st": {"depth": 0.15, "fov_deg": 40}})";
  write_text(dir / "pattern.json", R"({"folder": ")" + data.string() +
                                       R"(", "images": "view_{row+1}_{col+1}.png",
    "grid": {"rows": 7, "cols": 7})" + rest);
  write_text(dir / "match.json", R"({"folder": ")" + data.string() +
                                     R"(", "match": "view_(?<row>\\d+)_(?<col>\\d+)\\.png")" +
                                     rest);
  GridReport by_pattern, by_match;
  const LightFieldInfo a =
      ingest_grid(dir / "pattern.json", dir / "a.lf", quiet_options(), &by_pattern);
  const LightFieldInfo b =
      ingest_grid(dir / "match.json", dir / "b.lf", quiet_options(), &by_match);
  EXPECT_EQ(a.rows, 7);
  EXPECT_EQ(b.cols, 7);
  EXPECT_EQ(b.width, 328);
  ASSERT_EQ(by_pattern.files.size(), 49u);
  EXPECT_EQ(by_pattern.files, by_match.files);
  EXPECT_EQ(by_match.files[size_t(2 * 7 + 5)].filename(), "view_3_6.png");
  EXPECT_TRUE(by_match.ignored.empty());
  for (int v = 0; v < 49; ++v) EXPECT_NEAR(a.views[size_t(v)].a, b.views[size_t(v)].a, 1e-12);

  write_text(dir / "six.json", R"({"folder": ")" + data.string() +
                                   R"(", "images": "view_{row+1}_{col+1}.png",
    "grid": {"rows": 6, "cols": 6})" +
                                   rest);
  EXPECT_TRUE(has(error_of([&] { ingest_grid(dir / "six.json", dir / "c.lf", quiet_options()); }),
                  "images: it names 36 views (6x6) but there are 13 image files in the views' "
                  "folder that it does not name: view_1_7.png, view_2_7.png"));
  write_text(dir / "eight.json", R"({"folder": ")" + data.string() +
                                     R"(", "images": "view_{row+1}_{col+1}.png",
    "grid": {"rows": 8, "cols": 8})" +
                                     rest);
  EXPECT_TRUE(
      has(error_of([&] { ingest_grid(dir / "eight.json", dir / "c.lf", quiet_options()); }),
          "images: 15 of the 64 views (8x8) it names are missing: view_1_8.png (row 0, col 7)"));
  EXPECT_FALSE(fs::exists(dir / "c.lf"));
}

}  // namespace
}  // namespace lf::test
