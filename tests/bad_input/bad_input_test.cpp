// The bad-input corpus (issue 13, part 3): every case builds one broken input from synthetic
// data in its scratch folder, runs the built lfedit on it as a child process and asserts that
// the program exits normally (never by a signal) with the expected code, that its stderr is one
// clear error line ("lfedit COMMAND: ...") naming the file and the field, view or place, plus at
// most a few lines of context, that no output and no stray temporary file is left, and that it
// took seconds and a bounded amount of memory. tests/README.md tabulates the cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <sstream>

#include "bad_input_fixtures.hpp"
#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

constexpr uint64_t kMiB = 1ULL << 20;

struct Refusal {
  std::vector<std::string> args;      // after "lfedit"
  std::vector<std::string> mentions;  // each must be in the error line (file, field, numbers)
  std::vector<fs::path> absent;       // outputs that must not exist afterwards
  fs::path unchanged;                 // a folder whose tree must be the same afterwards
  int code = 1;
  int max_lines = 6;              // the error line and its context
  uint64_t max_rss = 384 * kMiB;  // lfedit's own start-up is about 125 MiB
  double max_wall_s = 20.0;
  std::vector<std::string> env;  // NAME=VALUE for the child alone
};

// The largest peak a case has reached, for the suite's summary.
uint64_t g_largest_rss = 0;
std::string g_largest_rss_case;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// Runs the case and asserts all that every refusal must be; returns the error line.
std::string expect_refused(const Refusal& c) {
  const std::vector<std::string> before =
      c.unchanged.empty() ? std::vector<std::string>{} : tree_listing(c.unchanged);
  const ProcessResult r = run_lfedit_argv(c.args, 60.0, c.env);
  std::string cmd;
  for (const auto& a : c.args) cmd += " " + a;
  SCOPED_TRACE("lfedit" + cmd);
  EXPECT_TRUE(r.exited) << r.how() << "\nstderr: " << r.err;
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, c.code) << r.how() << "\nstderr: " << r.err;
  const std::vector<std::string> lines = lines_of(r.err);
  EXPECT_GE(lines.size(), 1u) << "no error line; stdout: " << r.out;
  EXPECT_LE(lines.size(), size_t(c.max_lines)) << r.err;
  const std::string first = lines.empty() ? "" : lines[0];
  const std::string prefix = "lfedit " + c.args[0] + ": ";
  EXPECT_EQ(first.rfind(prefix, 0), 0u) << "the error line starts otherwise: " << r.err;
  for (const std::string& m : c.mentions)
    EXPECT_NE(first.find(m), std::string::npos) << "the error line lacks '" << m << "':\n" << r.err;
  EXPECT_EQ(r.err.find("[json.exception"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  for (const fs::path& p : c.absent) EXPECT_FALSE(fs::exists(fs::symlink_status(p))) << p;
  if (!c.unchanged.empty()) {
    EXPECT_EQ(tree_listing(c.unchanged), before) << c.unchanged;
  }
  EXPECT_LT(r.wall_s, c.max_wall_s);
  EXPECT_LT(r.maxrss_bytes, c.max_rss) << "ru_maxrss " << r.maxrss_bytes / kMiB << " MiB";
  if (r.peak_bytes) {
    EXPECT_LT(r.peak_bytes, c.max_rss);
  }
  const uint64_t peak = r.peak_bytes ? r.peak_bytes : r.maxrss_bytes;
  if (peak > g_largest_rss) {
    g_largest_rss = peak;
    g_largest_rss_case = cmd;
  }
  // One line per case for tests/README.md's table: exit code, wall time, peak, the message.
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::printf("BAD-INPUT\t%s.%s\texit %d\t%.2f s\t%.1f MiB\t%s\n", info->test_suite_name(),
              info->name(), r.exit_code, r.wall_s, double(peak) / double(kMiB), first.c_str());
  return first;
}

class BadInputEnvironment : public ::testing::Environment {
 public:
  void TearDown() override {
    std::printf("BAD-INPUT largest peak resident: %.1f MiB (lfedit%s)\n",
                double(g_largest_rss) / double(kMiB), g_largest_rss_case.c_str());
  }
};
const auto* const kEnvironment = ::testing::AddGlobalTestEnvironment(new BadInputEnvironment);

std::string s(const fs::path& p) { return p.string(); }

// ---------------------------------------------------------------------------------------------
// Images: truncated, empty, lying headers.

void truncate_file(const fs::path& file, double keep) {
  const std::string bytes = read_text_file(file);
  write_text_file(file, bytes.substr(0, size_t(double(bytes.size()) * keep)));
}

TEST(BadImages, TruncatedViewOfAGridManifest) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  const fs::path view = grid_view(dir / "grid", 1, 1);
  truncate_file(view, 0.6);
  expect_refused({{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                  {s(view) + ": cannot read image: "},
                  {dir / "out.lf"},
                  dir});
}

TEST(BadImages, ZeroByteViewOfAGridManifest) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  const fs::path view = grid_view(dir / "grid", 0, 2);
  write_text_file(view, "");
  expect_refused({{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                  {s(view) + ": cannot read image: ", "empty"},
                  {dir / "out.lf"},
                  dir});
}

TEST(BadImages, TruncatedViewOfAnHciFolder) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_hci_capture(dir, bad_input_capture());
  truncate_file(scene / hci_view_name(4), 0.5);
  expect_refused({{"ingest", "hci", s(scene), "-o", s(dir / "out.lf")},
                  {s(scene / hci_view_name(4)) + ": cannot read image: "},
                  {dir / "out.lf"},
                  dir});
}

