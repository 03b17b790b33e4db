// Images in memory and on disk.
//
// In memory an Image is float RGBA, linear light, alpha premultiplied: what every operator of
// the compositing language works on. On disk:
//  - PNG (and other 8-bit formats): sRGB-encoded colour, straight alpha (as PNG requires).
//    Reading premultiplies after decoding; writing un-premultiplies before encoding.
//  - EXR: linear, premultiplied (the OpenEXR convention), half or float.
// Every reader error names the file and what is wrong; every write is atomic (a temporary file
// in the same folder, then a rename), so an interrupted run leaves the old file in place.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

namespace lf {

using Rgba = glm::vec4;  // premultiplied linear RGBA

// The sRGB transfer function (IEC 61966-2-1), on [0, 1]; values outside are clamped.
float srgb_to_linear(float encoded);
float linear_to_srgb(float linear);
// Decoding table for 8-bit sRGB codes: srgb8_to_linear_table()[code].
const float* srgb8_to_linear_table();
// The nearest 8-bit sRGB code of a linear value: round(255 * linear_to_srgb(linear)), found by
// a table search (no pow), so it decodes back to itself through srgb8_to_linear_table().
uint8_t linear_to_srgb8(float linear);

struct Image {
  int width = 0;
  int height = 0;
  std::vector<Rgba> pixels;  // row-major, top row first

  Image() = default;
  Image(int w, int h, Rgba fill = Rgba(0.0f)) : width(w), height(h), pixels(size_t(w) * h, fill) {}
  Rgba& at(int x, int y) { return pixels[size_t(y) * width + x]; }
  const Rgba& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
};

// How a file's colour relates to the premultiplied linear values in memory.
enum class ColorSpace { Srgb, Linear };
enum class AlphaMode { Opaque, Straight, Premultiplied };

struct ReadOptions {
  // Colour space of the file; PNG/JPEG default to sRGB, EXR/HDR to linear when unset.
  std::optional<ColorSpace> color_space;
  // How to read alpha. Straight alpha is premultiplied on read; premultiplied is taken as is;
  // opaque ignores any alpha channel in the file (alpha becomes 1) and never reads it.
  std::optional<AlphaMode> alpha;
};

// The largest image read_image decodes: 65536 pixels a side, 2^31 pixels in all (8 GiB of
// 8-bit RGBA; 32 GiB as the float Image).
inline constexpr int kMaxImageSide = 65536;
inline constexpr size_t kMaxImagePixels = size_t(1) << 31;

// Reads an image; throws lf::Error naming the file for a missing, truncated or corrupt file,
// an unsupported channel count, a NaN/Inf pixel (the first one is named), or a header whose size
// is beyond kMaxImageSide / kMaxImagePixels or beyond the memory available (checked before
// anything is allocated: a header may claim more pixels than the file holds).
Image read_image(const std::filesystem::path& file, const ReadOptions& options = {});

// The size of an image file without decoding its pixels; lf::Error naming the file as
// read_image would for a missing or unreadable file.
struct ImageHeader {
  int width = 0;
  int height = 0;
  int channels = 0;
  int bits = 0;  // per channel: 8, 16, 32 (float), ...
};
ImageHeader read_image_header(const std::filesystem::path& file);

// Whether the file's extension is one of the image formats this build reads (OpenImageIO's
// list: PNG, JPEG, TIFF, EXR, HDR, BMP, ...), case-insensitive. Hidden files (a leading dot) are
// not: they are the temporaries of atomic writes.
bool is_image_file(const std::filesystem::path& file);

// Writes an image; the format follows the extension (.png: 8-bit sRGB straight alpha; .exr:
// half-float linear premultiplied; .tif/.tiff: 16-bit sRGB straight). Atomic. Refuses (with
// lf::Error) non-finite pixels rather than writing them.
// An image whose every alpha is 1 is written without an alpha channel (it reads back the same);
// formats without alpha (JPEG) get the premultiplied colour, i.e. the image over black. Straight
// colour of a pixel with alpha 0 is written as 0.
struct WriteOptions {
  // PNG sample depth: 8 (default) or 16 (sRGB-encoded to 16 bits, for mattes whose straight
  // colour and alpha need the precision).
  int png_bits = 8;
};
void write_image(const std::filesystem::path& file, const Image& image,
                 const WriteOptions& options = {});

// Writes `bytes` to `file` atomically (temporary file in the same folder, fsync, rename).
void write_file_atomic(const std::filesystem::path& file, const std::string& bytes);

// Image comparison. PSNR is over the sRGB-encoded RGB of the premultiplied values (peak 1),
// the way a person sees the image on a black background; infinite for identical images.
double psnr_srgb(const Image& a, const Image& b);
// PSNR over linear premultiplied RGBA (peak 1).
double psnr_linear(const Image& a, const Image& b);

}  // namespace lf
