// The NAME.lf format: manifest round trips, every kind of manifest error naming file and field,
// the atomic folder write, and the `lfedit info` description.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "ingest_support.hpp"
#include "lf/error.hpp"
#include "lf/lightfield.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

Rgba manifest_pattern(int v, int x, int y) {
  const float a = 0.2f + 0.1f * ((x + y) % 8);
  return Rgba(0.05f * v * a, 0.3f * a, 0.01f * x * a, a);
}

// A light field on disk with a manifest to corrupt.
fs::path small_lf(const fs::path& dir, int rows = 3, int cols = 3) {
  LightFieldInfo info = grid_info(rows, cols, 4, 2, ColorSpace::Srgb);
  info.provenance.source = "test:manifest";
  info.provenance.tool = "lfedit tests";
  info.provenance.calibration_rms_px = 0.41;
  info.provenance.matting_json = R"({"method":"bayesian","sigma":[1,2]})";
  write_lightfield(dir / "m.lf", info, make_views(info, manifest_pattern));
  return dir / "m.lf";
}

std::string manifest_error(const fs::path& lf, const std::string& from, const std::string& to) {
  std::string json = read_text(lf / "lightfield.json");
  const size_t pos = json.find(from);
  EXPECT_NE(pos, std::string::npos) << "'" << from << "' is not in\n" << json;
  if (pos == std::string::npos) return "";
  json.replace(pos, from.size(), to);
  write_text(lf / "lightfield.json", json);
  try {
    read_manifest(lf / "lightfield.json");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an lf::Error after replacing '" << from << "' by '" << to << "'";
  return "";
}

TEST(Manifest, RoundTripsEveryField) {
  const fs::path dir = scratch_dir();
  LightFieldInfo info = grid_info(2, 3, 5, 4, ColorSpace::Linear, 0.0123456789);
  info.uv.origin.z = 1e-17;  // awkward doubles survive the text
  info.st.right = Vec3(1.0 / 3.0, 0.1, 1e5);
  info.alpha = AlphaMode::Straight;
  info.provenance = {"synthetic:test", "lfedit test", 0.25, R"({"k":1})"};
  fs::create_directories(dir / "x.lf");
  write_text(dir / "x.lf" / "lightfield.json", manifest_to_json(info));
  const LightFieldInfo back = read_manifest(dir / "x.lf" / "lightfield.json");
  EXPECT_EQ(back.rows, 2);
  EXPECT_EQ(back.cols, 3);
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.height, 4);
  EXPECT_EQ(back.uv.origin, info.uv.origin);
  EXPECT_EQ(back.uv.right, info.uv.right);
  EXPECT_EQ(back.st.right, info.st.right);
  EXPECT_EQ(back.st.up, info.st.up);
  EXPECT_EQ(back.color_space, ColorSpace::Linear);
  EXPECT_EQ(back.alpha, AlphaMode::Straight);
  ASSERT_EQ(back.views.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(back.views[i].a, info.views[i].a);
    EXPECT_EQ(back.views[i].b, info.views[i].b);
    EXPECT_EQ(back.views[i].file, info.views[i].file);
  }
  EXPECT_EQ(back.provenance.source, "synthetic:test");
  EXPECT_EQ(back.provenance.tool, "lfedit test");
  EXPECT_EQ(back.provenance.calibration_rms_px, 0.25);
  EXPECT_EQ(back.provenance.matting_json, R"({"k":1})");
  EXPECT_EQ(manifest_to_json(back), manifest_to_json(info));
}

