// The packed light field texture on disk: KTX 2.0 (Khronos) files holding one 2D array texture
// (NAME.lf/texture.ktx2), and a CPU decoder for its S3TC blocks.
//
// A file holds exactly one mip level of a 2D array: pixelDepth 0, layerCount = layers (written
// even for one layer, so the GPU always sees GL_TEXTURE_2D_ARRAY), faceCount 1, levelCount 1,
// no supercompression. Formats (vkFormat numbers from the Vulkan registry):
//   Bc1Srgb   VK_FORMAT_BC1_RGBA_SRGB_BLOCK (134): BC1 with 1-bit alpha. lfedit uses BC1 for
//             opaque light fields, whose encoder never emits the transparent index; choosing
//             the RGBA variant keeps the file, the CPU decoder below and the GPU upload
//             (GL_COMPRESSED_SRGB_ALPHA_S3TC_DXT1_EXT) in agreement on what index 3 of a
//             3-colour block means (transparent black, which is also premultiplied-correct).
//   Bc3Srgb   VK_FORMAT_BC3_SRGB_BLOCK (138).
//   Rgba8Srgb VK_FORMAT_R8G8B8A8_SRGB (43).
// Colour is sRGB-encoded; alpha is linear (the DFD says so with the LINEAR qualifier).
//
// The reader trusts nothing: every header field, offset and length is checked against the file
// and against the format before a byte of texel data is touched. Its errors are lf::Error
// "FILE: KTX2 FIELD: what is wrong (expected X, found Y)".
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lf/texture_layout.hpp"

namespace lf {

// The VkFormat number a KTX2 file stores for `f` (see the table above); the packable formats
// only (TextureFormat and its facts are in lf/texture_layout.hpp).
int vk_format(TextureFormat f);

struct Ktx2Texture {
  TextureFormat format = TextureFormat::Rgba8Srgb;
  // Texels of one layer; multiples of 4 for the BC formats.
  int width = 0, height = 0;
  // Array layers (views, or tiles of views, one per layer).
  int layers = 1;
  // Whether colour is premultiplied by alpha (the DFD's KHR_DF_FLAG_ALPHA_PREMULTIPLIED).
  bool alpha_premultiplied = false;
  // Level 0: all layers one after the other, each layer row-major blocks (BC) or texels (RGBA8),
  // top row first.
  std::vector<uint8_t> data;
  // Key/value metadata, e.g. {"lfedit.lightfield", "<manifest JSON>"}. The writer adds
  // KTXwriter when it is absent and writes the entries sorted by key; the reader returns every
  // entry of the file (KTXwriter included), sorted, with the value's terminating NUL removed.
  std::vector<std::pair<std::string, std::string>> key_values;

  // Bytes of one layer, implied by format and size.
  size_t layer_bytes() const;
};

// Writes `tex` as a KTX 2.0 file, atomically. A texture whose fields disagree (size not
// block-aligned, data not layers * layer_bytes(), empty or duplicate keys) is a bug of the
// caller and fails LF_CHECK.
void write_ktx2(const std::filesystem::path& file, const Ktx2Texture& tex);
// The bytes write_ktx2 writes.
std::string encode_ktx2(const Ktx2Texture& tex);

// A KTX 2.0 file written layer by layer, so that a texture never sits in memory whole: the
// constructor checks `tex` as write_ktx2 does (its `data` must be empty: the layers come later)
// and writes everything before the level data to a temporary file beside `file`; write_layers()
// appends layers in order; finish() checks that all tex.layers were written and renames the
// file into place. The bytes are exactly write_ktx2's for the same texture with all its data.
// Destroyed before finish() (an error on the way), the temporary file is removed and `file` is
// as it was. lf::Error "FILE: cannot write: why" for the file system's errors.
class Ktx2Writer {
 public:
  Ktx2Writer(const std::filesystem::path& file, const Ktx2Texture& tex);
  // The same with the temporary file at `temp` (on file's filesystem) rather than beside
  // `file`: `lfedit pack` keeps it out of the light field folder.
  Ktx2Writer(const std::filesystem::path& file, const Ktx2Texture& tex,
             const std::filesystem::path& temp);
  ~Ktx2Writer();
  Ktx2Writer(const Ktx2Writer&) = delete;
  Ktx2Writer& operator=(const Ktx2Writer&) = delete;
  // `count` layers (count * layer_bytes() bytes at `data`), following those written so far.
  void write_layers(const uint8_t* data, int count);
  void finish();
  int layers_written() const { return layers_written_; }
  uint64_t bytes_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int layers_written_ = 0;
};

// A KTX 2.0 file opened for reading layers one at a time, with seeks: opening reads and checks
// everything before the level data (header, index, level index, DFD, key/value data: bytes
// 0 .. level 0's byteOffset) and checks the file's length against the level index, so a file
// cut short anywhere is an error here, before any layer is read. read_layer() then reads one
// layer's bytes and nothing else (KTX 2.0 with no supercompression stores the layers of a level
// one after the other, layer k at byteOffset + k * byteLength / layerCount). Layers may be read
// from several threads at once (pread). Errors as read_ktx2's.
class Ktx2File {
 public:
  explicit Ktx2File(const std::filesystem::path& file);
  ~Ktx2File();
  Ktx2File(const Ktx2File&) = delete;
  Ktx2File& operator=(const Ktx2File&) = delete;