TEST(BadImages, ZeroByteViewOfAnHciFolder) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_hci_capture(dir, bad_input_capture());
  write_text_file(scene / hci_view_name(0), "");
  expect_refused({{"ingest", "hci", s(scene), "-o", s(dir / "out.lf")},
                  {s(scene / hci_view_name(0)) + ": cannot read image: ", "empty"},
                  {dir / "out.lf"},
                  dir});
}

TEST(BadImages, ZeroByteViewOfALightFieldAtRender) {
  const fs::path dir = scratch_dir();
  const fs::path lf = write_small_lf(dir);
  write_text_file(lf / "views" / "r001_c001.png", "");
  const fs::path scene = write_scene(dir, "s", "s.lf", "project(s)");
  // Found only when the views are read (the manifest opened fine): named at the scene's load().
  for (const char* backend : {"cpu", "gpu"}) {
    SCOPED_TRACE(backend);
    expect_refused(
        {{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8", "--backend", backend},
         {s(scene) + ":1:", "r001_c001.png", "empty"},
         {dir / "out.png"},
         dir});
  }
}

TEST(BadImages, APngHeaderOf100000By100000IsRefusedBeforeAllocating) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  const fs::path view = grid_view(dir / "grid", 1, 2);
  write_lying_png(view, 100000, 100000);
  Refusal c{{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
            {s(view) + ": cannot read image: its header says 100000x100000 pixels"},
            {dir / "out.lf"},
            dir};
  c.max_rss = 256 * kMiB;  // 100000^2 RGB would be 30 GB of 8-bit, 160 GB as float
  expect_refused(c);
}

TEST(BadImages, AnHciViewWhoseHeaderLiesIsRefusedBeforeAllocating) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_hci_capture(dir, bad_input_capture());
  write_lying_png(scene / hci_view_name(3), 100000, 100000);
  Refusal c{{"ingest", "hci", s(scene), "-o", s(dir / "out.lf")},
            {s(scene / hci_view_name(3))},
            {dir / "out.lf"},
            dir};
  c.max_rss = 256 * kMiB;
  expect_refused(c);
}

// Within read_image's limits but beyond the memory available: refused with the numbers.
TEST(BadImages, AHeaderBeyondTheMemoryAvailableIsRefusedWithTheNumbers) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  const fs::path view = grid_view(dir / "grid", 0, 0);
  write_lying_png(view, 8000, 8000);
  Refusal c{{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
            {s(view), "needs 1.67 GiB", "but 256 MiB is available (LFEDIT_MEMORY_LIMIT)"},
            {dir / "out.lf"},
            dir};
  c.env = {"LFEDIT_MEMORY_LIMIT=256M"};
  c.max_rss = 256 * kMiB;
  expect_refused(c);
}

// ---------------------------------------------------------------------------------------------
// 16-bit and float views where 8-bit is expected: converted where sound, refused where not.

// The largest difference, in sRGB-encoded units, between the views of the light field at
// `dir` and the 8-bit sRGB codes of the capture's views (what an 8-bit capture of it holds).
float max_diff_to_8_bit(const fs::path& dir, const Capture& cap) {
  auto lf = LightField::open(dir);
  lf->load_all_views(Channels::Rgba);
  EXPECT_EQ(lf->info().view_count(), cap.info.view_count());
  float worst = 0.0f;
  for (int v = 0; v < std::min(lf->info().view_count(), cap.info.view_count()); ++v) {
    const Image& x = lf->view_image(v);
    const Image& y = cap.views[size_t(v)];
    EXPECT_EQ(x.width, y.width);
    EXPECT_EQ(x.height, y.height);
    for (size_t i = 0; i < std::min(x.pixels.size(), y.pixels.size()); ++i)
      for (int ch = 0; ch < 3; ++ch)
        worst = std::max(worst, std::abs(linear_to_srgb(x.pixels[i][ch]) -
                                         float(linear_to_srgb8(y.pixels[i][ch])) / 255.0f));
  }
  return worst;
}

// Views written wider than 8 bits ingest, and their values are the 8-bit ones within one code.
void expect_ingests_like_8_bit(const std::string& ext, int png_bits) {
  const fs::path dir = scratch_dir();
  const Capture cap = bad_input_capture();
  const fs::path m = write_grid_capture(dir / "grid", cap, ext, png_bits);
  const ProcessResult r =
      run_lfedit_argv({"ingest", "grid", s(m), "-o", s(dir / "wide.lf"), "--quiet"});
  ASSERT_TRUE(r.exited && r.exit_code == 0) << r.how() << ": " << r.err;
  EXPECT_LE(max_diff_to_8_bit(dir / "wide.lf", cap), 1.0f / 255.0f + 1e-6f);
  std::printf("BAD-INPUT\t%s views: largest difference to the 8-bit codes %.5f (1/255 = %.5f)\n",
              ext.c_str(), double(max_diff_to_8_bit(dir / "wide.lf", cap)), 1.0 / 255.0);
}