TEST(Manifest, ViewLinesKeepAwkwardNumbersAndNamesExactly) {
  // The views are written a line each without a JSON object apiece: whole numbers, tiny and
  // repeating fractions and names with characters JSON escapes read back exactly.
  const fs::path dir = scratch_dir();
  LightFieldInfo info = grid_info(2, 2, 4, 4, ColorSpace::Srgb);
  // Row 0 at b = 1 (written 1.0, a number with a fraction, as the JSON library writes it), row
  // 1 at 0.1 + 0.2; column 0 at a = 1e-7, column 1 at 2/3.
  for (auto& v : info.views) {
    v.a = v.col == 0 ? 1e-7 : 2.0 / 3.0;
    v.b = v.row == 0 ? 1.0 : 0.1 + 0.2;
  }
  info.views[2].file = "views/a \"quoted\" name.png";
  info.views[3].file = "views/back\\slash\tand tab.png";
  fs::create_directories(dir / "x.lf");
  const std::string text = manifest_to_json(info);
  EXPECT_NE(text.find("\"uv\": [1e-07, 1.0]"), std::string::npos) << text;
  write_text(dir / "x.lf" / "lightfield.json", text);
  LightFieldInfo back;
  try {
    back = read_manifest(dir / "x.lf" / "lightfield.json");
  } catch (const Error& e) {
    FAIL() << e.what() << "\n" << text;
  }
  ASSERT_EQ(back.views.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back.views[i].a, info.views[i].a) << i;
    EXPECT_EQ(back.views[i].b, info.views[i].b) << i;
    EXPECT_EQ(back.views[i].file, info.views[i].file) << i;
    EXPECT_EQ(back.views[i].row, info.views[i].row) << i;
    EXPECT_EQ(back.views[i].col, info.views[i].col) << i;
  }
  EXPECT_EQ(manifest_to_json(back), text);
}

TEST(Manifest, ErrorsNameTheFileAndTheField) {
  const fs::path dir = scratch_dir();
  const fs::path lf = small_lf(dir);
  const std::string file = (lf / "lightfield.json").string();
  const std::string good = read_text(lf / "lightfield.json");
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"\"rows\": 3", "\"rows\": 4", file + ": grid is 4x3 = 12 views but 9 are listed"},
      {"\"width\": 4,", "", file + ": view_size.width: missing field"},
      {"\"height\": 2", "\"height\": \"2\"",
       file + ": view_size.height: expected an integer, got the string \"2\""},
      {"\"height\": 2", "\"height\": 2.5",
       file + ": view_size.height: expected an integer, got 2.5"},
      {"\"uv\": [0.5, 0.5]", "\"uv\": [0.5]",
       file + ": views[4].uv: expected an array of 2 numbers, got 1 elements"},
      {"\"uv\": [0.5, 0.5]", "\"uv\": \"middle\"",
       file + ": views[4].uv: expected an array of 2 numbers, got the string \"middle\""},
      {"\"origin\": [", "\"origin\": [\"x\", ",
       file + ": uv.origin: expected an array of 3 numbers"},
      {"\"format\": \"lfedit-lightfield\"", "\"format\": \"other\"",
       file + ": format: expected \"lfedit-lightfield\", got \"other\""},
      {"\"version\": 1", "\"version\": 2",
       file + ": version: this lfedit reads format version 1, not 2"},
      {"\"color_space\": \"srgb\"", "\"color_space\": \"rec2020\"",
       file + ": color_space: expected one of \"srgb\", \"linear\", got \"rec2020\""},
      {"\"alpha\": \"straight\"", "\"alpha\": true", file + ": alpha: expected a string, got true"},
      {"\"views/r000_c001.png\"", "\"../../etc/passwd\"",
       file + ": views[1].file: expected a relative path inside the light field folder"},
      {"\"row\": 1, \"col\": 0", "\"row\": 0, \"col\": 1",
       file + ": views[3]: expected row 1, col 0 (views are listed row by row), got row 0, col 1"},
      {"\"grid\": {", "\"grid\": [], \"old\": {",
       file + ": grid: expected an object, got an array"},
      {"\"provenance\": {", "\"provenance\": 7, \"p\": {",
       file + ": provenance: expected an object, got 7"},
      {"\"calibration_rms_px\": 0.41", "\"calibration_rms_px\": null",
       file + ": provenance.calibration_rms_px: expected a number, got null"},
      {"\"views\": [", "\"views\": {\"a\": 1}, \"v\": [",
       file + ": views: expected an array, got an object"},
  };
  for (const Case& c : cases) {
    write_text(lf / "lightfield.json", good);
    const std::string msg = manifest_error(lf, c.from, c.to);
    EXPECT_EQ(msg.substr(0, c.message.size()), c.message) << "replacing " << c.from;
  }
  // The grid must be rectilinear: b of one view of row 1 moves.
  write_text(lf / "lightfield.json", good);
  std::string msg = manifest_error(lf, "\"uv\": [0.5, 0.5]", "\"uv\": [0.5, 0.49]");
  EXPECT_NE(msg.find(file + ": views[4].uv: b = 0.49 differs from b = 0.5 of views[3]"),
            std::string::npos)
      << msg;
  // a must increase with col.
  write_text(lf / "lightfield.json", good);
  msg =
      manifest_error(lf, "\"uv\": [0.5, 0.8333333333333334]", "\"uv\": [0.1, 0.8333333333333334]");
  EXPECT_NE(msg.find("views[1].uv: a must increase with col"), std::string::npos) << msg;
  // A UV position outside the rectangle.
  write_text(lf / "lightfield.json", good);
  msg = manifest_error(lf, "\"uv\": [0.5, 0.5]", "\"uv\": [0.5, 1.5]");
  EXPECT_NE(msg.find("views[4].uv: (0.5, 1.5) lies outside the UV rectangle"), std::string::npos)
      << msg;
}

