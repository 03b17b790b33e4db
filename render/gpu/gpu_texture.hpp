// Light fields on the GPU: the layout of a light field's views in a GL_TEXTURE_2D_ARRAY, the
// texture itself, and the float framebuffer a composition renders into.
//
// Where a view's texels lie is the one texture layout of lf/texture_layout.hpp
// (lf::TextureLayout, planned by lf::plan_texture_layout, addressed by lf::address_of_slot).
// Rows are uploaded top row first, so texture row 0 (t near 0) is the view's top row: a view's
// ST coordinate b (up) maps to t increasing DOWN the view. With the view's texels at rectangle
// (x0, y0, w, h) of their layer (TextureAddress::view), a light field's ST point (a, b)
// (LightField's convention: pixel centre at a = (x + 0.5) / w, b = 1 - (y + 0.5) / h) samples at
//   s = (x0 + a * w) / layer_width,   t = (y0 + (1 - b) * h) / layer_height.
// Hardware bilinear filtering within the view's rectangle then matches
// LightField::sample_view's clamp to the edge texels: the gutter repeats them (gutter >= 1
// suffices for bilinear; the default 2 leaves room for a half-texel of slack either side), and a
// one-view-per-layer layout (gutter 0) gets the same from GL_CLAMP_TO_EDGE.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "lf/raytable.hpp"
#include "lf/texture_layout.hpp"

namespace lf::gpu {

struct DeviceInfo;

// How ArrayTexture::upload_streamed goes through a light field's views: in slot order (layer by
// layer), `batches` of at most as many views as lf::items_in_flight allows for `view_bytes` each
// (a view's texels as stored, the float image it is decoded through, its tile with gutters).
struct UploadBatches {
  uint64_t view_bytes = 0;
  int views = 0;  // in all batches
  std::vector<std::vector<int>> batches;
};
UploadBatches plan_upload_batches(const LightField& lf, const TextureLayout& layout);

// The layout for uploading `views` (sorted, distinct indices of a light field with
// `view_count` views of w x h): lf::plan_texture_layout with the GPU's choices, in RGBA8 (the
// format plan_layout_for and ArrayTexture::upload set from the light field's storage). One view
// per layer (tiles 1x1, gutter 0) while views.size() <= max_layers and a view fits
// max_texture_size; otherwise tiles of (w + 2 gutter) x (h + 2 gutter), no alignment, in the most
// nearly square grid per layer. Throws lf::Error naming `name` and all the sizes when that is
// impossible. `views` must not be empty (LF_CHECK): a light field whose views are all pruned away
// needs no texture.
TextureLayout plan_layout(const std::string& name, int w, int h, int view_count,
                          const std::vector<int>& views, int max_layers, int max_texture_size,
                          int gutter = 2);
// plan_layout for light field `lf` under the device's limits (a configured layer limit, e.g.
// the paper's 512, may lower them; 0 keeps the device's), in the format of the light field's
// storage: Rgba8Srgb for 8-bit sRGB, Rgba32F for float.
TextureLayout plan_layout_for(const std::string& name, const LightField& lf,
                              const std::vector<int>& views, const DeviceInfo& device,
                              int max_layers = 0, int gutter = 2);

// A GL_TEXTURE_2D_ARRAY holding a light field's uploaded views, laid out as a TextureLayout
// says. Filtering GL_LINEAR (min and mag), no mipmaps, GL_CLAMP_TO_EDGE. Deleted with the
// object; movable, not copyable. Needs a current Context.
class ArrayTexture {
 public:
  // Uploads the views that `layout` places (they must be loaded: LF_CHECK) from `lf`.
  // Formats: 8-bit storage (sRGB colour space) as GL_SRGB8_ALPHA8 — its texels are
  // sRGB-encoded premultiplied colour, ViewTexels::srgb8, so the hardware decodes colour to
  // linear on sampling and leaves alpha linear, exactly as LightField does; float storage as
  // GL_RGBA32F, ViewTexels::linear as it is (RGBA16F would halve the memory but round the
  // values the CPU reference evaluator reads exactly). Rows top row first (see the header
  // comment); each tile's gutter repeats its edge texels; unused tiles of the last layer are
  // cleared to transparent black. Before allocating, the texture's bytes are compared with the
  // device's free (else total) memory where the driver reports it: lf::Error naming the light
  // field and both sizes when it does not fit, and also when the driver runs out of memory.
  static ArrayTexture upload(const std::string& name, const LightField& lf,
                             const TextureLayout& layout, const DeviceInfo& device);
  struct StreamOptions {
    Channels channels = Channels::Rgba;  // what load_views decodes (Rgb: opaque, alpha 1)
    bool quiet = true;                   // no progress line ("upload NAME: views 120/1024, ...")
  };
  // The same texture (same texels, bytes_uploaded()) from a light field on disk whose views need
  // not be loaded: the views the layout places go up batch by batch in layer order
  // (plan_upload_batches: a budget of memory, not the view count, sets the batch); a view not
  // loaded is decoded for its batch (LightField::load_views, all cores) and unloaded once sent;
  // views already loaded are sent as they are and stay. Host memory holds one batch, never the
  // light field. lf::Error with the numbers (lf::check_memory) before anything is allocated
  // when not even one view fits the memory available.
  static ArrayTexture upload_streamed(const std::string& name, LightField& lf,
                                      const TextureLayout& layout, const DeviceInfo& device,
                                      const StreamOptions& options);
  // A packed light field (LightField::packed()): the layers of NAME.lf/texture.ktx2 go up as
  // they are (BC1 as GL_COMPRESSED_SRGB_ALPHA_S3TC_DXT1_EXT, BC3 as
  // GL_COMPRESSED_SRGB_ALPHA_S3TC_DXT5_EXT, RGBA8 as GL_SRGB8_ALPHA8), in the pack's layout; only
  // layers that hold one of `views` are sent. layout() then describes the pack's tiling (every view
  // in its own slot).
  // Layers are read and sent one at a time (host memory holds one layer); progress on stderr
  // unless `quiet`.
  static ArrayTexture upload_packed(const std::string& name, const LightField& lf,
                                    const std::vector<int>& views, const DeviceInfo& device,
                                    bool quiet = true);