TEST(WideViews, SixteenBitPngViewsIngestAsTheirEightBitValues) {
  expect_ingests_like_8_bit("png", 16);
}
TEST(WideViews, SixteenBitTiffViewsIngestAsTheirEightBitValues) {
  expect_ingests_like_8_bit("tif", 8);
}
TEST(WideViews, HalfFloatExrViewsInZeroOneIngestAsTheirEightBitValues) {
  expect_ingests_like_8_bit("exr", 8);
}

float nan_at_3_2(int x, int y, int c) { return x == 3 && y == 2 && c == 1 ? NAN : 0.5f; }
float inf_at_5_1(int x, int y, int c) { return x == 5 && y == 1 && c == 0 ? INFINITY : 0.5f; }
float huge_at_7_4(int x, int y, int c) { return x == 7 && y == 4 && c == 2 ? 1e6f : 0.5f; }
float negative_at_2_3(int x, int y, int c) { return x == 2 && y == 3 && c == 0 ? -4.0f : 0.5f; }

void expect_float_view_refused(float (*value)(int, int, int), const std::string& what) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture(), "exr");
  const fs::path view = grid_view(dir / "grid", 1, 0, "exr");
  write_float_exr(view, 16, 12, value);
  expect_refused({{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                  {s(view) + ": pixel ", what},
                  {dir / "out.lf"},
                  dir});
}

TEST(WideViews, ANanPixelIsRefusedByFileAndPixel) {
  expect_float_view_refused(nan_at_3_2, "pixel (3, 2) channel G is NaN");
}
TEST(WideViews, AnInfinitePixelIsRefusedByFileAndPixel) {
  expect_float_view_refused(inf_at_5_1, "pixel (5, 1) channel R is infinite");
}
TEST(WideViews, APixelBeyondWhatAHalfHoldsIsRefusedByFileAndPixel) {
  expect_float_view_refused(huge_at_7_4, "pixel (7, 4) channel B is 1e+06");
}
TEST(WideViews, ANegativePixelIsRefusedByFileAndPixel) {
  expect_float_view_refused(negative_at_2_3, "pixel (2, 3) channel R is -4");
}

// A float view brighter than 1 read as sRGB-encoded (the capture says srgb) would be clipped:
// refused, with what to do instead.
TEST(WideViews, AFloatViewAboveOneInAnSrgbCaptureIsRefused) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture(), "exr");
  replace_in_file(m, R"("color_space": "linear")", R"("color_space": "srgb")");
  const fs::path view = grid_view(dir / "grid", 0, 1, "exr");
  write_float_exr(view, 16, 12, [](int x, int y, int) { return x == 4 && y == 4 ? 1.5f : 0.5f; });
  expect_refused(
      {{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
       {s(view) + ": pixel (4, 4) channel R is 1.5, outside 0 to 1", "color_space linear"},
       {dir / "out.lf"},
       dir});
}

// ---------------------------------------------------------------------------------------------
// Views of mixed sizes; duplicate and missing grid positions.

TEST(GridShape, GridViewsOfMixedSizesNameTheOddView) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  const fs::path view = grid_view(dir / "grid", 1, 1);
  write_image(view, Image(12, 16, Rgba(0.5f, 0.5f, 0.5f, 1.0f)));
  expect_refused({{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                  {s(view), "12x16", "16x12"},
                  {dir / "out.lf"},
                  dir});
}

TEST(GridShape, HciViewOfAnotherSizeNamesTheView) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_hci_capture(dir, bad_input_capture());
  write_image(scene / hci_view_name(2), Image(8, 8, Rgba(0.5f, 0.5f, 0.5f, 1.0f)));
  expect_refused({{"ingest", "hci", s(scene), "-o", s(dir / "out.lf")},
                  {s(scene / hci_view_name(2)), "8x8", "16x12"},
                  {dir / "out.lf"},
                  dir});
}

TEST(GridShape, StanfordViewsOfMixedSizesNameTheOddView) {
  const fs::path dir = scratch_dir();
  const fs::path in = write_stanford_capture(dir, bad_input_capture());
  fs::path odd;
  for (const auto& e : fs::directory_iterator(in))
    if (e.path().filename().string().rfind("out_01_02_", 0) == 0) odd = e.path();
  ASSERT_FALSE(odd.empty());
  write_image(odd, Image(20, 10, Rgba(0.5f, 0.5f, 0.5f, 1.0f)));
  expect_refused(
      {{"ingest", "stanford", s(in), "-o", s(dir / "out.lf"), "--units", "mm", "--st-depth", "1"},
       {odd.filename().string(), "20x10"},
       {dir / "out.lf"},
       dir});
}

