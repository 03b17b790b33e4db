// The light field model: two-plane geometry, premultiplied RGBA views, quadrilinear sampling,
// and the NAME.lf/ directory format (lightfield.json + views/).
//
// Geometry lives in the light field's own frame. UV is the camera plane, ST the focal plane,
// each a Rect. View (row, col) sits at uv[i] = (a, b) on the UV rectangle; the views form a
// rectilinear grid: every view of a column shares a, every view of a row shares b, a strictly
// increases with col and b strictly decreases with row (row 0 is the top row, as in images).
// Pixel (x, y) of a view (y down) has its centre at ST coordinates
// a = (x + 0.5) / width, b = 1 - (y + 0.5) / height.
//
// Sampling L(r): intersect r with the UV and ST planes; a ray parallel to either plane, or
// meeting either rectangle outside [0,1]^2, returns transparent black. Inside the UV rectangle
// the four nearest views (clamped to the outermost row/column of cameras) are blended
// bilinearly; inside each view the four nearest texels (clamped to the edge texels within the
// half-texel border) bilinearly: quadrilinear in all. Result: linear premultiplied RGBA.
// Interpolation weights within 1e-6 of 0 or 1 are snapped, so that a ray through a camera
// position reads that one view only and a pixel centre reads that one texel exactly.
//
// Texels are stored premultiplied; a texel whose (stored) alpha is 0 holds no colour: colour
// found there (an "additive" premultiplied pixel, or the 8-bit rounding of a tiny alpha) is set
// to 0 when views are loaded, so that clear stays clear under every operator.
//
// NAME.lf/lightfield.json (format version 1). All fields are required unless marked optional;
// unknown fields are ignored (later tools add their own, e.g. a packed texture's layout).
//   {
//     "format": "lfedit-lightfield",
//     "version": 1,
//     "grid": {"rows": 9, "cols": 9},
//     "view_size": {"width": 512, "height": 512},          // texels of every view
//     "uv": {"origin": [x, y, z], "right": [x, y, z], "up": [x, y, z]},  // metres
//     "st": {"origin": [x, y, z], "right": [x, y, z], "up": [x, y, z]},
//     "color_space": "srgb" | "linear",                    // of the view files
//     "alpha": "opaque" | "straight" | "premultiplied",    // of the view files
//     "views": [                                           // rows*cols entries, row-major
//       {"row": 0, "col": 0, "uv": [a, b], "file": "views/r000_c000.png"}, ...
//     ],
//     "provenance": {                                      // optional, as are its fields
//       "source": "hci:/data/cotton", "tool": "lfedit ingest hci",
//       "calibration_rms_px": 0.41,                        // optional
//       "matting": {...}                                   // optional, any JSON object
//     },
//     "texture": {                                         // optional: set by `lfedit pack`
//       "file": "texture.ktx2",                            // relative, inside the folder
//       "format": "bc1" | "bc3" | "rgba8",                 // all sRGB, premultiplied alpha
//       "encoder": "squish-cluster",                       // "none" for rgba8
//       "layers": 81, "tiles_x": 1, "tiles_y": 1,          // array layers, tiles per layer
//       "tile_width": 512, "tile_height": 512,             // texels of one tile, gutters included
//       "gutter": 0,                                       // replicated edge texels, per side
//       "layer_width": 512, "layer_height": 512            // tiles_x * tile_width, ...
//     }
//   }
// Texture layout: view i (row-major) is slot i, addressed as lf/texture_layout.hpp says
// (address_of_slot). One view per layer has tiles 1x1, gutter 0 and tiles of the view's size
// (rounded up to 4 texels for BC); tiled layers (more views than the layer limit) have a gutter
// and tile sizes that are multiples of 4, so no BC block spans two views.
// View files are relative paths inside the folder (no "..", not absolute). write_lightfield
// names them views/rRRR_cCCC.png (sRGB) or views/rRRR_cCCC.exr (linear).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lf/geometry.hpp"
#include "lf/image.hpp"
#include "lf/texture_layout.hpp"