  // The texture's fields and key/value data; `data` is empty.
  const Ktx2Texture& texture() const { return tex_; }
  const std::string& name() const { return name_; }
  // Bytes before the level data, all read by the constructor.
  uint64_t header_bytes() const { return level_offset_; }
  // The file's length (= header_bytes() + layers * layer_bytes()).
  uint64_t file_bytes() const { return file_bytes_; }
  // Layer `layer` (0 <= layer < texture().layers, LF_CHECK): texture().layer_bytes() bytes.
  std::vector<uint8_t> read_layer(int layer) const;
  // Layers first .. first + count - 1 into `out` (count * layer_bytes() bytes), one read.
  void read_layers(int first, int count, uint8_t* out) const;
  // Bytes read from the file so far: header_bytes() and every layer read.
  uint64_t bytes_read() const { return bytes_read_.load(); }

 private:
  std::string name_;
  int fd_ = -1;
  Ktx2Texture tex_;
  uint64_t level_offset_ = 0;
  uint64_t file_bytes_ = 0;
  mutable std::atomic<uint64_t> bytes_read_{0};
};

// Reads and checks a KTX 2.0 file; throws lf::Error for anything wrong with it.
Ktx2Texture read_ktx2(const std::filesystem::path& file);
// The same on bytes in memory; `name_for_errors` stands for the file in messages.
Ktx2Texture parse_ktx2(const std::string& bytes, const std::string& name_for_errors);

// S3TC decoding, the CPU reference: one 4x4 block to 16 RGBA8 texels, row-major, values as
// stored (sRGB-encoded colour, no transfer function applied).
//
// Endpoints expand from 5/6 bits by bit replication. The interpolated values follow Mesa
// llvmpipe's sampler (gallivm's S3TC decoder), on which lfedit's GPU tests run, so that both
// backends see identical texels; the S3TC specification leaves the rounding open:
//   4-colour mode: c2 = c0 + floor(85 * (c1 - c0) / 256), c3 = c0 + floor(170 * (c1 - c0) / 256)
//   3-colour mode (BC1, c0 <= c1): c2 = (c0 + c1 + 1) / 2, index 3 transparent black
//   BC3 alpha, a0 > a1 (8 values): a_k = a0 + floor((a1 - a0) * w / 256) for codes 2..7 with
//     w = floor(2331 * (code - 1) / 64), i.e. 36, 72, 109, 145, 182, 218 (≈ 256 * (code-1) / 7)
//   BC3 alpha, a0 <= a1 (6 values): w = 51 * (code - 1) for codes 2..5, code 6 = 0, 7 = 255.
// These differ from the exact fractions by up to 1.33 (colour) and 2.29 (alpha) codes. They were
// checked texel for texel against llvmpipe (Mesa 22.3, LLVM 15, 256-bit) sampling 4096 random
// blocks of each format (both BC1 modes, both BC3 alpha modes; the GL sRGB and non-sRGB S3TC
// formats), by texelFetch and by texture() with nearest filtering. (The 3-colour midpoint rounds up
// because gallivm averages with pavgb; other GPUs may round it down, and differ by a code elsewhere
// too.)
void decode_bc1_block(const uint8_t block[8], uint8_t rgba[64]);
// BC3: the alpha block (first 8 bytes) and a BC1 colour block always in 4-colour mode.
void decode_bc3_block(const uint8_t block[16], uint8_t rgba[64]);
// Decodes layer `layer` of `tex` into width * height * 4 RGBA8 bytes (sRGB-encoded colour).
std::vector<uint8_t> decode_layer(const Ktx2Texture& tex, int layer);
// The same for one layer's bytes as stored (`layer_bytes` of them) in `format` at width x height.
std::vector<uint8_t> decode_layer_data(TextureFormat format, int width, int height,
                                       const uint8_t* layer, size_t layer_bytes);

}  // namespace lf