TEST(Manifest, JsonSyntaxErrorsGiveTheBytePosition) {
  const fs::path dir = scratch_dir();
  const fs::path lf = small_lf(dir);
  const std::string msg = manifest_error(lf, "\"grid\": {", "\"grid\" {");
  const std::string want = (lf / "lightfield.json").string() + ": invalid JSON at byte ";
  EXPECT_EQ(msg.substr(0, want.size()), want) << msg;
  EXPECT_NE(msg.find("line 4"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("[json.exception"), std::string::npos) << msg;
}

TEST(Manifest, ANumberBeyondADoubleNamesTheFileAndItsPlace) {
  // JSON has no infinity, but 1e999 parses as one; the parser refuses it without a position.
  const fs::path dir = scratch_dir();
  const fs::path lf = small_lf(dir);
  const std::string json = read_text(lf / "lightfield.json");
  const std::string msg = manifest_error(lf, "\"grid\": {", "\"junk\": 1e999, \"grid\": {");
  const std::string want = (lf / "lightfield.json").string() + ": invalid JSON at line ";
  EXPECT_EQ(msg.substr(0, want.size()), want) << msg;
  // Where the number is: the line of "grid" in the file as it was.
  const size_t at = json.find("\"grid\": {");
  const size_t line = 1 + size_t(std::count(json.begin(), json.begin() + long(at), '\n'));
  const size_t column = at - json.rfind('\n', at) + 8;  // after "junk":
  EXPECT_NE(msg.find("line " + std::to_string(line) + ", column " + std::to_string(column) +
                     ": the number 1e999 does not fit a double"),
            std::string::npos)
      << msg;
  EXPECT_EQ(msg.find("[json.exception"), std::string::npos) << msg;
}

// Found with fuzz_manifest under UBSan (hand-made inputs near the int limit): the texture
// layout's checks added and multiplied its fields in int, which overflowed for a gutter or a tile
// count of 2^31 - 1 and let a wrapped sum pass. Now every such layout is an error naming the
// field, with the true product.
TEST(Manifest, TextureLayoutNumbersNearTheIntLimitNameTheField) {
  const fs::path dir = scratch_dir();
  const fs::path lf = small_lf(dir);  // 3x3 views of 4x2
  const std::string file = (lf / "lightfield.json").string();
  const std::string unpacked = read_text(lf / "lightfield.json");
  const std::string layout =
      R"("texture": {"file": "texture.ktx2", "format": "rgba8", "encoder": "none", "layers": 9,
         "tiles_x": 1, "tiles_y": 1, "tile_width": 4, "tile_height": 2, "gutter": 0,
         "layer_width": 4, "layer_height": 2}, "views": [)";
  std::string good = unpacked;
  good.replace(good.find("\"views\": ["), 10, layout);
  write_text(lf / "lightfield.json", good);
  ASSERT_TRUE(read_manifest(lf / "lightfield.json").texture.has_value());
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"\"gutter\": 0", "\"gutter\": 2147483647",
       file + ": texture.tile_width: 4 cannot hold a view of width 4 with a gutter of 2147483647"},
      {"\"tiles_x\": 1", "\"tiles_x\": 2147483647",
       file + ": texture.layer_width: expected tiles_x * tile_width = 8589934588, got 4"},
      {"\"tiles_y\": 1", "\"tiles_y\": 2147483647",
       file + ": texture.layer_height: expected tiles_y * tile_height = 4294967294, got 2"},
      {"\"tiles_x\": 1, \"tiles_y\": 1, \"tile_width\": 4, \"tile_height\": 2, \"gutter\": 0,\n"
       "         \"layer_width\": 4, \"layer_height\": 2",
       "\"tiles_x\": 16384, \"tiles_y\": 32768, \"tile_width\": 4, \"tile_height\": 2, "
       "\"gutter\": 0, \"layer_width\": 65536, \"layer_height\": 65536",
       file + ": texture: 536870912 tiles per layer; lfedit reads at most 2^24"},
      {"\"tiles_x\": 1, \"tiles_y\": 1, \"tile_width\": 4, \"tile_height\": 2, \"gutter\": 0,\n"
       "         \"layer_width\": 4",
       "\"tiles_x\": 32768, \"tiles_y\": 1, \"tile_width\": 4, \"tile_height\": 2, "
       "\"gutter\": 0, \"layer_width\": 131072",
       file + ": texture.layer_width: 131072 texels; a texture layer has at most 65536"},
  };
  for (const Case& c : cases) {
    write_text(lf / "lightfield.json", good);
    const std::string msg = manifest_error(lf, c.from, c.to);
    EXPECT_EQ(msg.substr(0, c.message.size()), c.message) << "replacing " << c.from << "\n" << msg;
  }
}