TEST(GridShape, ADuplicateFileInAGridManifestNamesBothPositions) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  replace_in_file(m, R"("images": "views/img_{row:02}_{col:02}.png")",
                  R"("files": ["views/img_00_00.png", "views/img_00_01.png",
    "views/img_00_02.png", "views/img_01_00.png", "views/img_00_01.png", "views/img_01_02.png"])");
  expect_refused({{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                  {s(m), "files[4]", "files[1]"},
                  {dir / "out.lf"},
                  dir});
}

TEST(GridShape, TwoMatchedFilesAtOneGridPositionAreNamed) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  fs::copy_file(grid_view(dir / "grid", 0, 1), dir / "grid" / "views" / "img_00_01b.png");
  replace_in_file(m, R"("images": "views/img_{row:02}_{col:02}.png")",
                  R"("folder": "views", "match": "img_(?<row>\\d+)_(?<col>\\d+)b?\\.png")");
  expect_refused({{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                  {"img_00_01", "row 0, col 1"},
                  {dir / "out.lf"},
                  dir});
}

TEST(GridShape, AMissingGridPositionIsNamed) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  fs::remove(grid_view(dir / "grid", 1, 0));
  expect_refused({{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                  {s(m), "img_01_00.png (row 1, col 0)"},
                  {dir / "out.lf"},
                  dir});
}

TEST(GridShape, AStanfordHoleIsNamed) {
  const fs::path dir = scratch_dir();
  const fs::path in = write_stanford_capture(dir, bad_input_capture());
  for (const auto& e : fs::directory_iterator(in))
    if (e.path().filename().string().rfind("out_00_01_", 0) == 0) fs::remove(e.path());
  expect_refused(
      {{"ingest", "stanford", s(in), "-o", s(dir / "out.lf"), "--units", "mm", "--st-depth", "1"},
       {s(in), "misses 1 view: out_00_01_*"},
       {dir / "out.lf"},
       dir});
}

// ---------------------------------------------------------------------------------------------
// Manifests with negative, zero, absurd and non-finite numbers.

struct Edit {
  std::string from, to;
  std::vector<std::string> mentions;
};

void expect_each_edit_refused(const fs::path& dir, const fs::path& file,
                              const std::vector<Edit>& edits, const std::vector<std::string>& args,
                              const std::vector<fs::path>& absent) {
  const std::string good = read_text_file(file);
  for (const Edit& e : edits) {
    SCOPED_TRACE(e.to);
    write_text_file(file, good);
    replace_in_file(file, e.from, e.to);
    Refusal c{args, e.mentions, absent, dir};
    c.mentions.insert(c.mentions.begin(), s(file));
    expect_refused(c);
    for (const fs::path& p : absent) fs::remove_all(p);  // a wrong success spoils no other case
  }
  write_text_file(file, good);
}

TEST(BadNumbers, LightfieldJson) {
  const fs::path dir = scratch_dir();
  const fs::path lf = write_small_lf(dir);
  const fs::path manifest = lf / "lightfield.json";
  const std::string text = read_text_file(manifest);
  // The manifest as write_lightfield writes it (a test failure names what changed).
  ASSERT_NE(text.find("\"rows\": 3"), std::string::npos) << text.substr(0, 400);
  ASSERT_NE(text.find("\"width\": 8"), std::string::npos) << text.substr(0, 400);
  const std::vector<Edit> edits = {
      {"\"rows\": 3", "\"rows\": 1000000000", {"grid is 1000000000x3"}},
      {"\"width\": 8", "\"width\": 2000000000", {"view_size: 2000000000x8 is larger"}},
      {"\"width\": 8", "\"width\": 1e999", {"line 9, column 14", "1e999"}},
      {"\"width\": 8", "\"width\": NaN", {"line 9, column 14", "NaN is not a JSON number"}},
  };
  expect_each_edit_refused(dir, manifest, edits, {"info", s(lf)}, {});
  // The same through a render: the manifest's place and the scene's.
  const fs::path scene = write_scene(dir, "s", "s.lf");
  write_text_file(manifest, text);
  replace_in_file(manifest, "\"rows\": 3", "\"rows\": 1000000000");
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8"},
                  {"s.lfs:1:", s(manifest), "grid is 1000000000x3"},
                  {dir / "out.png"},
                  dir});
}

// A view of 50000x40000 (2e9 texels, within what a manifest may say) that a render would read:
// refused before any view is decoded, with the numbers, on both backends.
TEST(BadNumbers, ATwoBillionTexelViewIsRefusedAtRenderWithTheNumbers) {
  const fs::path dir = scratch_dir();
  const fs::path lf = write_small_lf(dir);
  replace_in_file(lf / "lightfield.json", "\"width\": 8", "\"width\": 50000");
  replace_in_file(lf / "lightfield.json", "\"height\": 8", "\"height\": 40000");
  const fs::path scene = write_scene(dir, "s", "s.lf");
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8"},
                  {"light field 's'", "50000x40000", "the GPU allows"},
                  {dir / "out.png"},
                  dir});
  expect_refused(
      {{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8", "--backend", "cpu"},
       {"render --backend cpu: needs 67.1 GiB (1 decoded view of 50000x40000", "is available"},
       {dir / "out.png"},
       dir});
}