namespace lf {

inline constexpr int kLightFieldFormatVersion = 1;

struct ViewInfo {
  int row = 0;
  int col = 0;
  double a = 0.0;  // position on the UV rectangle
  double b = 0.0;
  std::string file;  // relative to the NAME.lf folder, e.g. "views/r000_c000.png"
};

// Where the data came from and how it was processed; free-form fields are kept as JSON text.
struct Provenance {
  std::string source;                        // e.g. "hci:/path/to/cotton" or "synthetic:spheres"
  std::string tool;                          // the lfedit command that made it
  std::optional<double> calibration_rms_px;  // set by ingest rig
  std::string matting_json;                  // method and parameters, JSON object text or empty
  // How the cameras' x and y were read, e.g. "x right, y up (from the names: x right, y down,
  // 0.001 m per unit)"; empty when the reader does not say.
  std::string axes;
};

// A packed texture (NAME.lf/texture.ktx2): the "texture" object of the manifest (schema in the
// header comment). read_manifest fills the layout's view size from view_size and gives every view
// its slot (slot = view index); its format is one `lfedit pack` writes (lf::packable).
struct PackedTexture {
  std::string file = "texture.ktx2";  // relative to the NAME.lf folder
  std::string encoder;                // "squish-range", ..., "stb-hq"; "none" for rgba8
  TextureLayout layout;               // format, tiles, gutter, layers: where the views lie
  bool operator==(const PackedTexture&) const = default;
};

struct LightFieldInfo {
  int version = kLightFieldFormatVersion;
  int rows = 0;
  int cols = 0;
  int width = 0;  // view resolution in texels
  int height = 0;
  Rect uv;
  Rect st;
  ColorSpace color_space = ColorSpace::Srgb;  // of the view files
  AlphaMode alpha = AlphaMode::Opaque;        // of the view files
  std::vector<ViewInfo> views;                // rows*cols entries, row-major
  Provenance provenance;
  std::optional<PackedTexture> texture;  // set once packed (lfedit pack)

  int view_count() const { return rows * cols; }
  int view_index(int row, int col) const { return row * cols + col; }
  // World-space (light field frame) position of view i on the UV plane.
  Vec3 camera_position(int i) const { return uv.at(views[i].a, views[i].b); }
  // Throws lf::Error naming `where` and the first inconsistent field.
  void validate(const std::string& where) const;
};

// Texels of one view, premultiplied. 8-bit storage holds sRGB-encoded premultiplied linear
// colour (what an sRGB texture holds), float storage linear premultiplied colour.
struct ViewTexels {
  std::vector<uint8_t> srgb8;  // width*height*4, or empty
  std::vector<float> linear;   // width*height*4, or empty
  // False when the view was loaded with Channels::Rgb and its alpha was not read (it reads as
  // 1); a later load with Channels::Rgba decodes the view again.
  bool has_alpha = true;
  bool loaded() const { return !srgb8.empty() || !linear.empty(); }
};

// Which channels a renderer reads; an opaque light field never reads alpha. With Rgb the alpha
// channel of the view files is not decoded where the colour does not need it (opaque and
// premultiplied files); straight-alpha files still read it, to premultiply.
// (The enumerator Rgba is scoped, Channels::Rgba, and never meets the type lf::Rgba; GCC's
// -Wshadow warns about it all the same.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
enum class Channels { Rgb, Rgba };
#pragma GCC diagnostic pop

// What a light field has read from disk since it was opened (load_views, read_packed_layers).
struct DiskReads {
  // View files decoded, and their sizes (a decoder reads each file whole).
  int view_files = 0;
  long long view_file_bytes = 0;
  // The packed texture: the times it was opened, the bytes read from it (each opening reads the
  // part before the level data: header, index, level index, DFD, key/value data; then the layers
  // asked for, each read on its own), and the layers read.
  int texture_opens = 0;
  long long texture_header_bytes = 0;
  int texture_layers = 0;
  long long texture_bytes = 0;  // header and layers
  long long total() const { return view_file_bytes + texture_bytes; }
};

class LightField {
 public:
  // Reads and validates NAME.lf/lightfield.json. Views are not decoded until load_views().
  // A texture.ktx2 that a killed `lfedit pack` put in place without its manifest (the texture
  // carries the manifest it was packed with, and that describes these very views) is taken
  // with its own description: info().texture is then the texture's, not lightfield.json's.
  static std::shared_ptr<LightField> open(const std::filesystem::path& dir);
  // The same, but the views always come from the view files, as if the light field were not
  // packed (info().texture is empty): what `lfedit pack` compresses, since packing a decoded
  // texture again would compound the compression error with every pack.
  static std::shared_ptr<LightField> open_view_files(const std::filesystem::path& dir);
  // An in-memory light field (synthetic captures, tests). Views are all loaded.
  static std::shared_ptr<LightField> from_views(LightFieldInfo info, std::vector<Image> views);

  const LightFieldInfo& info() const { return info_; }
  const std::filesystem::path& dir() const { return dir_; }

  // Decodes the given views from disk (all cores). Views already loaded are skipped.
  // Errors (missing, truncated, wrong size, NaN/Inf pixel) name the view file.
  void load_views(const std::vector<int>& which, Channels channels);
  void load_all_views(Channels channels);
  // Frees the texels of the given views (they read as not loaded until loaded again): how
  // `lfedit pack` streams a light field through the encoder without holding every view.
  void unload_views(const std::vector<int>& which);
  bool view_loaded(int i) const { return texels_[i].loaded(); }
  int views_loaded() const;
  size_t bytes_loaded() const;

