// The one texture layout (lf/texture_layout.hpp): the formats' facts, the planner's promises over
// many sizes and limits, the addressing and its round trips, and the layouts pack produced before
// the planners were merged (the GPU's are pinned in tests/render/gpu_platform_test.cpp).
#include "lf/texture_layout.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <tuple>

#include "ingest_support.hpp"
#include "lf/error.hpp"
#include "lf/lightfield.hpp"
#include "lf/pack.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

std::vector<int> every_view(int n) {
  std::vector<int> views(static_cast<size_t>(n));
  for (int v = 0; v < n; ++v) views[size_t(v)] = v;
  return views;
}

long long ceil_div(long long a, long long b) { return (a + b - 1) / b; }
long long round_up(long long v, long long m) { return ceil_div(v, m) * m; }

bool overlap(const TexelRect& a, const TexelRect& b) {
  return a.x < b.x + b.width && b.x < a.x + a.width && a.y < b.y + b.height && b.y < a.y + a.height;
}

bool inside(const TexelRect& in, const TexelRect& out) {
  return in.x >= out.x && in.y >= out.y && in.x + in.width <= out.x + out.width &&
         in.y + in.height <= out.y + out.height;
}

TEST(TextureFormat, FactsAndNames) {
  struct Want {
    TextureFormat format;
    const char* name;
    int block, bytes;
    bool compressed, packable;
  };
  for (const Want& w : {Want{TextureFormat::Bc1Srgb, "bc1", 4, 8, true, true},
                        Want{TextureFormat::Bc3Srgb, "bc3", 4, 16, true, true},
                        Want{TextureFormat::Rgba8Srgb, "rgba8", 1, 4, false, true},
                        Want{TextureFormat::Rgba32F, "rgba32f", 1, 16, false, false}}) {
    SCOPED_TRACE(w.name);
    EXPECT_STREQ(format_name(w.format), w.name);
    EXPECT_EQ(format_from_name(w.name), w.format);
    EXPECT_EQ(block_size(w.format), w.block);
    EXPECT_EQ(block_bytes(w.format), w.bytes);
    EXPECT_EQ(block_compressed(w.format), w.compressed);
    EXPECT_EQ(packable(w.format), w.packable);
  }
  EXPECT_FALSE(format_from_name("bc7").has_value());
  EXPECT_FALSE(format_from_name("BC1").has_value());
  EXPECT_FALSE(format_from_name("").has_value());
}

TEST(TextureLayout, BytesFollowTheFormat) {
  TextureLayout L;
  L.layers = 3;
  L.layer_width = 16;
  L.layer_height = 8;
  L.format = TextureFormat::Bc1Srgb;
  EXPECT_EQ(L.layer_bytes(), 4 * 2 * 8);
  EXPECT_EQ(L.bytes(), 3 * 4 * 2 * 8);
  L.format = TextureFormat::Bc3Srgb;
  EXPECT_EQ(L.bytes(), 3 * 4 * 2 * 16);
  L.format = TextureFormat::Rgba8Srgb;
  EXPECT_EQ(L.bytes(), 3 * 16 * 8 * 4);
  L.format = TextureFormat::Rgba32F;
  EXPECT_EQ(L.bytes(), 3 * 16 * 8 * 16);
}