TEST(BadNumbers, GridManifest) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  const std::vector<Edit> edits = {
      {R"("rows": 2)", R"("rows": 0)", {"grid.rows"}},
      {R"("rows": 2, "cols": 3)",
       R"("rows": 31623, "cols": 31623)",
       {"grid: 31623x31623 is 1000014129 views, more than the 2^20"}},
      {R"("spacing": 0.05)", R"("spacing": NaN)", {"line 5, column ", "NaN"}},
      {R"("spacing": 0.05)", R"("spacing": -Infinity)", {"line 5, column ", "-Infinity"}},
      // Each finite, but the ST rectangle they make is not (twice 1e308), nor is its area.
      {R"("st": {"depth": 1.0, "half_width": 0.5})",
       R"("st": {"depth": 1e308, "half_width": 1e308, "half_height": 1e-308})",
       {"st: the rectangle has a coordinate that is not finite"}},
      {R"("st": {"depth": 1.0, "half_width": 0.5})",
       R"("st": {"depth": 1.0, "half_width": 1e-170, "half_height": 1e-170})",
       {"st: the rectangle is degenerate"}},
  };
  expect_each_edit_refused(dir, m, edits, {"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                           {dir / "out.lf"});
}

TEST(BadNumbers, RigJson) {
  const fs::path dir = scratch_dir();
  const RigFiles rig = write_rig_capture(dir, bad_input_capture());
  const std::vector<Edit> edits = {
      {R"("width": 16, "height": 12)", R"("width": 2000000000, "height": 1)", {"view_size"}},
      {R"([[1, 0, 0], [0, 1, 0])", R"([[1, 0, 0], [0, 1e999, 0])", {"line 5, column 151", "1e999"}},
      {R"([[1, 0, 0], [0, 1, 0], [0, 0, 1]])",
       R"([[0, 0, 0], [0, 0, 0], [0, 0, 0]])",
       {"cam0", "homography"}},
  };
  expect_each_edit_refused(dir, rig.rig, edits,
                           {"ingest", "rig", s(rig.rig), s(rig.images), "-o", s(dir / "out.lf")},
                           {dir / "out.lf"});
}

TEST(BadNumbers, HciParametersCfg) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_hci_capture(dir, bad_input_capture());
  const std::vector<Edit> edits = {
      {"num_cams_x = 3",
       "num_cams_x = 1000000000",
       {"parameters.cfg:8: num_cams_x: expected at most 1000000"}},
      {"baseline_mm = 10.0", "baseline_mm = nan", {"parameters.cfg", "baseline_mm"}},
  };
  const std::string good = read_text_file(scene / "parameters.cfg");
  for (const Edit& e : edits) {
    SCOPED_TRACE(e.to);
    write_text_file(scene / "parameters.cfg", good);
    replace_in_file(scene / "parameters.cfg", e.from, e.to);
    expect_refused(
        {{"ingest", "hci", s(scene), "-o", s(dir / "out.lf")}, e.mentions, {dir / "out.lf"}, dir});
  }
}

// ---------------------------------------------------------------------------------------------
// Symlink loops and dangling links in capture folders.

TEST(Symlinks, HciDanglingViewLink) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_hci_capture(dir, bad_input_capture());
  fs::remove(scene / hci_view_name(1));
  fs::create_symlink(dir / "nowhere.png", scene / hci_view_name(1));
  expect_refused({{"ingest", "hci", s(scene), "-o", s(dir / "out.lf")},
                  {hci_view_name(1)},
                  {dir / "out.lf"},
                  dir});
}

TEST(Symlinks, HciViewLinkLoop) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_hci_capture(dir, bad_input_capture());
  fs::remove(scene / hci_view_name(5));
  fs::create_symlink(hci_view_name(5), scene / hci_view_name(5));  // itself
  expect_refused({{"ingest", "hci", s(scene), "-o", s(dir / "out.lf")},
                  {hci_view_name(5)},
                  {dir / "out.lf"},
                  dir});
}

TEST(Symlinks, HciFolderLinkLoopBesideTheViews) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_hci_capture(dir, bad_input_capture());
  fs::create_directory_symlink(".", scene / "loop");  // scene/loop/loop/loop/...
  // The capture itself is complete: the loop is not followed, so the ingest runs.
  const ProcessResult r = run_lfedit_argv({"ingest", "hci", s(scene), "-o", s(dir / "out.lf")});
  EXPECT_TRUE(r.exited) << r.how();
  EXPECT_LT(r.wall_s, 20.0);
  // Either it succeeds (the loop is no image) or it names the stray entry; never a hang.
  if (r.exit_code != 0) {
    EXPECT_NE(r.err.find("loop"), std::string::npos) << r.err;
  }
}

