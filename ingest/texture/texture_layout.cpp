// The texture formats' facts, the layout planner and the texture addressing
// (lf/texture_layout.hpp).
#include "lf/texture_layout.hpp"

#include <algorithm>
#include <numeric>

#include "lf/error.hpp"

namespace lf {

namespace {

struct FormatFacts {
  TextureFormat format;
  const char* name;
  int block_size;   // texels per block side
  int block_bytes;  // bytes per block (or texel)
  bool packable;
};

constexpr FormatFacts kFormats[] = {
    {TextureFormat::Bc1Srgb, "bc1", 4, 8, true},
    {TextureFormat::Bc3Srgb, "bc3", 4, 16, true},
    {TextureFormat::Rgba8Srgb, "rgba8", 1, 4, true},
    {TextureFormat::Rgba32F, "rgba32f", 1, 16, false},
    {TextureFormat::Rgba16, "rgba16", 1, 8, false},
};

const FormatFacts& facts(TextureFormat f) {
  for (const FormatFacts& entry : kFormats) {
    if (entry.format == f) return entry;
  }
  internal_error(__FILE__, __LINE__, "unknown texture format");
}

long long ceil_div(long long a, long long b) { return (a + b - 1) / b; }
long long round_up(long long v, long long multiple) { return ceil_div(v, multiple) * multiple; }

std::string size_text(long long w, long long h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

const char* format_name(TextureFormat f) { return facts(f).name; }

std::optional<TextureFormat> format_from_name(std::string_view name) {
  for (const FormatFacts& entry : kFormats) {
    if (name == entry.name) return entry.format;
  }
  return std::nullopt;
}

int block_bytes(TextureFormat f) { return facts(f).block_bytes; }
int block_size(TextureFormat f) { return facts(f).block_size; }
bool block_compressed(TextureFormat f) { return facts(f).block_size > 1; }
bool packable(TextureFormat f) { return facts(f).packable; }

long long TextureLayout::layer_bytes() const {
  const long long bs = block_size(format);
  return ceil_div(layer_width, bs) * ceil_div(layer_height, bs) * block_bytes(format);
}

TextureAddress address_of_slot(const TextureLayout& L, int slot) {
  LF_CHECK(L.tiles_x > 0 && L.tiles_y > 0, "address_of_slot: a layout without tiles");
  LF_CHECK(slot >= 0 && (long long)slot < (long long)L.layers * L.slots_per_layer(),
           "address_of_slot: slot " + std::to_string(slot) + " outside the layout");
  TextureAddress a;
  a.slot = slot;
  a.layer = slot / L.slots_per_layer();
  a.tile_x = slot % L.tiles_x;
  a.tile_y = (slot / L.tiles_x) % L.tiles_y;
  a.tile = {a.tile_x * L.tile_width, a.tile_y * L.tile_height, L.tile_width, L.tile_height};
  a.view = {a.tile.x + L.gutter, a.tile.y + L.gutter, L.view_width, L.view_height};
  return a;
}

TextureAddress address_of_view(const TextureLayout& L, int view) {
  LF_CHECK(view >= 0 && size_t(view) < L.slot_of_view.size() && L.slot_of_view[size_t(view)] >= 0,
           "address_of_view: view " + std::to_string(view) + " has no slot");
  return address_of_slot(L, L.slot_of_view[size_t(view)]);
}

int view_of_slot(const TextureLayout& L, int slot) {
  const auto it = std::find(L.slot_of_view.begin(), L.slot_of_view.end(), slot);
  return slot < 0 || it == L.slot_of_view.end() ? -1 : int(it - L.slot_of_view.begin());
}

std::vector<int> views_in_layer(const TextureLayout& L, int layer) {
  std::vector<int> out;
  for (size_t v = 0; v < L.slot_of_view.size(); ++v) {
    if (L.slot_of_view[v] >= 0 && address_of_slot(L, L.slot_of_view[v]).layer == layer) {
      out.push_back(int(v));
    }
  }
  return out;
}

TextureLayout plan_texture_layout(int w, int h, int view_count, const std::vector<int>& views,
                                  const TexturePlanOptions& o) {
  LF_CHECK(w > 0 && h > 0 && view_count > 0, "plan_texture_layout: empty views or light field");
  LF_CHECK(o.max_layers > 0 && o.max_layer_size > 0 && o.gutter >= 0 && o.tiled_view_align > 0,
           "plan_texture_layout: bad limits");
  LF_CHECK(!views.empty(), "plan_texture_layout: no views to place");
  const int block = block_size(o.format);
  LF_CHECK(o.gutter % block == 0, "plan_texture_layout: the gutter splits blocks");
  TextureLayout L;
  L.format = o.format;
  L.view_width = w;
  L.view_height = h;
  L.slot_of_view.assign(size_t(view_count), -1);
  for (size_t i = 0; i < views.size(); ++i) {
    LF_CHECK(views[i] >= 0 && views[i] < view_count,
             "plan_texture_layout: view index out of range");
    LF_CHECK(i == 0 || views[i] > views[i - 1],
             "plan_texture_layout: views not sorted and distinct");
    L.slot_of_view[size_t(views[i])] = int(i);
  }
  const long long n = (long long)views.size();

  const long long single_w = round_up(w, block), single_h = round_up(h, block);
  if (n <= o.max_layers && single_w <= o.max_layer_size && single_h <= o.max_layer_size) {
    // One view per layer: no tiling, so no gutter; GL_CLAMP_TO_EDGE does the gutter's work.
    L.tile_width = L.layer_width = int(single_w);
    L.tile_height = L.layer_height = int(single_h);
    L.layers = int(n);
    return L;
  }

  const long long align = std::lcm((long long)block, (long long)o.tiled_view_align);
  const long long tile_w = round_up(w, align) + 2LL * o.gutter;
  const long long tile_h = round_up(h, align) + 2LL * o.gutter;
  const long long fit_x = o.max_layer_size / tile_w;  // tiles a layer can hold along x
  const long long fit_y = o.max_layer_size / tile_h;
  const long long per_layer = ceil_div(n, o.max_layers);  // tiles each layer needs at least
  if (fit_x * fit_y < per_layer) {
    const long long fit = fit_x * fit_y;
    throw Error(o.error_prefix + ": " + std::to_string(n) + " views of " + size_text(w, h) +
                " need " + std::to_string(n) + " layers, or " + std::to_string(per_layer) +
                " tiles of " + size_text(tile_w, tile_h) + " (gutter " + std::to_string(o.gutter) +
                ") in each of " + std::to_string(o.max_layers) + " layers; " + o.limits_by +
                " allows " + std::to_string(o.max_layers) + " layers of at most " +
                size_text(o.max_layer_size, o.max_layer_size) + " texels, which hold " +
                (fit == 0 ? std::string("no such tile")
                          : std::to_string(fit) + (fit == 1 ? " such tile" : " such tiles")) +
                " each");
  }
  // The grid with the shortest longer side holds the views in the least square-ish memory;
  // among equals, fewest tiles wastes least.
  long long best_x = 0, best_y = 0, best_side = 0;
  for (long long tx = 1; tx <= std::min(fit_x, per_layer); ++tx) {
    const long long ty = ceil_div(per_layer, tx);
    if (ty > fit_y) continue;
    const long long side = std::max(tx * tile_w, ty * tile_h);
    if (best_x == 0 || side < best_side || (side == best_side && tx * ty < best_x * best_y)) {
      best_x = tx;
      best_y = ty;
      best_side = side;
    }
  }
  LF_CHECK(best_x > 0, "plan_texture_layout: no grid found although one fits");
  L.gutter = o.gutter;
  L.tile_width = int(tile_w);
  L.tile_height = int(tile_h);
  L.tiles_x = int(best_x);
  L.tiles_y = int(best_y);
  L.layer_width = int(best_x * tile_w);
  L.layer_height = int(best_y * tile_h);
  L.layers = int(ceil_div(n, best_x * best_y));
  return L;
}

}  // namespace lf