// The addressing as the header states it, on a layout written out by hand: 3x2 tiles of 20x16
// with a gutter of 4 around views of 10x7.
TEST(TextureAddress, MatchesTheDocumentedFormula) {
  TextureLayout L;
  L.view_width = 10;
  L.view_height = 7;
  L.gutter = 4;
  L.tile_width = 20;
  L.tile_height = 16;
  L.tiles_x = 3;
  L.tiles_y = 2;
  L.layers = 2;
  L.layer_width = 60;
  L.layer_height = 32;
  L.slot_of_view = every_view(12);
  const TextureAddress a = address_of_slot(L, 10);  // layer 1, tile 4 of 6: column 1, row 1
  EXPECT_EQ(a.slot, 10);
  EXPECT_EQ(a.layer, 1);
  EXPECT_EQ(a.tile_x, 1);
  EXPECT_EQ(a.tile_y, 1);
  EXPECT_EQ(a.tile, (TexelRect{20, 16, 20, 16}));
  EXPECT_EQ(a.view, (TexelRect{24, 20, 10, 7}));
  const TextureAddress b = address_of_slot(L, 2);
  EXPECT_EQ(std::tuple(b.layer, b.tile_x, b.tile_y), std::tuple(0, 2, 0));
  EXPECT_EQ(b.view, (TexelRect{44, 4, 10, 7}));
  for (int s = 0; s < 12; ++s) {
    const TextureAddress c = address_of_slot(L, s);
    EXPECT_EQ(c.layer, s / 6);
    EXPECT_EQ(c.tile_x, s % 3);
    EXPECT_EQ(c.tile_y, (s / 3) % 2);
    EXPECT_EQ(c.view.x, c.tile_x * 20 + 4);
    EXPECT_EQ(c.view.y, c.tile_y * 16 + 4);
  }
  EXPECT_THROW(address_of_slot(L, 12), InternalError);
  EXPECT_THROW(address_of_slot(L, -1), InternalError);
}

TEST(TextureAddress, SlotsAndViewsRoundTrip) {
  const std::vector<int> views = {1, 2, 5, 8, 9, 13};
  TexturePlanOptions o;
  o.max_layers = 2;
  o.max_layer_size = 64;
  const TextureLayout L = plan_texture_layout(6, 5, 16, views, o);
  ASSERT_GT(L.slots_per_layer(), 1);
  for (size_t k = 0; k < views.size(); ++k) {
    const int v = views[k];
    EXPECT_EQ(L.slot_of_view[size_t(v)], int(k));  // slots in the order of the views
    EXPECT_EQ(address_of_view(L, v).slot, int(k));
    EXPECT_EQ(view_of_slot(L, int(k)), v);
  }
  for (int v = 0; v < 16; ++v) {
    if (std::find(views.begin(), views.end(), v) == views.end()) {
      EXPECT_EQ(L.slot_of_view[size_t(v)], -1);
      EXPECT_THROW(address_of_view(L, v), InternalError);
    }
  }
  // Tiles past the last view are nobody's; negative slots neither.
  EXPECT_EQ(view_of_slot(L, int(views.size())), -1);
  EXPECT_EQ(view_of_slot(L, -1), -1);
  std::vector<int> seen;
  for (int layer = 0; layer < L.layers; ++layer) {
    for (int v : views_in_layer(L, layer)) {
      EXPECT_EQ(address_of_view(L, v).layer, layer);
      seen.push_back(v);
    }
  }
  EXPECT_EQ(seen, views);
  EXPECT_TRUE(views_in_layer(L, L.layers).empty());
}