TEST(Manifest, OpenNeedsALightFieldFolder) {
  const fs::path dir = scratch_dir();
  EXPECT_THROW(LightField::open(dir / "nothing.lf"), Error);
  fs::create_directories(dir / "empty.lf");
  try {
    LightField::open(dir / "empty.lf");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("empty.lf: not a light field folder (lightfield.json is "
                                         "missing)"),
              std::string::npos)
        << e.what();
  }
}

TEST(WriteLightField, WritesViewsAndAManifestThatOpenReads) {
  const fs::path dir = scratch_dir();
  const fs::path lf = small_lf(dir, 2, 3);
  EXPECT_TRUE(fs::exists(lf / "views" / "r001_c002.png"));
  EXPECT_TRUE(hidden_entries(dir).empty());
  auto opened = LightField::open(lf);
  EXPECT_EQ(opened->info().alpha, AlphaMode::Straight);  // PNG holds straight alpha
  EXPECT_EQ(opened->info().views[5].file, "views/r001_c002.png");
  EXPECT_EQ(opened->info().provenance.matting_json, R"({"method":"bayesian","sigma":[1,2]})");
  opened->load_all_views(Channels::Rgba);
  const LightFieldInfo info = grid_info(2, 3, 4, 2, ColorSpace::Srgb);
  auto mem = make_lf(info, manifest_pattern);
  for (int v = 0; v < 6; ++v) {
    EXPECT_LE(max_abs_diff(opened->view_image(v), mem->view_image(v)), 0.006f) << v;
  }
  // The manifest lists one view per line.
  const std::string json = read_text(lf / "lightfield.json");
  EXPECT_NE(json.find("\n    {\"row\": 0, \"col\": 1, \"uv\": ["), std::string::npos) << json;
  // Trailing separators are fine.
  write_lightfield(dir / "slash.lf/", info, make_views(info, manifest_pattern));
  EXPECT_TRUE(fs::exists(dir / "slash.lf" / "lightfield.json"));
  EXPECT_TRUE(hidden_entries(dir).empty());
}

