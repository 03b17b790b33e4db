// The one texture layout: where a light field's views lie in the layers of a 2D array texture,
// used alike by `lfedit pack` (NAME.lf/texture.ktx2), the loader of packed views, the GPU upload
// and the GLSL generator. One format enum with its facts, one layout type, one planner and one
// addressing function.
//
// Addressing. The views that have a place (TextureLayout::slot_of_view[v] >= 0) are numbered by
// slot, 0 .. placed views - 1. Slot s lives in layer s / (tiles_x * tiles_y), in tile
// (s % tiles_x, (s / tiles_x) % tiles_y) of that layer; the tile's texels start at
// (tile_x * tile_width, tile_y * tile_height) and the view's own texel (x, y) (y down, top row
// first) is at (tile_x * tile_width + gutter + x, tile_y * tile_height + gutter + y). The texels
// of a tile beyond the view (gutter and padding) repeat the view's nearest edge texel, so
// bilinear filtering at a view's edge reads the edge, as GL_CLAMP_TO_EDGE would. Only
// address_of_slot() computes this; everything else asks it.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lf {

// Texel formats of a light field texture. Colour of the 8-bit and BC formats is sRGB-encoded
// premultiplied, alpha linear; Rgba32F holds linear premultiplied floats, Rgba16 the same as
// 16-bit unsigned normalised integers (only in GPU memory: the decoded form of 8-bit sRGB views
// on a software rasterizer, which samples it faster than sRGB8; never in a file).
enum class TextureFormat { Bc1Srgb, Bc3Srgb, Rgba8Srgb, Rgba32F, Rgba16 };

// "bc1", "bc3", "rgba8", "rgba32f": the name lightfield.json and the command line use.
const char* format_name(TextureFormat f);
// The format of that name; nullopt for any other name.
std::optional<TextureFormat> format_from_name(std::string_view name);
// Bytes of one 4x4 block (BC1: 8, BC3: 16) or, for the other formats, of one texel (RGBA8: 4,
// RGBA32F: 16).
int block_bytes(TextureFormat f);
// Texels per block side: 4 for the BC formats, 1 for the others.
int block_size(TextureFormat f);
// Whether texels are stored in S3TC blocks (BC1, BC3).
bool block_compressed(TextureFormat f);
// Whether `lfedit pack` writes the format to texture.ktx2 (BC1, BC3, RGBA8; not RGBA32F, which
// only the GPU upload of float light fields uses).
bool packable(TextureFormat f);

// A rectangle of texels in one layer: columns x .. x + width - 1, rows y .. y + height - 1 (row 0
// is the layer's top row).
struct TexelRect {
  int x = 0, y = 0;
  int width = 0, height = 0;
  bool operator==(const TexelRect&) const = default;
};

// Where the views of a light field lie in a 2D array texture (see the header comment).
struct TextureLayout {
  TextureFormat format = TextureFormat::Rgba8Srgb;  // of the texels
  int view_width = 0, view_height = 0;              // texels of one view
  int gutter = 0;                                   // texels replicated around each view, per side
  // Texels of one tile: the view, 2 * gutter, and padding up to the planner's alignment.
  int tile_width = 0, tile_height = 0;
  int tiles_x = 1, tiles_y = 1;           // tiles per layer along x and y
  int layers = 0;                         // array layers
  int layer_width = 0, layer_height = 0;  // texels of one layer: tiles_x * tile_width, ...
  // Per view of the light field: its slot, or -1 where the view has no place.
  std::vector<int> slot_of_view;

  int slots_per_layer() const { return tiles_x * tiles_y; }
  // Bytes of one layer and of all layers in `format`.
  long long layer_bytes() const;
  long long bytes() const { return layer_bytes() * layers; }
  bool operator==(const TextureLayout&) const = default;
};

// Where one slot lies (address_of_slot, address_of_view).
struct TextureAddress {
  int slot = -1;
  int layer = 0;
  int tile_x = 0, tile_y = 0;  // the tile's column and row in its layer
  TexelRect tile;              // the whole tile, gutter and padding included
  TexelRect view;              // the view's own texels: tile.x + gutter, tile.y + gutter, w x h
};

// THE texture addressing: where slot `slot` (0 <= slot < layers * slots_per_layer(), LF_CHECK)
// lies.
TextureAddress address_of_slot(const TextureLayout& layout, int slot);
// The address of view `view`'s slot; the view must have one (LF_CHECK).
TextureAddress address_of_view(const TextureLayout& layout, int view);
// The view whose slot is `slot`, or -1 when no view has it (an unused tile).
int view_of_slot(const TextureLayout& layout, int slot);
// The views placed in layer `layer`, in increasing order.
std::vector<int> views_in_layer(const TextureLayout& layout, int layer);

struct TexturePlanOptions {
  TextureFormat format = TextureFormat::Rgba8Srgb;
  int max_layers = 2048;       // most array layers
  int max_layer_size = 16384;  // largest layer side in texels
  // Texels replicated around each view, per side, when views share layers (one view per layer
  // has none: the sampler's clamp to edge does the same). A multiple of the format's block size.
  int gutter = 2;
  // When views share layers, the view part of a tile is rounded up to a multiple of this and of
  // the format's block size (pack: 4, so that its tiled RGBA8 and BC layouts agree; the GPU: 1).
  int tiled_view_align = 1;
  // How an impossible layout's lf::Error begins ("light field 'cotton'", "--max-layers") and
  // who sets the limits it names ("the GPU", "pack").
  std::string error_prefix = "texture";
  std::string limits_by = "the texture";
};

// THE texture planner. Places `views` (sorted, distinct indices of a light field of
// `view_count` views of w x h; not empty) in slots 0, 1, ... in that order:
//  - one view per layer (tiles 1x1, gutter 0, the tile the view rounded up to the format's block
//    size) while views.size() <= max_layers and that tile fits max_layer_size;
//  - otherwise tiles of (view rounded up to the alignment) + 2 gutter in the most nearly square
//    grid per layer (smallest longer side, then fewest tiles) that needs no more than max_layers
//    layers of at most max_layer_size a side; layers = ceil(views / tiles per layer).
// Throws lf::Error beginning with error_prefix and naming all the sizes when no grid fits.
TextureLayout plan_texture_layout(int w, int h, int view_count, const std::vector<int>& views,
                                  const TexturePlanOptions& options);

}  // namespace lf
