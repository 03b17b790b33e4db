// Light field views in a GL_TEXTURE_2D_ARRAY (layout planning and upload) and the float render
// target. The texel addressing both sides rely on is stated in gpu_texture.hpp.
#include "gpu_texture.hpp"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <set>
#include <utility>

#include "gpu_context.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"
#include "memory_budget.hpp"
#include "parallel.hpp"

namespace lf::gpu {

namespace {

// 8-bit codes as 16-bit unsigned normalised integers: colour decoded from sRGB (LightField's
// table), alpha as it is (code * 257).
std::array<uint16_t, 256> srgb8_to_unorm16() {
  std::array<uint16_t, 256> t{};
  const float* linear = srgb8_to_linear_table();
  for (int c = 0; c < 256; ++c) t[size_t(c)] = uint16_t(std::lround(double(linear[c]) * 65535.0));
  return t;
}
std::array<uint16_t, 256> unorm8_to_16() {
  std::array<uint16_t, 256> t{};
  for (int c = 0; c < 256; ++c) t[size_t(c)] = uint16_t(c * 257);
  return t;
}

// Bilinear within a layer, no mipmaps, edges clamped: how every light field texture is sampled.
void set_view_sampling(GLuint id) {
  glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(id, GL_TEXTURE_BASE_LEVEL, 0);
  glTextureParameteri(id, GL_TEXTURE_MAX_LEVEL, 0);
  glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(id, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTextureParameteri(id, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
}

std::string size_text(long long w, long long h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

// Pixel transfers read and write tightly packed rows from client memory; anything the rest of
// the program set (a bound pixel buffer, a row length) would silently reinterpret them.
void reset_unpack_state() {
  glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
  glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
  glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
  glPixelStorei(GL_UNPACK_SKIP_IMAGES, 0);
}

void reset_pack_state() {
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  glPixelStorei(GL_PACK_IMAGE_HEIGHT, 0);
  glPixelStorei(GL_PACK_SKIP_ROWS, 0);
  glPixelStorei(GL_PACK_SKIP_PIXELS, 0);
  glPixelStorei(GL_PACK_SKIP_IMAGES, 0);
}

// One tile: the view's w x h texels (4 channels, top row first) surrounded by `g` texels on
// every side that repeat the nearest edge texel, corners included, so that bilinear taps that
// straddle the tile's border read the edge texel twice, as GL_CLAMP_TO_EDGE would.
template <typename T>
void build_tile(const T* view, int w, int h, int g, std::vector<T>* tile) {
  const size_t tw = size_t(w) + 2 * size_t(g);
  const size_t th = size_t(h) + 2 * size_t(g);
  tile->resize(tw * th * 4);
  for (size_t y = 0; y < th; ++y) {
    const int sy = std::clamp(int(y) - g, 0, h - 1);
    const T* src = view + size_t(sy) * size_t(w) * 4;
    T* dst = tile->data() + y * tw * 4;
    for (int x = 0; x < g; ++x) std::copy(src, src + 4, dst + size_t(x) * 4);
    std::copy(src, src + size_t(w) * 4, dst + size_t(g) * 4);
    const T* last = src + size_t(w - 1) * 4;
    for (size_t x = size_t(g) + size_t(w); x < tw; ++x) std::copy(last, last + 4, dst + x * 4);
  }
}

const char* framebuffer_status_name(GLenum status) {
  switch (status) {
    case GL_FRAMEBUFFER_COMPLETE:
      return "GL_FRAMEBUFFER_COMPLETE";
    case GL_FRAMEBUFFER_UNDEFINED:
      return "GL_FRAMEBUFFER_UNDEFINED";
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER:
      return "GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER";
    case GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER:
      return "GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER";
    case GL_FRAMEBUFFER_UNSUPPORTED:
      return "GL_FRAMEBUFFER_UNSUPPORTED";
    case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE:
      return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
    case GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS:
      return "GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS";
    default:
      return "an unknown framebuffer status";
  }
}

// The memory a new allocation may take, in bytes: what is free now where the driver says, else
// its total; 0 when unknown (then only the driver's GL_OUT_OF_MEMORY can refuse).
long long memory_limit(const DeviceInfo& device) {
  if (const long long now = query_free_bytes(); now > 0) return now;
  return device.free_bytes > 0 ? device.free_bytes : device.memory_bytes;
}

// A software rasterizer (llvmpipe) keeps textures in this process's memory: the texels it will
// hold (`texture_bytes`, what is written of it) and the host copy in flight beside them
// (`in_flight`) are checked against what the machine has before anything is allocated.
void check_host_texture(const DeviceInfo& device, const std::string& name, uint64_t texture_bytes,
                        uint64_t in_flight, const std::string& texture_what, bool packed) {
  if (!device.software) return;
  check_memory("light field '" + name + "'", texture_bytes + in_flight,
               texture_what + " in host memory (the GPU is a software rasterizer, " +
                   device.renderer + "), and " + gib_text(in_flight) + " on the way to it",
               std::string(packed ? "" : "pack it (lfedit pack; BC1 is an eighth of RGBA8), ") +
                   "render fewer views (a smaller aperture), or render on a hardware GPU");
}

}  // namespace

TextureLayout plan_layout(const std::string& name, int w, int h, int view_count,
                          const std::vector<int>& views, int max_layers, int max_texture_size,
                          int gutter) {
  TexturePlanOptions plan;
  plan.format = TextureFormat::Rgba8Srgb;
  plan.max_layers = max_layers;
  plan.max_layer_size = max_texture_size;
  plan.gutter = gutter;
  plan.tiled_view_align = 1;  // a tile is the view and its gutter, nothing more
  plan.error_prefix = "light field '" + name + "'";
  plan.limits_by = "the GPU";
  return plan_texture_layout(w, h, view_count, views, plan);
}

TextureLayout plan_layout_for(const std::string& name, const LightField& lf,
                              const std::vector<int>& views, const DeviceInfo& device,
                              int max_layers, int gutter) {
  const LightFieldInfo& info = lf.info();
  const int layers =
      max_layers > 0 ? std::min(max_layers, device.max_array_layers) : device.max_array_layers;
  TextureLayout layout = plan_layout(name, info.width, info.height, info.view_count(), views,
                                     layers, device.max_texture_size, gutter);
  layout.format =
      info.color_space == ColorSpace::Srgb ? TextureFormat::Rgba8Srgb : TextureFormat::Rgba32F;
  return layout;
}

// EXT_texture_sRGB's S3TC formats (glcorearb.h leaves them out). BC1 is the RGBA variant, as the
// KTX2 file says (VK_FORMAT_BC1_RGBA_SRGB_BLOCK): index 3 of a 3-colour block is transparent
// black, which the CPU decoder reads the same way.
constexpr GLenum kSrgbAlphaDxt1 = 0x8C4D;  // GL_COMPRESSED_SRGB_ALPHA_S3TC_DXT1_EXT
constexpr GLenum kSrgbAlphaDxt5 = 0x8C4F;  // GL_COMPRESSED_SRGB_ALPHA_S3TC_DXT5_EXT

ArrayTexture ArrayTexture::upload_packed(const std::string& name, const LightField& lf,
                                         const std::vector<int>& views, const DeviceInfo& device,
                                         bool quiet) {
  const LightFieldInfo& info = lf.info();
  LF_CHECK(info.texture.has_value(), "upload_packed of a light field that is not packed");
  const TextureLayout& p = info.texture->layout;
  if (p.layers > device.max_array_layers || p.layer_width > device.max_texture_size ||
      p.layer_height > device.max_texture_size)
    throw Error("light field '" + name + "': its packed texture has " + std::to_string(p.layers) +
                " layers of " + size_text(p.layer_width, p.layer_height) + " but the GPU allows " +
                std::to_string(device.max_array_layers) + " layers of at most " +
                size_text(device.max_texture_size, device.max_texture_size) +
                "; pack it again with --max-layers");
  LF_CHECK(p.view_width == info.width && p.view_height == info.height &&
               p.slot_of_view.size() == size_t(info.view_count()),
           "upload_packed: the manifest's layout is not the light field's");
  ArrayTexture texture;
  texture.layout_ = p;  // the pack's tiling, every view in its own slot
  const TextureLayout& L = texture.layout_;
  switch (p.format) {
    case TextureFormat::Bc1Srgb:
      texture.format_ = kSrgbAlphaDxt1;
      break;
    case TextureFormat::Bc3Srgb:
      texture.format_ = kSrgbAlphaDxt5;
      break;
    case TextureFormat::Rgba8Srgb:
      texture.format_ = GL_SRGB8_ALPHA8;
      break;
    case TextureFormat::Rgba32F:
    case TextureFormat::Rgba16:
      internal_error(__FILE__, __LINE__, "a packed RGBA32F or RGBA16 texture");
  }
  const long long bytes = p.bytes();
  {
    // Only the layers sent are ever written (and so resident on a software rasterizer).
    std::set<int> sent;
    for (int v : views) sent.insert(address_of_view(p, v).layer);
    check_host_texture(device, name, uint64_t(sent.size()) * uint64_t(p.layer_bytes()),
                       uint64_t(p.layer_bytes()),
                       "its " + std::to_string(sent.size()) + " " + format_name(p.format) +
                           " layers of " + size_text(p.layer_width, p.layer_height),
                       /*packed=*/true);
  }
  if (const long long limit = memory_limit(device); limit > 0 && bytes > limit)
    throw Error("light field '" + name + "': its packed texture needs " + describe_bytes(bytes) +
                " but the GPU has " + describe_bytes(limit));
  check_gl("the GL calls before uploading a packed light field");
  glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &texture.id_);
  glTextureStorage3D(texture.id_, 1, texture.format_, L.layer_width, L.layer_height, L.layers);
  if (const GLenum e = glGetError(); e == GL_OUT_OF_MEMORY)
    throw Error("light field '" + name + "': the GPU is out of memory for its texture (" +
                describe_bytes(bytes) + ")");
  else if (e != GL_NO_ERROR)
    throw Error("light field '" + name + "': the GPU refuses its " + format_name(p.format) +
                " texture (" + gl_error_name(e) + " from glTextureStorage3D)");
  set_view_sampling(texture.id_);
  reset_unpack_state();
  // Only the layers some wanted view is in are read from the file (with seeks) and sent.
  std::vector<bool> wanted(size_t(p.layers), false);
  for (int v : views) wanted[size_t(address_of_view(L, v).layer)] = true;
  std::vector<int> layers;
  for (int layer = 0; layer < p.layers; ++layer)
    if (wanted[size_t(layer)]) layers.push_back(layer);
  Progress progress("upload " + name + ": layers", layers.size(), quiet);
  lf.read_packed_layers(
      layers,
      [&](int layer, const std::vector<uint8_t>& data) {
        if (p.format == TextureFormat::Rgba8Srgb)
          glTextureSubImage3D(texture.id_, 0, 0, 0, layer, L.layer_width, L.layer_height, 1,
                              GL_RGBA, GL_UNSIGNED_BYTE, data.data());
        else
          glCompressedTextureSubImage3D(texture.id_, 0, 0, 0, layer, L.layer_width, L.layer_height,
                                        1, texture.format_, GLsizei(data.size()), data.data());
        texture.uploaded_ += (long long)data.size();
        progress.advance();
      },
      /*parallel=*/false);  // GL calls stay on the context's thread
  progress.finish();
  check_gl("uploading a packed light field");
  return texture;
}

ArrayTexture ArrayTexture::upload_table(const std::string& name, const RayTable& t,
                                        const DeviceInfo& device) {
  LF_CHECK(t.nodes.size() == t.node_count() * kRayTableFloatsPerNode,
           "ArrayTexture::upload_table: the table's nodes are not loaded");
  const long long width = 2LL * t.nsx, height = (long long)t.ny * t.nsy, layers = t.nx;
  const long long bytes = (long long)t.payload_bytes();
  const std::string sizes = std::to_string(layers) + " layers of " + size_text(width, height) +
                            ", 32-bit float, " + describe_bytes(bytes);
  if (layers > device.max_array_layers || width > device.max_texture_size ||
      height > device.max_texture_size) {
    throw Error("ray table " + name + ": its texture (" + sizes +
                ") exceeds what the GPU allows (" + std::to_string(device.max_array_layers) +
                " layers of at most " + std::to_string(device.max_texture_size) +
                " texels a side); build it with a lower --resolution");
  }
  if (const long long limit = memory_limit(device); limit > 0 && bytes > limit) {
    throw Error("ray table " + name + ": its texture (" + sizes + ") does not fit the GPU's " +
                describe_bytes(limit));
  }
  ArrayTexture texture;
  texture.format_ = GL_RGBA32F;
  texture.layout_.format = TextureFormat::Rgba32F;
  texture.layout_.layer_width = int(width);
  texture.layout_.layer_height = int(height);
  texture.layout_.layers = int(layers);
  check_gl("the GL calls before uploading a ray table");
  glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &texture.id_);
  glTextureStorage3D(texture.id_, 1, GL_RGBA32F, GLsizei(width), GLsizei(height), GLsizei(layers));
  if (const GLenum e = glGetError(); e == GL_OUT_OF_MEMORY) {
    throw Error("ray table " + name + ": the GPU is out of memory for its texture (" + sizes + ")");
  } else if (e != GL_NO_ERROR) {
    internal_error(__FILE__, __LINE__, gl_error_name(e) + " after glTextureStorage3D");
  }
  glTextureParameteri(texture.id_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(texture.id_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(texture.id_, GL_TEXTURE_BASE_LEVEL, 0);
  glTextureParameteri(texture.id_, GL_TEXTURE_MAX_LEVEL, 0);
  reset_unpack_state();
  glTextureSubImage3D(texture.id_, 0, 0, 0, 0, GLsizei(width), GLsizei(height), GLsizei(layers),
                      GL_RGBA, GL_FLOAT, t.nodes.data());
  check_gl("uploading a ray table");
  texture.uploaded_ = bytes;
  return texture;
}

ArrayTexture ArrayTexture::upload(const std::string& name, const LightField& lf,
                                  const TextureLayout& layout, const DeviceInfo& device) {
  return upload_views(name, lf, nullptr, layout, device, StreamOptions{});
}

ArrayTexture ArrayTexture::upload_streamed(const std::string& name, LightField& lf,
                                           const TextureLayout& layout, const DeviceInfo& device,
                                           const StreamOptions& options) {
  return upload_views(name, lf, &lf, layout, device, options);
}

UploadBatches plan_upload_batches(const LightField& lf, const TextureLayout& layout) {
  const LightFieldInfo& info = lf.info();
  const bool srgb8 = info.color_space == ColorSpace::Srgb;
  UploadBatches out;
  // A view in flight: its texels as stored (4 or 16 bytes a texel), its tile when the layout has
  // gutters, and while it is decoded the float image it is read into (16 bytes a texel).
  const uint64_t texels = uint64_t(info.width) * uint64_t(info.height);
  const uint64_t tile = uint64_t(layout.tile_width) * uint64_t(layout.tile_height);
  // On a software rasterizer an 8-bit view also goes through a 16-bit copy (upload_views).
  out.view_bytes = texels * (srgb8 ? 4 : 16) + texels * 16 +
                   (layout.gutter > 0 ? tile : 0) * (srgb8 ? 4 : 16) + (srgb8 ? tile * 8 : 0);
  std::vector<std::pair<int, int>> by_slot;  // (slot, view): layer order
  for (size_t v = 0; v < layout.slot_of_view.size(); ++v)
    if (layout.slot_of_view[v] >= 0) by_slot.emplace_back(layout.slot_of_view[v], int(v));
  std::sort(by_slot.begin(), by_slot.end());
  const int per_batch = items_in_flight(out.view_bytes, std::max(8, 4 * worker_count()));
  for (size_t k = 0; k < by_slot.size(); ++k) {
    if (k % size_t(per_batch) == 0) out.batches.emplace_back();
    out.batches.back().push_back(by_slot[k].second);
  }
  out.views = int(by_slot.size());
  return out;
}

ArrayTexture ArrayTexture::upload_views(const std::string& name, const LightField& lf,
                                        LightField* loader, const TextureLayout& layout,
                                        const DeviceInfo& device, const StreamOptions& options) {
  const LightFieldInfo& info = lf.info();
  LF_CHECK(layout.view_width == info.width && layout.view_height == info.height &&
               layout.slot_of_view.size() == size_t(info.view_count()),
           "ArrayTexture::upload: the layout was planned for another light field");
  LF_CHECK(layout.layers >= 1 && layout.layers <= device.max_array_layers &&
               layout.layer_width <= device.max_texture_size &&
               layout.layer_height <= device.max_texture_size,
           "ArrayTexture::upload: the layout exceeds the device's limits");
  LF_CHECK(layout.tile_width == layout.view_width + 2 * layout.gutter &&
               layout.tile_height == layout.view_height + 2 * layout.gutter &&
               layout.layer_width == layout.tiles_x * layout.tile_width &&
               layout.layer_height == layout.tiles_y * layout.tile_height,
           "ArrayTexture::upload: inconsistent layout sizes");

  const bool srgb8 = info.color_space == ColorSpace::Srgb;
  // A software rasterizer samples 16-bit linear texels some 2.5 times faster than it decodes
  // sRGB8 ones (llvmpipe, 81 taps at 512²): there the views go up decoded, 16 bits a channel,
  // at twice the memory. The decoded values are within 7.7e-6 of LightField's.
  // Not where the wider texture would take more than half the memory available (it lives in
  // host memory there): then sRGB8, slower to sample but half the size.
  const MemoryAvailable available = memory_available();
  const uint64_t wide_bytes =
      uint64_t(layout.layer_width) * uint64_t(layout.layer_height) * uint64_t(layout.layers) * 8;
  const bool wide = srgb8 && device.software && wide_bytes <= available.bytes / 2;
  ArrayTexture texture;
  texture.format_ = wide ? GL_RGBA16 : srgb8 ? GL_SRGB8_ALPHA8 : GL_RGBA32F;
  texture.layout_ = layout;
  texture.layout_.format = wide    ? TextureFormat::Rgba16
                           : srgb8 ? TextureFormat::Rgba8Srgb
                                   : TextureFormat::Rgba32F;
  const TextureLayout& L = texture.layout_;
  const GLenum type = wide ? GL_UNSIGNED_SHORT : srgb8 ? GL_UNSIGNED_BYTE : GL_FLOAT;

  std::vector<bool> slot_used(size_t(L.layers) * size_t(L.slots_per_layer()), false);
  for (size_t v = 0; v < L.slot_of_view.size(); ++v) {
    const int slot = L.slot_of_view[v];
    if (slot < 0) continue;
    LF_CHECK(size_t(slot) < slot_used.size() && !slot_used[size_t(slot)],
             "ArrayTexture::upload: a slot outside the layout or used twice");
    slot_used[size_t(slot)] = true;
    if (loader) continue;  // decoded batch by batch below
    LF_CHECK(lf.view_loaded(int(v)), "ArrayTexture::upload: view " + std::to_string(v) +
                                         " of light field '" + name + "' is not loaded");
    const ViewTexels& t = lf.view_texels(int(v));
    LF_CHECK(srgb8 ? !t.srgb8.empty() : !t.linear.empty(),
             "ArrayTexture::upload: a view's storage differs from its colour space");
  }
  const UploadBatches plan = plan_upload_batches(lf, layout);
  if (loader) {
    // One batch of views in host memory at a time; refused before the texture is made when
    // not even one view fits.
    check_memory(
        "light field '" + name + "'", plan.view_bytes,
        "one view of " + size_text(info.width, info.height) + " decoded for its upload to the GPU",
        "free some memory, or raise LFEDIT_MEMORY_LIMIT where it is set");
  }
  check_host_texture(device, name, uint64_t(L.bytes()), loader ? plan.view_bytes : 0,
                     "its texture of " + std::to_string(L.layers) + " layers of " +
                         size_text(L.layer_width, L.layer_height) +
                         (wide    ? ", 8-bit sRGB decoded to 16 bits, "
                          : srgb8 ? ", 8-bit sRGB, "
                                  : ", 32-bit float, ") +
                         gib_text(uint64_t(L.bytes())) + ",",
                     /*packed=*/false);

  if (const long long limit = memory_limit(device); limit > 0 && L.bytes() > limit) {
    throw Error("light field '" + name + "': its texture (" + std::to_string(L.layers) +
                " layers of " + size_text(L.layer_width, L.layer_height) +
                (wide    ? ", 8-bit sRGB decoded to 16 bits"
                 : srgb8 ? ", 8-bit sRGB"
                         : ", 32-bit float") +
                ") needs " + describe_bytes(L.bytes()) + " but the GPU has " +
                describe_bytes(limit) +
                (query_free_bytes() > 0 || device.free_bytes > 0 ? " free" : " in all"));
  }

  check_gl("the GL calls before uploading a light field");  // errors below are the upload's
  glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &texture.id_);
  glTextureStorage3D(texture.id_, 1, texture.format_, L.layer_width, L.layer_height, L.layers);
  if (const GLenum e = glGetError(); e == GL_OUT_OF_MEMORY) {
    throw Error("light field '" + name + "': the GPU is out of memory for its texture (" +
                describe_bytes(L.bytes()) + ")");
  } else if (e != GL_NO_ERROR) {
    internal_error(__FILE__, __LINE__, gl_error_name(e) + " after glTextureStorage3D");
  }
  set_view_sampling(texture.id_);

  reset_unpack_state();
  std::vector<uint8_t> tile8;
  std::vector<float> tile32;
  std::vector<uint16_t> tile16;
  const long long tile_bytes = (long long)L.tile_width * L.tile_height * block_bytes(L.format);
  ProgressStyle style;
  style.quiet = options.quiet || !loader;
  Progress progress("upload " + name + ": views", size_t(plan.views), style);
  for (const std::vector<int>& batch : plan.batches) {
    // Views not in memory are decoded for this batch (on all cores) and dropped after it, also
    // when the upload fails on the way.
    std::vector<int> decoded;
    struct Drop {
      LightField* loader;
      const std::vector<int>& views;
      ~Drop() {
        if (loader) loader->unload_views(views);
      }
    } drop{loader, decoded};
    if (loader) {
      for (int v : batch)
        if (!lf.view_loaded(v)) decoded.push_back(v);
      loader->load_views(decoded, options.channels);
      for (int v : batch) {
        const ViewTexels& t = lf.view_texels(v);
        LF_CHECK(srgb8 ? !t.srgb8.empty() : !t.linear.empty(),
                 "ArrayTexture::upload: a view's storage differs from its colour space");
      }
    }
    for (int v : batch)
      send_view(texture, lf, v, srgb8, type, tile_bytes, &tile8, &tile32, &tile16);
    // The driver has copied the texels once glTextureSubImage3D returns: they may go (Drop).
    progress.advance(batch.size());
  }
  progress.finish();
  // Unused tiles are never sampled; clearing them keeps the texture's content deterministic
  // (what a read-back or a texture dump shows).
  for (size_t slot = 0; slot < slot_used.size(); ++slot) {
    if (slot_used[slot]) continue;
    const TextureAddress a = address_of_slot(L, int(slot));
    glClearTexSubImage(texture.id_, 0, a.tile.x, a.tile.y, a.layer, a.tile.width, a.tile.height, 1,
                       GL_RGBA, type, nullptr);
  }
  check_gl("uploading a light field texture");
  return texture;
}

void ArrayTexture::send_view(ArrayTexture& texture, const LightField& lf, int v, bool srgb8,
                             unsigned type, long long tile_bytes, std::vector<uint8_t>* tile8,
                             std::vector<float>* tile32, std::vector<uint16_t>* tile16) {
  const TextureLayout& L = texture.layout_;
  const ViewTexels& t = lf.view_texels(v);
  const void* pixels = nullptr;
  if (L.gutter == 0) {
    pixels = srgb8 ? static_cast<const void*>(t.srgb8.data()) : t.linear.data();
  } else if (srgb8) {
    build_tile(t.srgb8.data(), L.view_width, L.view_height, L.gutter, tile8);
    pixels = tile8->data();
  } else {
    build_tile(t.linear.data(), L.view_width, L.view_height, L.gutter, tile32);
    pixels = tile32->data();
  }
  if (type == GL_UNSIGNED_SHORT) {  // RGBA16: 8-bit sRGB decoded (see upload_views)
    const auto* p8 = static_cast<const uint8_t*>(pixels);
    const size_t n = size_t(tile_bytes / block_bytes(L.format)) * 4;
    tile16->resize(n);
    static const std::array<uint16_t, 256> colour = srgb8_to_unorm16(), alpha = unorm8_to_16();
    for (size_t k = 0; k < n; ++k) (*tile16)[k] = (k & 3) == 3 ? alpha[p8[k]] : colour[p8[k]];
    pixels = tile16->data();
  }
  const TextureAddress a = address_of_slot(L, L.slot_of_view[size_t(v)]);
  glTextureSubImage3D(texture.id_, 0, a.tile.x, a.tile.y, a.layer, a.tile.width, a.tile.height, 1,
                      GL_RGBA, GLenum(type), pixels);
  texture.uploaded_ += tile_bytes;
}

ArrayTexture::~ArrayTexture() {
  if (id_) glDeleteTextures(1, &id_);
}

ArrayTexture::ArrayTexture(ArrayTexture&& other) noexcept
    : id_(std::exchange(other.id_, 0)),
      format_(other.format_),
      layout_(std::move(other.layout_)),
      uploaded_(other.uploaded_) {}

ArrayTexture& ArrayTexture::operator=(ArrayTexture&& other) noexcept {
  if (this != &other) {
    if (id_) glDeleteTextures(1, &id_);
    id_ = std::exchange(other.id_, 0);
    format_ = other.format_;
    layout_ = std::move(other.layout_);
    uploaded_ = other.uploaded_;
  }
  return *this;
}

RenderTarget::RenderTarget(int w, int h) : width_(w), height_(h) {
  if (w <= 0 || h <= 0) {
    throw Error("render size " + size_text(w, h) + ": width and height must be positive");
  }
  const int max_texture = gl_int(GL_MAX_TEXTURE_SIZE);
  const int max_renderbuffer = gl_int(GL_MAX_RENDERBUFFER_SIZE);
  const int max_fb_w = gl_int(GL_MAX_FRAMEBUFFER_WIDTH);
  const int max_fb_h = gl_int(GL_MAX_FRAMEBUFFER_HEIGHT);
  GLint viewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
  const int limit_w = std::min({max_texture, max_renderbuffer, max_fb_w, int(viewport[0])});
  const int limit_h = std::min({max_texture, max_renderbuffer, max_fb_h, int(viewport[1])});
  if (w > limit_w || h > limit_h) {
    throw Error("render size " + size_text(w, h) + " exceeds what the GPU draws at once (" +
                size_text(limit_w, limit_h) + "): GL_MAX_TEXTURE_SIZE " +
                std::to_string(max_texture) + ", GL_MAX_RENDERBUFFER_SIZE " +
                std::to_string(max_renderbuffer) + ", GL_MAX_FRAMEBUFFER_WIDTH/HEIGHT " +
                size_text(max_fb_w, max_fb_h) + ", GL_MAX_VIEWPORT_DIMS " +
                size_text(viewport[0], viewport[1]));
  }
  const long long bytes = (long long)w * h * 16;
  if (const long long free = query_free_bytes(); free > 0 && bytes > free) {
    throw Error("render size " + size_text(w, h) + " needs " + describe_bytes(bytes) +
                " of GPU memory for its float framebuffer but " + describe_bytes(free) +
                " is free");
  }

  check_gl("the GL calls before making a render target");
  glCreateTextures(GL_TEXTURE_2D, 1, &texture_);
  glTextureStorage2D(texture_, 1, GL_RGBA32F, w, h);
  if (const GLenum e = glGetError(); e == GL_OUT_OF_MEMORY) {
    glDeleteTextures(1, &texture_);
    throw Error("render size " + size_text(w, h) + ": the GPU is out of memory for its " +
                describe_bytes(bytes) + " float framebuffer");
  } else if (e != GL_NO_ERROR) {
    glDeleteTextures(1, &texture_);
    internal_error(__FILE__, __LINE__, gl_error_name(e) + " after glTextureStorage2D");
  }
  // A later pass reads this texture texel by texel (texelFetch or exact centres).
  glTextureParameteri(texture_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(texture_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(texture_, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(texture_, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glCreateFramebuffers(1, &framebuffer_);
  glNamedFramebufferTexture(framebuffer_, GL_COLOR_ATTACHMENT0, texture_, 0);
  glNamedFramebufferDrawBuffer(framebuffer_, GL_COLOR_ATTACHMENT0);
  glNamedFramebufferReadBuffer(framebuffer_, GL_COLOR_ATTACHMENT0);
  const GLenum status = glCheckNamedFramebufferStatus(framebuffer_, GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    glDeleteFramebuffers(1, &framebuffer_);
    glDeleteTextures(1, &texture_);
    internal_error(
        __FILE__, __LINE__,
        std::string("a GL_RGBA32F framebuffer is incomplete: ") + framebuffer_status_name(status));
  }
  check_gl("making a render target");
}

RenderTarget::~RenderTarget() {
  if (framebuffer_) glDeleteFramebuffers(1, &framebuffer_);
  if (texture_) glDeleteTextures(1, &texture_);
}

RenderTarget::RenderTarget(RenderTarget&& other) noexcept
    : width_(other.width_),
      height_(other.height_),
      framebuffer_(std::exchange(other.framebuffer_, 0)),
      texture_(std::exchange(other.texture_, 0)) {}

RenderTarget& RenderTarget::operator=(RenderTarget&& other) noexcept {
  if (this != &other) {
    if (framebuffer_) glDeleteFramebuffers(1, &framebuffer_);
    if (texture_) glDeleteTextures(1, &texture_);
    width_ = other.width_;
    height_ = other.height_;
    framebuffer_ = std::exchange(other.framebuffer_, 0);
    texture_ = std::exchange(other.texture_, 0);
  }
  return *this;
}

void RenderTarget::bind() {
  LF_CHECK(framebuffer_ != 0, "RenderTarget::bind on a moved-from target");
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glViewport(0, 0, width_, height_);
}

void RenderTarget::clear() {
  LF_CHECK(framebuffer_ != 0, "RenderTarget::clear on a moved-from target");
  const GLfloat transparent[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  glClearNamedFramebufferfv(framebuffer_, GL_COLOR, 0, transparent);
}

Image RenderTarget::read() {
  LF_CHECK(framebuffer_ != 0, "RenderTarget::read on a moved-from target");
  static_assert(sizeof(Rgba) == 4 * sizeof(float), "Image pixels are 4 packed floats");
  Image image(width_, height_);
  reset_pack_state();
  GLint previous = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &previous);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  glReadnPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT,
                GLsizei(image.pixels.size() * sizeof(Rgba)), image.pixels.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(previous));
  check_gl("reading back a render target");
  // GL's row 0 is the bottom of the image; lf::Image's is the top.
  for (int y = 0; y < height_ / 2; ++y) {
    auto top = image.pixels.begin() + ptrdiff_t(y) * width_;
    auto bottom = image.pixels.begin() + ptrdiff_t(height_ - 1 - y) * width_;
    std::swap_ranges(top, top + width_, bottom);
  }
  return image;
}

}  // namespace lf::gpu