TEST(Symlinks, GridDanglingViewLink) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  const fs::path view = grid_view(dir / "grid", 0, 0);
  fs::remove(view);
  fs::create_symlink(dir / "gone" / "img.png", view);
  expect_refused({{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                  {"img_00_00.png"},
                  {dir / "out.lf"},
                  dir});
}

TEST(Symlinks, GridViewLinkLoop) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  const fs::path a = grid_view(dir / "grid", 0, 1), b = grid_view(dir / "grid", 0, 2);
  fs::remove(a);
  fs::remove(b);
  fs::create_symlink(b.filename(), a);
  fs::create_symlink(a.filename(), b);
  expect_refused(
      {{"ingest", "grid", s(m), "-o", s(dir / "out.lf")}, {"img_00_0"}, {dir / "out.lf"}, dir});
}

TEST(Symlinks, GridMatchFolderThatIsALinkLoop) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  fs::create_directory_symlink("loop2", dir / "grid" / "loop1");
  fs::create_directory_symlink("loop1", dir / "grid" / "loop2");
  replace_in_file(m, R"("images": "views/img_{row:02}_{col:02}.png")",
                  R"("folder": "loop1", "match": "img_(?<row>\\d+)_(?<col>\\d+)\\.png")");
  expect_refused({{"ingest", "grid", s(m), "-o", s(dir / "out.lf")},
                  {s(m), "folder", "loop1"},
                  {dir / "out.lf"},
                  dir});
}

TEST(Symlinks, StanfordDanglingLinkAndLinkLoop) {
  const fs::path dir = scratch_dir();
  const fs::path in = write_stanford_capture(dir, bad_input_capture());
  fs::path victim;
  for (const auto& e : fs::directory_iterator(in))
    if (e.path().filename().string().rfind("out_01_01_", 0) == 0) victim = e.path();
  ASSERT_FALSE(victim.empty());
  fs::remove(victim);
  fs::create_symlink(dir / "nowhere.png", victim);
  expect_refused(
      {{"ingest", "stanford", s(in), "-o", s(dir / "out.lf"), "--units", "mm", "--st-depth", "1"},
       {victim.filename().string()},
       {dir / "out.lf"},
       dir});
  fs::remove(victim);
  fs::create_symlink(victim.filename(), victim);
  expect_refused(
      {{"ingest", "stanford", s(in), "-o", s(dir / "out.lf"), "--units", "mm", "--st-depth", "1"},
       {victim.filename().string()},
       {dir / "out.lf"},
       dir});
}

TEST(Symlinks, LightFieldFolderThatIsALinkLoopOrDangling) {
  const fs::path dir = scratch_dir();
  fs::create_directory_symlink("b.lf", dir / "a.lf");
  fs::create_directory_symlink("a.lf", dir / "b.lf");
  expect_refused(
      {{"info", s(dir / "a.lf")}, {s(dir / "a.lf"), "a loop of symbolic links"}, {}, dir});
  fs::create_directory_symlink("gone.lf", dir / "c.lf");
  const fs::path scene = write_scene(dir, "s", "c.lf");
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8"},
                  {"s.lfs:1:", "c.lf", "a symbolic link to gone.lf, which does not exist"},
                  {dir / "out.png"},
                  dir});
}

// ---------------------------------------------------------------------------------------------
// Scenes: deep nesting, random bytes, missing or corrupt light fields.

TEST(BadScenes, ParenthesesNested100000DeepAreRefusedPast200) {
  const fs::path dir = scratch_dir();
  write_small_lf(dir);
  const std::string deep = std::string(100000, '(') + "s" + std::string(100000, ')');
  const fs::path scene = write_scene(dir, "deep", "s.lf", "project(" + deep + ")");
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8"},
                  {"deep.lfs:2:", "200"},
                  {dir / "out.png"},
                  dir});
}

TEST(BadScenes, CallsNested100000DeepAreRefusedPast200) {
  const fs::path dir = scratch_dir();
  write_small_lf(dir);
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "warp(";
  deep += "s";
  for (int i = 0; i < 100000; ++i) deep += ", twist(axis: (0,1,0), rate: 0.1))";
  const fs::path scene = write_scene(dir, "calls", "s.lf", "project(" + deep + ")");
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8"},
                  {"calls.lfs:2:", "200"},
                  {dir / "out.png"},
                  dir});
}

TEST(BadScenes, RandomBytesGiveALocatedSyntaxError) {
  const fs::path dir = scratch_dir();
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    std::string bytes(2048 + seed * 300, '\0');
    for (char& c : bytes) c = char(rng() & 0xFF);
    const fs::path scene = dir / ("random" + std::to_string(seed) + ".lfs");
    write_text_file(scene, bytes);
    expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8"},
                    {s(scene) + ":", ": error:"},
                    {dir / "out.png"},
                    dir});
  }
}

TEST(BadScenes, ALightFieldThatDoesNotExistIsNamedAtItsLoad) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_scene(dir, "missing", "nowhere.lf");
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8"},
                  {"missing.lfs:1:", "nowhere.lf"},
                  {dir / "out.png"},
                  dir});
}