TEST(WriteLightField, AFailedWriteLeavesTheOldFolderAndNoTemporaries) {
  const fs::path dir = scratch_dir();
  const fs::path lf = small_lf(dir);
  const std::string before = read_text(lf / "lightfield.json");
  const LightFieldInfo info = grid_info(3, 3, 4, 2, ColorSpace::Linear);
  // A view producer that fails half way (as a corrupt input view would).
  auto failing = [&](int i) -> Image {
    if (i == 5) throw Error("input view 5 is broken");
    return Image(4, 2, Rgba(0.5f));
  };
  EXPECT_THROW(write_lightfield(lf, info, failing), Error);
  EXPECT_EQ(read_text(lf / "lightfield.json"), before);
  EXPECT_TRUE(fs::exists(lf / "views" / "r002_c002.png"));
  EXPECT_TRUE(hidden_entries(dir).empty());
  // A view of the wrong size.
  std::vector<Image> views = make_views(info, manifest_pattern);
  views[7] = Image(3, 2);
  try {
    write_lightfield(lf, info, views);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("view 7 (row 2, col 1) is 3x2 but the light field's "
                                         "views are 4x2"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(read_text(lf / "lightfield.json"), before);
  EXPECT_TRUE(hidden_entries(dir).empty());
  // A successful write replaces it entirely (no stale view files survive).
  write_lightfield(lf, info, make_views(info, manifest_pattern));
  EXPECT_FALSE(fs::exists(lf / "views" / "r000_c000.png"));
  EXPECT_TRUE(fs::exists(lf / "views" / "r000_c000.exr"));
  EXPECT_EQ(read_manifest(lf / "lightfield.json").color_space, ColorSpace::Linear);
  EXPECT_TRUE(hidden_entries(dir).empty());
}

TEST(WriteLightField, RefusesToReplaceWhatIsNotALightField) {
  const fs::path dir = scratch_dir();
  fs::create_directories(dir / "docs");
  write_text(dir / "docs" / "thesis.tex", "precious");
  const LightFieldInfo info = grid_info(1, 1, 1, 1);
  const auto views = make_views(info, manifest_pattern);
  EXPECT_THROW(write_lightfield(dir / "docs", info, views), Error);
  EXPECT_EQ(read_text(dir / "docs" / "thesis.tex"), "precious");
  write_text(dir / "file.lf", "x");
  EXPECT_THROW(write_lightfield(dir / "file.lf", info, views), Error);
  // An empty folder may be used, and missing parents are created.
  fs::create_directories(dir / "empty.lf");
  write_lightfield(dir / "empty.lf", info, views);
  write_lightfield(dir / "a" / "b" / "c.lf", info, views);
  EXPECT_TRUE(fs::exists(dir / "a" / "b" / "c.lf" / "lightfield.json"));
  // An inconsistent info is refused before anything is written.
  LightFieldInfo bad = info;
  bad.views.clear();
  EXPECT_THROW(write_lightfield(dir / "bad.lf", bad, views), Error);
  EXPECT_FALSE(fs::exists(dir / "bad.lf"));
  EXPECT_TRUE(hidden_entries(dir).empty());
}

TEST(Validate, RejectsDegenerateAndNonFiniteGeometry) {
  LightFieldInfo info = grid_info(2, 2, 2, 2);
  EXPECT_NO_THROW(info.validate("here"));
  LightFieldInfo flat = info;
  flat.st.up = 2.0 * flat.st.right;
  EXPECT_THROW(flat.validate("here"), Error);
  LightFieldInfo nan = info;
  nan.uv.origin.x = std::numeric_limits<double>::quiet_NaN();
  try {
    nan.validate("here");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "here: uv: the rectangle has a coordinate that is not finite");
  }
  LightFieldInfo empty = info;
  empty.width = 0;
  EXPECT_THROW(empty.validate("here"), Error);
  LightFieldInfo version = info;
  version.version = 3;
  EXPECT_THROW(version.validate("here"), Error);
  // Planes need not be parallel.
  LightFieldInfo tilted = info;
  tilted.st.right = Vec3(1.0, 0.0, 0.3);
  EXPECT_NO_THROW(tilted.validate("here"));
}

TEST(Describe, SummarisesGeometryStorageAndProvenance) {
  const fs::path dir = scratch_dir();
  const fs::path path = small_lf(dir);
  auto lf = LightField::open(path);
  const std::string d = describe_lightfield(*lf);
  for (const char* want :
       {"grid          3 x 3 = 9 views", "view size     4 x 2 texels",
        "colour        sRGB, alpha straight",
        "UV plane      origin (-0.15, -0.15, 0), right (0.3, 0, 0), up (0, 0.3, 0)",
        "centre (0, 0, -1), size 1 x 1 m", "0.1 m between columns, 0.1 m between rows",
        "parallel, 1 m apart", "in 10 files",
        "decoded       288 B as 8-bit sRGB RGBA (0 of 9 views loaded)",
        "source        test:manifest", "calibration   0.41 px RMS", "bayesian"}) {
    EXPECT_NE(d.find(want), std::string::npos) << "missing '" << want << "' in\n" << d;
  }
}

}  // namespace
}  // namespace lf::test