// Every promise of plan_texture_layout, for one set of inputs, or (when it throws) that no
// layout can exist.
void check_plan(int w, int h, int view_count, const std::vector<int>& views,
                const TexturePlanOptions& o) {
  const int block = block_size(o.format);
  const long long n = (long long)views.size();
  const long long single_w = round_up(w, block), single_h = round_up(h, block);
  const bool one_per_layer =
      n <= o.max_layers && single_w <= o.max_layer_size && single_h <= o.max_layer_size;
  const long long align = std::lcm((long long)block, (long long)o.tiled_view_align);
  const long long tile_w = round_up(w, align) + 2LL * o.gutter;
  const long long tile_h = round_up(h, align) + 2LL * o.gutter;
  const long long fit = (o.max_layer_size / tile_w) * (o.max_layer_size / tile_h);
  const bool possible = one_per_layer || fit * o.max_layers >= n;

  if (!possible) {
    const std::string e = error_of([&] { plan_texture_layout(w, h, view_count, views, o); });
    EXPECT_EQ(e.rfind(o.error_prefix + ": ", 0), 0u) << e;
    EXPECT_NE(
        e.find(std::to_string(n) + " views of " + std::to_string(w) + "x" + std::to_string(h)),
        std::string::npos)
        << e;
    EXPECT_NE(e.find("tiles of " + std::to_string(tile_w) + "x" + std::to_string(tile_h) +
                     " (gutter " + std::to_string(o.gutter) + ")"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find(std::to_string(o.max_layers) + " layers of at most " +
                     std::to_string(o.max_layer_size) + "x" + std::to_string(o.max_layer_size)),
              std::string::npos)
        << e;
    return;
  }
  const TextureLayout L = plan_texture_layout(w, h, view_count, views, o);
  EXPECT_EQ(L.format, o.format);
  EXPECT_EQ(L.view_width, w);
  EXPECT_EQ(L.view_height, h);
  EXPECT_EQ(L.slot_of_view.size(), size_t(view_count));
  EXPECT_GE(L.layers, 1);
  EXPECT_LE(L.layers, o.max_layers);
  EXPECT_LE(L.layer_width, o.max_layer_size);
  EXPECT_LE(L.layer_height, o.max_layer_size);
  EXPECT_EQ(L.layer_width, L.tiles_x * L.tile_width);
  EXPECT_EQ(L.layer_height, L.tiles_y * L.tile_height);
  EXPECT_LT((long long)(L.layers - 1) * L.slots_per_layer(), n);  // no layer wholly unused
  EXPECT_GE((long long)L.layers * L.slots_per_layer(), n);
  if (block_compressed(o.format)) {
    EXPECT_EQ(L.tile_width % 4, 0);
    EXPECT_EQ(L.tile_height % 4, 0);
    EXPECT_EQ(L.gutter % 4, 0);
  }
  if (one_per_layer) {
    EXPECT_EQ(L.slots_per_layer(), 1);
    EXPECT_EQ(L.gutter, 0);
    EXPECT_EQ(L.layers, n);
    EXPECT_EQ(L.tile_width, single_w);
    EXPECT_EQ(L.tile_height, single_h);
  } else {
    EXPECT_EQ(L.gutter, o.gutter);
    EXPECT_EQ(L.tile_width, tile_w);
    EXPECT_EQ(L.tile_height, tile_h);
    // The most nearly square grid: no grid within the limits that holds the views has a shorter
    // longer side, nor the same side with fewer tiles.
    const long long side = std::max<long long>(L.layer_width, L.layer_height);
    const long long per_layer = ceil_div(n, o.max_layers);
    for (long long tx = 1; tx * tile_w <= o.max_layer_size; ++tx) {
      for (long long ty = 1; ty * tile_h <= o.max_layer_size; ++ty) {
        if (tx * ty < per_layer) continue;
        const long long other = std::max(tx * tile_w, ty * tile_h);
        EXPECT_TRUE(other > side || (other == side && tx * ty >= L.slots_per_layer()))
            << tx << "x" << ty << " tiles beat " << L.tiles_x << "x" << L.tiles_y;
      }
    }
  }
  // Every placed view: inside its tile, its tile inside the layer, the gutter around it, no two
  // tiles overlapping; BC tiles start on block boundaries.
  std::map<int, std::vector<TexelRect>> tiles_of_layer;
  int placed = 0;
  for (int v = 0; v < view_count; ++v) {
    const bool wanted = std::find(views.begin(), views.end(), v) != views.end();
    EXPECT_EQ(L.slot_of_view[size_t(v)] >= 0, wanted) << "view " << v;
    if (!wanted) continue;
    ++placed;
    const TextureAddress a = address_of_view(L, v);
    EXPECT_EQ(view_of_slot(L, a.slot), v);
    EXPECT_GE(a.layer, 0);
    EXPECT_LT(a.layer, L.layers);
    EXPECT_EQ(a.view.width, w);
    EXPECT_EQ(a.view.height, h);
    EXPECT_TRUE(inside(a.view, a.tile));
    EXPECT_TRUE(inside(a.tile, TexelRect{0, 0, L.layer_width, L.layer_height}));
    EXPECT_EQ(a.view.x - a.tile.x, L.gutter);
    EXPECT_EQ(a.view.y - a.tile.y, L.gutter);
    EXPECT_GE(a.tile.x + a.tile.width - (a.view.x + a.view.width), L.gutter);
    EXPECT_GE(a.tile.y + a.tile.height - (a.view.y + a.view.height), L.gutter);
    if (block_compressed(o.format)) {
      EXPECT_EQ(a.tile.x % 4, 0);
      EXPECT_EQ(a.tile.y % 4, 0);
    }
    for (const TexelRect& other : tiles_of_layer[a.layer]) {
      EXPECT_FALSE(overlap(a.tile, other)) << "view " << v << " overlaps another tile";
    }
    tiles_of_layer[a.layer].push_back(a.tile);
  }
  EXPECT_EQ(placed, n);
}

TEST(TexturePlan, EveryLayoutKeepsItsPromisesOrIsImpossible) {
  int planned = 0, impossible = 0;
  for (TextureFormat format : {TextureFormat::Rgba8Srgb, TextureFormat::Rgba32F,
                               TextureFormat::Bc1Srgb, TextureFormat::Bc3Srgb}) {
    for (int n : {1, 2, 5, 9, 17, 40, 81}) {
      for (int max_layers : {1, 2, 3, 8, 81}) {
        for (int max_size : {4, 20, 45, 100, 300}) {
          for (auto [w, h] : {std::pair{1, 1}, std::pair{8, 8}, std::pair{30, 6}, std::pair{5, 17},
                              std::pair{13, 7}}) {
            for (auto [gutter, align] :
                 {std::pair{0, 1}, std::pair{4, 1}, std::pair{4, 4}, std::pair{2, 1}}) {
              if (gutter % block_size(format)) continue;
              TexturePlanOptions o;
              o.format = format;
              o.max_layers = max_layers;
              o.max_layer_size = max_size;
              o.gutter = gutter;
              o.tiled_view_align = align;
              o.error_prefix = "light field 'lf'";
              SCOPED_TRACE(::testing::Message()
                           << format_name(format) << ": " << n << " views of " << w << "x" << h
                           << ", " << max_layers << " layers of " << max_size << ", gutter "
                           << gutter << ", align " << align);
              // All views of n, and every other view of 2n.
              check_plan(w, h, n, every_view(n), o);
              std::vector<int> half;
              for (int i = 0; i < n; ++i) half.push_back(2 * i);
              check_plan(w, h, 2 * n, half, o);
              try {
                plan_texture_layout(w, h, n, every_view(n), o);
                ++planned;
              } catch (const Error&) {
                ++impossible;
              }
              if (::testing::Test::HasFailure()) return;
            }
          }
        }
      }
    }
  }
  // Both outcomes occur often.
  EXPECT_GT(planned, 1000);
  EXPECT_GT(impossible, 1000);
}

TEST(TexturePlan, ImpossibleLayoutNamesTheSizes) {
  TexturePlanOptions o;
  o.max_layers = 4;
  o.max_layer_size = 1024;
  o.error_prefix = "light field 'cotton'";
  o.limits_by = "the GPU";
  const std::string e = error_of([&] { plan_texture_layout(512, 512, 25, every_view(25), o); });
  EXPECT_EQ(e,
            "light field 'cotton': 25 views of 512x512 need 25 layers, or 7 tiles of 516x516 "
            "(gutter 2) in each of 4 layers; the GPU allows 4 layers of at most 1024x1024 "
            "texels, which hold 1 such tile each");
  // A view larger than a layer: no tile fits.
  o.max_layers = 8;
  EXPECT_NE(error_of([&] { plan_texture_layout(2048, 16, 1, {0}, o); }).find("no such tile"),
            std::string::npos);
}

TEST(TexturePlan, MisuseIsABug) {
  TexturePlanOptions o;
  EXPECT_THROW(plan_texture_layout(8, 8, 4, {}, o), InternalError);
  EXPECT_THROW(plan_texture_layout(8, 8, 4, {2, 1}, o), InternalError);
  EXPECT_THROW(plan_texture_layout(8, 8, 4, {1, 1}, o), InternalError);
  EXPECT_THROW(plan_texture_layout(8, 8, 4, {4}, o), InternalError);
  o.format = TextureFormat::Bc1Srgb;  // a gutter of 2 would split BC blocks between views
  EXPECT_THROW(plan_texture_layout(8, 8, 4, {0}, o), InternalError);
}

// What plan_pack_layout produced before the planners were merged (recorded from the code of
// commit bf0d4d1): pack's files must stay the same.
TEST(TexturePlan, PackLayoutsAreThoseOfBefore) {
  struct Known {
    int w, h, n, max_layers, max_size;
    bool bc;
    int layers, tiles_x, tiles_y, tile_w, tile_h, gutter, layer_w, layer_h;
  };
  const Known known[] = {
      {512, 512, 81, 2048, 16384, false, 81, 1, 1, 512, 512, 0, 512, 512},
      {512, 512, 81, 2048, 16384, true, 81, 1, 1, 512, 512, 0, 512, 512},
      {512, 512, 81, 16, 16384, false, 14, 2, 3, 520, 520, 4, 1040, 1560},
      {512, 512, 81, 16, 16384, true, 14, 2, 3, 520, 520, 4, 1040, 1560},
      {64, 64, 1024, 512, 16384, false, 512, 1, 2, 72, 72, 4, 72, 144},
      {64, 64, 1024, 512, 16384, true, 512, 1, 2, 72, 72, 4, 72, 144},
      {30, 6, 40, 3, 300, false, 3, 2, 7, 40, 16, 4, 80, 112},
      {30, 6, 40, 3, 300, true, 3, 2, 7, 40, 16, 4, 80, 112},
      {5, 17, 40, 2, 300, false, 2, 5, 4, 16, 28, 4, 80, 112},
      {5, 17, 40, 2, 300, true, 2, 5, 4, 16, 28, 4, 80, 112},
      {13, 7, 100, 8, 4096, false, 7, 3, 5, 24, 16, 4, 72, 80},
      {13, 7, 100, 8, 4096, true, 7, 3, 5, 24, 16, 4, 72, 80},
      {96, 96, 81, 9, 16384, true, 9, 3, 3, 104, 104, 4, 312, 312},
      {6, 5, 25, 4, 16384, false, 3, 3, 3, 16, 16, 4, 48, 48},
      {33, 33, 289, 4, 2048, true, 4, 9, 9, 44, 44, 4, 396, 396},
      {7, 9, 17, 3, 1000, false, 3, 3, 2, 16, 20, 4, 48, 40},
      {13, 7, 5, 8, 4096, false, 5, 1, 1, 13, 7, 0, 13, 7},
      {13, 7, 5, 8, 4096, true, 5, 1, 1, 16, 8, 0, 16, 8},
      {30, 6, 9, 9, 300, false, 9, 1, 1, 30, 6, 0, 30, 6},
      {30, 6, 9, 9, 300, true, 9, 1, 1, 32, 8, 0, 32, 8},
  };
  for (const Known& k : known) {
    for (TextureFormat format : k.bc ? std::vector{TextureFormat::Bc1Srgb, TextureFormat::Bc3Srgb}
                                     : std::vector{TextureFormat::Rgba8Srgb}) {
      SCOPED_TRACE(::testing::Message()
                   << format_name(format) << ": " << k.n << " views of " << k.w << "x" << k.h
                   << ", " << k.max_layers << " layers of " << k.max_size);
      PackOptions o;
      o.max_layers = k.max_layers;
      o.max_layer_size = k.max_size;
      const TextureLayout L = plan_pack_layout(k.w, k.h, k.n, o, format);
      EXPECT_EQ(std::tuple(L.layers, L.tiles_x, L.tiles_y, L.tile_width, L.tile_height, L.gutter,
                           L.layer_width, L.layer_height),
                std::tuple(k.layers, k.tiles_x, k.tiles_y, k.tile_w, k.tile_h, k.gutter, k.layer_w,
                           k.layer_h));
      EXPECT_EQ(L.format, format);
      EXPECT_EQ(L.slot_of_view, every_view(k.n));  // every view, slot = view
    }
  }
  // Impossible packs still name --max-layers.
  PackOptions o;
  o.max_layers = 4;
  o.max_layer_size = 1024;
  const std::string e = error_of([&] { plan_pack_layout(512, 512, 25, o); });
  EXPECT_EQ(e.rfind("--max-layers: 25 views of 512x512", 0), 0u) << e;
  EXPECT_NE(e.find("7 tiles of 520x520 (gutter 4)"), std::string::npos) << e;
}

// A manifest's "texture" object as the previous version wrote it loads into the same layout
// (field names and meanings unchanged), and is written back byte for byte.
TEST(TexturePlan, ManifestTextureObjectsOfBeforeStillLoad) {
  const std::filesystem::path dir = scratch_dir() / "old.lf";
  const LightFieldInfo info = grid_info(5, 5, 10, 6);
  write_lightfield(dir, info, make_views(info, [](int, int, int) { return Rgba(0, 0, 0, 1); }));
  std::string json = read_text(dir / "lightfield.json");
  const std::string object =
      "  \"texture\": {\"file\": \"texture.ktx2\", \"format\": \"bc3\", \"encoder\": "
      "\"squish-cluster\", \"layers\": 3, \"tiles_x\": 3, \"tiles_y\": 3, \"tile_width\": 20, "
      "\"tile_height\": 16, \"gutter\": 4, \"layer_width\": 60, \"layer_height\": 48}\n";
  const size_t end = json.rfind('}');
  ASSERT_NE(end, std::string::npos);
  json = json.substr(0, end);
  while (!json.empty() && (json.back() == '\n' || json.back() == ' ')) json.pop_back();
  json += ",\n" + object + "}\n";
  write_text(dir / "lightfield.json", json);

  const LightFieldInfo read = read_manifest(dir / "lightfield.json");
  ASSERT_TRUE(read.texture);
  EXPECT_EQ(read.texture->file, "texture.ktx2");
  EXPECT_EQ(read.texture->encoder, "squish-cluster");
  const TextureLayout& L = read.texture->layout;
  EXPECT_EQ(L.format, TextureFormat::Bc3Srgb);
  EXPECT_EQ(std::tuple(L.layers, L.tiles_x, L.tiles_y, L.tile_width, L.tile_height, L.gutter,
                       L.layer_width, L.layer_height),
            std::tuple(3, 3, 3, 20, 16, 4, 60, 48));
  EXPECT_EQ(std::tuple(L.view_width, L.view_height), std::tuple(10, 6));
  EXPECT_EQ(L.slot_of_view, every_view(25));
  // The same layout pack plans today for these views.
  PackOptions o;
  o.max_layers = 4;
  EXPECT_EQ(plan_pack_layout(10, 6, 25, o, TextureFormat::Bc3Srgb), L);
  // View 13: slot 13, layer 1, tile 4 of 9 (column 1, row 1).
  EXPECT_EQ(address_of_view(L, 13).view, (TexelRect{24, 20, 10, 6}));
  const std::string written = manifest_to_json(read);
  for (const char* field :
       {"\"file\": \"texture.ktx2\"", "\"format\": \"bc3\"", "\"encoder\": \"squish-cluster\"",
        "\"layers\": 3", "\"tiles_x\": 3", "\"tiles_y\": 3", "\"tile_width\": 20",
        "\"tile_height\": 16", "\"gutter\": 4", "\"layer_width\": 60", "\"layer_height\": 48"}) {
    EXPECT_NE(written.find(field), std::string::npos) << field << " in\n" << written;
  }
  write_text(dir / "lightfield.json", written);
  EXPECT_EQ(read_manifest(dir / "lightfield.json").texture, read.texture);
}

}  // namespace
}  // namespace lf::test