  // Quadrilinear sample of a ray given in the light field's frame (see the header comment).
  // Every view it touches must be loaded (LF_CHECK).
  Rgba sample(const Ray& ray) const;
  // Bilinear sample of one view at ST coordinates (a, b); transparent outside [0,1]^2.
  Rgba sample_view(int view, double a, double b) const;
  // One texel, linear premultiplied.
  Rgba texel(int view, int x, int y) const;

  // The views whose texels a ray meeting the UV rectangle at (a, b) can touch: up to four.
  // Used by pruning; empty when (a, b) is outside the rectangle.
  std::vector<int> views_at_uv(double a, double b) const;
  // The same views with the weights sample() gives them (summing to 1); returns how many (0 to
  // 4). The GPU backend precomputes these for eyes on the UV plane.
  int uv_taps(double a, double b, int views[4], float weights[4]) const;

  // Decoded view as an Image (for writing, tests and packing).
  Image view_image(int view) const;
  // True when the light field is packed (lightfield.json has a "texture" and the file is there):
  // load_views() then decodes views from the texture (BC1/BC3/RGBA8) rather than the view files,
  // so every backend reads the texels a GPU samples.
  bool packed() const;
  // The stored texels of a view (for uploading to a GPU texture as they are).
  const ViewTexels& view_texels(int view) const { return texels_[size_t(view)]; }
  // A packed light field's texture layers, and nothing else of the file but its header: opens
  // the texture (lf::Ktx2File), checks it against the manifest's "texture" object (lf::Error
  // naming the file and both), reads each of `layers` (distinct, in range) with a seek and calls
  // `use(layer, bytes)` with its bytes as stored, from worker threads when `parallel`. The bytes
  // read are added to disk_reads(). The GPU upload and load_views() both read through it.
  void read_packed_layers(
      const std::vector<int>& layers,
      const std::function<void(int layer, const std::vector<uint8_t>& bytes)>& use,
      bool parallel) const;
  // What this light field has read from disk so far.
  DiskReads disk_reads() const;

 private:
  LightFieldInfo info_;
  std::filesystem::path dir_;
  std::vector<ViewTexels> texels_;
  std::vector<double> col_a_;  // a of each column, increasing
  std::vector<double> row_b_;  // b of each row, decreasing
  PlaneIntersector uv_hit_;    // sample()'s intersections with info_.uv and info_.st
  PlaneIntersector st_hit_;
  mutable std::mutex reads_mutex_;  // guards reads_
  mutable DiskReads reads_;
  void init_grid();
  void load_packed_views(const std::vector<int>& views);
};

// Reads and validates a manifest; every error names the file and the JSON field.
LightFieldInfo read_manifest(const std::filesystem::path& manifest_file);
// The same on a manifest's text; `name_for_errors` stands for the file in messages.
LightFieldInfo parse_manifest(const std::string& text, const std::string& name_for_errors);
std::string manifest_to_json(const LightFieldInfo& info);

// "view 7 (row 2, col 1)": how errors name a view of a light field.
std::string view_label(const LightFieldInfo& info, size_t view);

// Writes NAME.lf/ (lightfield.json and one view file per view: PNG for sRGB, EXR for linear)
// atomically: the whole folder is built beside the target and renamed into place, so an
// existing NAME.lf is replaced only once the new one is complete (the two swap names in one
// step where the filesystem can, renameat2 RENAME_EXCHANGE). The info's view file names
// are filled in. `views` are premultiplied linear images of info.width x info.height.
void write_lightfield(const std::filesystem::path& dir, LightFieldInfo info,
                      const std::vector<Image>& views, bool quiet = true);
// The same, with each view produced on demand by `make_view(i)` (called once per view, from
// worker threads), so that a large capture never sits in memory whole. The info's alpha mode is
// set to the files' convention: opaque stays opaque, otherwise straight for sRGB (PNG) and
// premultiplied for linear (EXR). An existing `dir` is replaced only when it is a light field
// folder (it holds lightfield.json) or empty; anything else is refused with lf::Error.
void write_lightfield(const std::filesystem::path& dir, LightFieldInfo info,
                      const std::function<Image(int)>& make_view, bool quiet = true);

// The file name write_lightfield gives view (row, col): "views/r000_c000.png" or ".exr".
std::string view_file_name(int row, int col, ColorSpace color_space);

// `lfedit info`: a human-readable summary (geometry, grid, resolution, colour space, alpha,
// size on disk and in memory).
std::string describe_lightfield(const LightField& lf);

}  // namespace lf