  // A ray table (lf/raytable.hpp) as GL_RGBA32F texels read with texelFetch: nx layers, each
  // 2 nsx wide (point and hit flag, then direction) and ny * nsy high, the nodes' floats as they
  // are. lf::Error naming the table's file and the sizes when it exceeds the device's layers,
  // texture size or memory.
  static ArrayTexture upload_table(const std::string& name, const RayTable& table,
                                   const DeviceInfo& device);

  ArrayTexture() = default;
  ~ArrayTexture();
  ArrayTexture(ArrayTexture&& other) noexcept;
  ArrayTexture& operator=(ArrayTexture&& other) noexcept;
  ArrayTexture(const ArrayTexture&) = delete;
  ArrayTexture& operator=(const ArrayTexture&) = delete;

  unsigned id() const { return id_; }                      // the GL texture name
  unsigned internal_format() const { return format_; }     // GL_SRGB8_ALPHA8 or GL_RGBA32F
  const TextureLayout& layout() const { return layout_; }  // format as allocated
  long long bytes() const { return layout_.bytes(); }      // texture memory allocated
  long long bytes_uploaded() const { return uploaded_; }   // texels sent, gutters included

 private:
  static ArrayTexture upload_views(const std::string& name, const LightField& lf,
                                   LightField* loader, const TextureLayout& layout,
                                   const DeviceInfo& device, const StreamOptions& options);
  static void send_view(ArrayTexture& texture, const LightField& lf, int v, bool srgb8,
                        unsigned type, long long tile_bytes, std::vector<uint8_t>* tile8,
                        std::vector<float>* tile32, std::vector<uint16_t>* tile16);
  unsigned id_ = 0;
  unsigned format_ = 0;
  TextureLayout layout_;
  long long uploaded_ = 0;
};

// A float RGBA framebuffer of w x h: a GL_RGBA32F texture as its colour attachment, so a later
// pass can sample what an earlier one drew. Movable, not copyable. Needs a current Context.
class RenderTarget {
 public:
  // lf::Error naming the limits when w or h is not positive or exceeds GL_MAX_TEXTURE_SIZE,
  // GL_MAX_RENDERBUFFER_SIZE, GL_MAX_FRAMEBUFFER_WIDTH/HEIGHT or GL_MAX_VIEWPORT_DIMS.
  RenderTarget(int w, int h);
  ~RenderTarget();
  RenderTarget(RenderTarget&& other) noexcept;
  RenderTarget& operator=(RenderTarget&& other) noexcept;
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  void bind();   // glBindFramebuffer(GL_FRAMEBUFFER) and glViewport(0, 0, w, h)
  void clear();  // the colour attachment to (0, 0, 0, 0)
  // The pixels as rendered (premultiplied linear RGBA), top row first: GL's row 0 is the bottom
  // (gl_FragCoord.y = 0.5), so the image's row 0 is GL's row h - 1.
  Image read();

  int width() const { return width_; }
  int height() const { return height_; }
  unsigned framebuffer() const { return framebuffer_; }
  unsigned texture() const { return texture_; }  // the GL_RGBA32F colour attachment

 private:
  int width_ = 0, height_ = 0;
  unsigned framebuffer_ = 0;
  unsigned texture_ = 0;
};

}  // namespace lf::gpu