TEST(BadScenes, ACorruptLightFieldIsNamedAtItsLoad) {
  const fs::path dir = scratch_dir();
  const fs::path lf = write_small_lf(dir);
  write_text_file(lf / "lightfield.json", "{\"format\": \"lfedit-lightfield\", \"version\": ");
  const fs::path scene = write_scene(dir, "corrupt", "s.lf");
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8"},
                  {"corrupt.lfs:1:", s(lf / "lightfield.json"), "invalid JSON at byte 44",
                   "the file ends before its JSON is complete"},
                  {dir / "out.png"},
                  dir});
}

// ---------------------------------------------------------------------------------------------
// Output sizes beyond what the machine holds.

TEST(OutputSize, RenderSizeBeyondTheLargestIsRefused) {
  const fs::path dir = scratch_dir();
  write_small_lf(dir);
  const fs::path scene = write_scene(dir, "s", "s.lf");
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "200000x200000"},
                  {"200000x200000", "65536x65536"},
                  {dir / "out.png"},
                  dir});
}

TEST(OutputSize, RenderSizeBeyondTheMemoryIsRefusedWithTheNumbers) {
  const fs::path dir = scratch_dir();
  write_small_lf(dir);
  const fs::path scene = write_scene(dir, "s", "s.lf");
  // 64 GiB of float pixels: more than this machine (or CI's) has. The check is the render
  // options' (before either backend starts): the GPU backend here, the CPU one below.
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", "65536x65536"},
                  {"--size 65536x65536", "needs 64.0 GiB", "is available"},
                  {dir / "out.png"},
                  dir});
  Refusal c{
      {"render", s(scene), "-o", s(dir / "out.png"), "--size", "4096x4096", "--backend", "cpu"},
      {"--size 4096x4096", "needs 256 MiB", "but 64.0 MiB is available (LFEDIT_MEMORY_LIMIT)"},
      {dir / "out.png"},
      dir};
  c.env = {"LFEDIT_MEMORY_LIMIT=64M"};
  expect_refused(c);
}

// The GPU's own limit (GL_MAX_TEXTURE_SIZE and friends, read from `lfedit info --gpu`): a render
// one texel wider than it is refused naming the limits, before drawing.
TEST(OutputSize, RenderWiderThanTheGpuDrawsIsRefusedWithItsLimits) {
  const ProcessResult gpu = run_lfedit_argv({"info", "--gpu"});
  if (gpu.exit_code != 0) GTEST_SKIP() << "no GPU context here: " << gpu.err;
  const std::string text = gpu.out + gpu.err;
  const size_t at = text.find("2D textures up to ");
  ASSERT_NE(at, std::string::npos) << text;
  const int limit = std::atoi(text.c_str() + at + 18);
  ASSERT_GT(limit, 0) << text;
  const fs::path dir = scratch_dir();
  write_small_lf(dir);
  const fs::path scene = write_scene(dir, "s", "s.lf");
  const std::string size = std::to_string(limit + 1) + "x16";
  if (limit + 1 > 65536) GTEST_SKIP() << "the GPU draws wider than --size allows";
  expect_refused({{"render", s(scene), "-o", s(dir / "out.png"), "--size", size},
                  {size, "GL_MAX_TEXTURE_SIZE " + std::to_string(limit)},
                  {dir / "out.png"},
                  dir});
}

TEST(OutputSize, DemoAndLutSizesBeyondTheirLimitsAreRefused) {
  const fs::path dir = scratch_dir();
  expect_refused({{"demo", s(dir / "out"), "--size", "200000"},
                  {"--size", "4096", "200000"},
                  {dir / "out"},
                  dir});
  expect_refused(
      {{"lut", "sphere", "--center", "0,0,-1", "--radius", "0.1", "--ior", "1.5", "--resolution",
        "4096", "-o", s(dir / "t.lut")},
       {"--resolution 4096,4096", "makes a table of 8192 TiB, more than the 4.00 GiB allowed"},
       {dir / "t.lut"},
       dir});
  // Within the format's limit, beyond the memory: 64^2 x 16^2 nodes of 32 bytes are 32 MiB.
  Refusal c{{"lut", "sphere", "--center", "0,0,-1", "--radius", "0.1", "--ior", "1.5",
             "--resolution", "64,16", "-o", s(dir / "t.lut")},
            {"--resolution 64,16: needs 32.0 MiB", "16.0 MiB is available (LFEDIT_MEMORY_LIMIT)"},
            {dir / "t.lut"},
            dir};
  c.env = {"LFEDIT_MEMORY_LIMIT=16M"};
  expect_refused(c);
  expect_refused({{"bench", "lut", "--size", "200000x200000"}, {"200000x200000"}, {}, dir});
}

// ---------------------------------------------------------------------------------------------
// Output paths that are folders, under a file, missing, or unwritable.

struct BadOutput {
  const char* what;
  fs::path out;
  std::vector<std::string> mentions;
};

std::vector<BadOutput> bad_outputs(const fs::path& dir, const std::string& name) {
  fs::create_directories(dir / "outputs" / name);  // the output is a folder
  write_text_file(dir / "outputs" / "file", "not a folder");
  return {
      {"a folder", dir / "outputs" / name, {s(dir / "outputs" / name)}},
      {"under a file", dir / "outputs" / "file" / name, {s(dir / "outputs" / "file")}},
      {"in a missing folder", dir / "outputs" / "missing" / name, {s(dir / "outputs" / "missing")}},
      {"under /proc", fs::path("/proc") / name, {"/proc"}},
  };
}

TEST(BadOutputs, Render) {
  const fs::path dir = scratch_dir();
  write_small_lf(dir);
  const fs::path scene = write_scene(dir, "s", "s.lf");
  for (const BadOutput& o : bad_outputs(dir, "out.png")) {
    SCOPED_TRACE(o.what);
    expect_refused({{"render", s(scene), "-o", s(o.out), "--size", "8x8", "--backend", "cpu"},
                    o.mentions,
                    {},
                    dir});
  }
}

TEST(BadOutputs, Ingest) {
  const fs::path dir = scratch_dir();
  const fs::path m = write_grid_capture(dir / "grid", bad_input_capture());
  for (const BadOutput& o : bad_outputs(dir, "out.lf")) {
    // An existing folder is --force's part; a missing parent folder ingest creates.
    if (std::string(o.what) == "a folder" || std::string(o.what) == "in a missing folder") continue;
    SCOPED_TRACE(o.what);
    expect_refused({{"ingest", "grid", s(m), "-o", s(o.out)}, o.mentions, {}, dir});
  }
}

TEST(BadOutputs, LutSphere) {
  const fs::path dir = scratch_dir();
  for (const BadOutput& o : bad_outputs(dir, "t.lut")) {
    // The missing folder and /proc are as for render, through the same kind of check.
    if (std::string(o.what) == "in a missing folder" || std::string(o.what) == "under /proc")
      continue;
    SCOPED_TRACE(o.what);
    expect_refused({{"lut", "sphere", "--center", "0,0,-1", "--radius", "0.1", "--ior", "1.5",
                     "--resolution", "4", "-o", s(o.out)},
                    o.mentions,
                    {},
                    dir});
  }
}

// ---------------------------------------------------------------------------------------------
// KTX2 textures with absurd layer counts, level offsets or lengths, or truncated.

// KTX2 header fields (KTX 2.0 specification, section 3): byte offsets.
constexpr uint64_t kLayerCount = 32, kLevelCount = 40, kLevel0Offset = 80, kLevel0Length = 88;

// `render_on` ("gpu" or "cpu"): a scene of the light field is rendered there too, after info.
void expect_ktx2_refused(const std::function<void(const fs::path&)>& corrupt,
                         const std::vector<std::string>& mentions, const char* render_on = "") {
  const fs::path dir = scratch_dir();
  const fs::path lf = write_packed_lf(dir);
  const fs::path ktx = lf / "texture.ktx2";
  ASSERT_TRUE(fs::exists(ktx));
  corrupt(ktx);
  std::vector<std::string> info_mentions{s(ktx)};
  info_mentions.insert(info_mentions.end(), mentions.begin(), mentions.end());
  expect_refused({{"info", s(lf)}, info_mentions, {}, dir});
  if (!*render_on) return;
  const fs::path scene = write_scene(dir, "s", "p.lf");
  expect_refused(
      {{"render", s(scene), "-o", s(dir / "out.png"), "--size", "8x8", "--backend", render_on},
       info_mentions,
       {dir / "out.png"},
       dir});
}

TEST(BadKtx2, AbsurdLayerCount) {
  expect_ktx2_refused([](const fs::path& f) { write_u32(f, kLayerCount, 0xFFFFFFF0u); },
                      {"KTX2 layerCount: out of range"}, "gpu");
}

TEST(BadKtx2, AbsurdLevelCount) {
  expect_ktx2_refused([](const fs::path& f) { write_u32(f, kLevelCount, 1000000); },
                      {"KTX2 levelCount"});
}

TEST(BadKtx2, LevelOffsetBeyondTheFile) {
  expect_ktx2_refused([](const fs::path& f) { write_u64(f, kLevel0Offset, 1ULL << 62); },
                      {"KTX2 level 0 byteOffset: section runs past the end of the file"});
}

TEST(BadKtx2, LevelLengthBeyondTheFile) {
  expect_ktx2_refused([](const fs::path& f) { write_u64(f, kLevel0Length, ~0ULL - 7); },
                      {"KTX2 level 0"});
}

TEST(BadKtx2, Truncated) {
  expect_ktx2_refused([](const fs::path& f) { truncate_file(f, 0.5); },
                      {"section runs past the end of the file"}, "cpu");
}

TEST(BadKtx2, ZeroBytes) {
  expect_ktx2_refused([](const fs::path& f) { write_text_file(f, ""); },
                      {"not a KTX 2.0 file", "a file of 0 bytes"});
}

}  // namespace
}  // namespace lf::test
