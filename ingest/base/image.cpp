// Image I/O through OpenImageIO, the sRGB transfer function, and image comparison.
//
// OIIO is asked for the file's values as they are stored (straight alpha stays straight:
// "oiio:UnassociatedAlpha"), and lfedit does the colour conversion itself, so that the decoded
// values are the same whichever reader plugin ran: sRGB decode first, then premultiply in linear
// light, which is what an sRGB texture sampler does too.
#include "lf/image.hpp"

#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "files.hpp"
#include "lf/error.hpp"
#include "memory_budget.hpp"

namespace lf {

namespace fs = std::filesystem;

float srgb_to_linear(float encoded) {
  if (!(encoded > 0.0f)) return 0.0f;  // also maps NaN to 0: no NaN leaves a pixel function
  if (encoded >= 1.0f) return 1.0f;
  const double c = encoded;
  return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

float linear_to_srgb(float linear) {
  if (!(linear > 0.0f)) return 0.0f;
  if (linear >= 1.0f) return 1.0f;
  const double c = linear;
  return float(c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055);
}

namespace {

struct Srgb8Tables {
  std::array<float, 256> decode;
  // upper[c]: the linear value where code c gives way to c + 1, i.e. the decode of the
  // midpoint (c + 0.5) / 255 in encoded space; so round(255 * encode(x)) is the number of
  // thresholds below x.
  std::array<float, 255> upper;
  Srgb8Tables() {
    for (int c = 0; c < 256; ++c) decode[c] = srgb_to_linear(float(c) / 255.0f);
    for (int c = 0; c < 255; ++c) upper[c] = srgb_to_linear(float((c + 0.5) / 255.0));
  }
};

const Srgb8Tables& srgb8_tables() {
  static const Srgb8Tables tables;
  return tables;
}

const char* nonfinite_name(float v) { return std::isnan(v) ? "NaN" : "infinite"; }

std::string channel_name(const OIIO::ImageSpec& spec, int c) {
  if (c < int(spec.channelnames.size()) && !spec.channelnames[c].empty()) {
    return spec.channelnames[c];
  }
  return std::to_string(c);
}

// OIIO messages sometimes end in newlines or repeat the file name; keep them on one line.
std::string one_line(std::string s) {
  for (char& ch : s) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.empty() ? "unknown reason" : s;
}

std::string lower_extension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// A PNG whose chunks run past the end of the file, or that ends before IEND: what a half-copied
// file looks like. Found by walking the chunk headers (a few reads) before libpng decodes it,
// which would print its own text on stderr and fail with it. "" when the chunks are whole (or
// the file is no PNG: the decoder says what it is).
std::string png_truncation(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  char sig[8];
  if (!in.read(sig, 8) || std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8) != 0) return "";
  std::error_code ec;
  const uint64_t size = fs::file_size(file, ec);
  if (ec) return "";
  uint64_t at = 8;
  while (true) {
    unsigned char head[8];
    in.seekg(std::streamoff(at));
    if (at + 8 > size || !in.read(reinterpret_cast<char*>(head), 8))
      return "the file is truncated: it ends at byte " + std::to_string(size) +
             " without the PNG's IEND chunk";
    const uint64_t length = uint64_t(head[0]) << 24 | uint64_t(head[1]) << 16 |
                            uint64_t(head[2]) << 8 | uint64_t(head[3]);
    const std::string type(reinterpret_cast<const char*>(head) + 4, 4);
    const uint64_t end = at + 12 + length;  // length, type, data, CRC
    if (end > size)
      return "the file is truncated: its " + type + " chunk at byte " + std::to_string(at) +
             " needs " + std::to_string(end) + " bytes but the file has " + std::to_string(size);
    if (type == "IEND") return "";
    at = end;
  }
}

// An OpenEXR file whose header claims an attribute larger than what is left of the file: OpenEXR
// allocates what the size field says before it reads the bytes, so such a file of a few hundred
// bytes can ask for gigabytes (found by fuzz_image). Walks the header's attributes (name, type,
// a 4-byte size, the value) up to the empty name that ends it, or ends every part's header in a
// multi-part file. "" when they fit (or the file is no EXR).
std::string exr_header_problem(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char head[8];
  if (!in.read(reinterpret_cast<char*>(head), 8) || head[0] != 0x76 || head[1] != 0x2f ||
      head[2] != 0x31 || head[3] != 0x01)
    return "";
  std::error_code ec;
  const uint64_t size = fs::file_size(file, ec);
  if (ec) return "";
  const bool multipart = (head[5] & 0x10) != 0;  // version flags, bit 12
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t at = 0;
  auto text = [&](std::string* out) {  // a NUL-terminated name of at most 255 bytes
    const size_t end = bytes.find('\0', at);
    if (end == std::string::npos || end - at > 255) return false;
    *out = bytes.substr(at, end - at);
    at = end + 1;
    return true;
  };
  const std::string corrupt = "the file is truncated or corrupt: its OpenEXR header ";
  for (int part = 0;; ++part) {
    for (int attribute = 0;; ++attribute) {
      std::string name, type;
      if (!text(&name)) return corrupt + "ends inside an attribute's name";
      if (name.empty()) break;  // the end of this header
      if (!text(&type)) return corrupt + "ends inside the type of attribute '" + name + "'";
      if (at + 4 > bytes.size())
        return corrupt + "ends before the size of attribute '" + name + "'";
      const uint32_t claimed =
          uint32_t(uint8_t(bytes[at])) | uint32_t(uint8_t(bytes[at + 1])) << 8 |
          uint32_t(uint8_t(bytes[at + 2])) << 16 | uint32_t(uint8_t(bytes[at + 3])) << 24;
      at += 4;
      if (claimed > bytes.size() - at)
        return corrupt + "claims " + std::to_string(claimed) + " bytes for attribute '" + name +
               "' (" + type + ") at byte " + std::to_string(8 + at - 4) + ", but the file has " +
               std::to_string(size) + " bytes";
      at += claimed;
    }
    // A multi-part file's headers end with an empty header (one more NUL).
    if (!multipart || at >= bytes.size() || bytes[at] == '\0') break;
  }
  return "";
}

// Why `file` cannot be an image before any decoder sees it ("" when it may be): missing, a
// dangling symbolic link or a loop of them, a folder, or empty.
std::string unreadable_reason(const fs::path& file) {
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (ec && ec.value() == ELOOP) return "a loop of symbolic links";
  if (ec || !fs::exists(st)) {
    std::error_code lec;
    if (fs::is_symlink(fs::symlink_status(file, lec))) {
      const fs::path target = fs::read_symlink(file, lec);
      return "a symbolic link to " + target.string() + ", which does not exist";
    }
    return "no such file";
  }
  if (fs::is_directory(st)) return "it is a folder";
  if (fs::is_regular_file(st) && fs::file_size(file, ec) == 0 && !ec)
    return "the file is empty (0 bytes)";
  if (std::string why = png_truncation(file); !why.empty()) return why;
  return exr_header_problem(file);
}

bool is_floating(const OIIO::TypeDesc& t) {
  return t.basetype == OIIO::TypeDesc::HALF || t.basetype == OIIO::TypeDesc::FLOAT ||
         t.basetype == OIIO::TypeDesc::DOUBLE;
}

}  // namespace

const float* srgb8_to_linear_table() { return srgb8_tables().decode.data(); }

uint8_t linear_to_srgb8(float linear) {
  const auto& upper = srgb8_tables().upper;
  if (!(linear > 0.0f)) return 0;
  return uint8_t(std::upper_bound(upper.begin(), upper.end(), linear) - upper.begin());
}

Image read_image(const fs::path& file, const ReadOptions& options) {
  const std::string name = file.string();
  auto fail = [&](const std::string& why) { return Error(name + ": cannot read image: " + why); };
  if (const std::string why = unreadable_reason(file); !why.empty()) throw fail(why);

  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(name, &config);
  if (!in) throw fail(one_line(OIIO::geterror()));
  in->threads(1);  // callers decode many files at once, one per core
  const OIIO::ImageSpec spec = in->spec();
  const int nch = spec.nchannels;
  if (nch < 1 || nch > 4) {
    throw fail(std::to_string(nch) +
               " channels; lfedit reads 1 (grey), 2 (grey, alpha), 3 (RGB) or 4 (RGBA)");
  }
  if (spec.width < 1 || spec.height < 1) throw fail("it has no pixels");
  const std::string format = in->format_name();
  const bool file_has_alpha = nch == 2 || nch == 4;
  const int colour_channels = nch <= 2 ? 1 : 3;

  const ColorSpace space = options.color_space.value_or(
      format == "openexr" || format == "hdr" || is_floating(spec.format) ? ColorSpace::Linear
                                                                         : ColorSpace::Srgb);
  AlphaMode alpha = AlphaMode::Opaque;
  if (file_has_alpha) {
    const bool associated = format == "openexr" ||
                            (format == "tiff" && !spec.get_int_attribute("oiio:UnassociatedAlpha"));
    alpha = options.alpha.value_or(associated ? AlphaMode::Premultiplied : AlphaMode::Straight);
  }
  const bool read_alpha = file_has_alpha && alpha != AlphaMode::Opaque;
  const int nread = read_alpha ? nch : colour_channels;

  // The header's size is checked before anything is allocated: a file may claim far more
  // pixels than it holds.
  const size_t npix = size_t(spec.width) * size_t(spec.height);
  const std::string size = std::to_string(spec.width) + "x" + std::to_string(spec.height);
  if (spec.width > kMaxImageSide || spec.height > kMaxImageSide || npix > kMaxImagePixels)
    throw fail("its header says " + size + " pixels; lfedit reads images of at most " +
               std::to_string(kMaxImageSide) + " pixels a side and " +
               std::to_string(kMaxImagePixels) + " pixels in all");
  check_memory(name, uint64_t(npix) * (uint64_t(nread) * 4 + sizeof(Rgba)),
               "decoding an image of " + size + " pixels, as its header says",
               "is the file what it claims to be?");
  std::vector<float> raw(npix * size_t(nread));
  const bool ok = in->read_image(0, 0, 0, nread, OIIO::TypeDesc::FLOAT, raw.data());
  if (!ok || in->has_error()) throw fail(one_line(in->geterror()));
  in->close();
  if (in->has_error()) throw fail(one_line(in->geterror()));

  // A float file read as sRGB-encoded holds codes: outside [0, 1] it is no such file, and the
  // decode would clip silently (alpha, never encoded, is not held to it here).
  const bool float_srgb = is_floating(spec.format) && space == ColorSpace::Srgb;
  for (size_t i = 0; i < raw.size(); ++i) {
    const size_t p = i / size_t(nread);
    const int c = int(i % size_t(nread));
    auto where = [&] {
      return name + ": pixel (" + std::to_string(p % size_t(spec.width)) + ", " +
             std::to_string(p / size_t(spec.width)) + ") channel " + channel_name(spec, c);
    };
    if (!std::isfinite(raw[i])) throw Error(where() + " is " + nonfinite_name(raw[i]));
    if (float_srgb && c < colour_channels && !(raw[i] >= 0.0f && raw[i] <= 1.0f)) {
      char value[32];
      std::snprintf(value, sizeof value, "%g", double(raw[i]));
      throw Error(where() + " is " + value +
                  ", outside 0 to 1: an sRGB-encoded value cannot be (a float file holding more is "
                  "linear: read it as linear, e.g. color_space linear)");
    }
  }

  // 8-bit sRGB goes through the decode table, so its values are exactly those a texture sampler
  // and LightField use for the same codes.
  const bool srgb = space == ColorSpace::Srgb;
  const bool eight_bit = spec.format == OIIO::TypeDesc::UINT8;
  const float* table = srgb8_to_linear_table();
  auto decode = [&](float v) {
    if (!srgb) return v;
    if (eight_bit) return table[std::clamp(int(std::lround(v * 255.0f)), 0, 255)];
    return srgb_to_linear(v);
  };

  Image image(spec.width, spec.height);
  for (size_t p = 0; p < npix; ++p) {
    const float* v = &raw[p * size_t(nread)];
    Rgba out;
    if (colour_channels == 1) {
      out.r = out.g = out.b = decode(v[0]);
    } else {
      out.r = decode(v[0]);
      out.g = decode(v[1]);
      out.b = decode(v[2]);
    }
    out.a = read_alpha ? v[colour_channels] : 1.0f;
    if (read_alpha && alpha == AlphaMode::Straight) {
      out.r *= out.a;
      out.g *= out.a;
      out.b *= out.a;
    }
    image.pixels[p] = out;
  }
  return image;
}

bool is_image_file(const fs::path& file) {
  static const std::vector<std::string> extensions = [] {
    // "tiff:tif,tiff;png:png;..." -> every extension after a colon or comma.
    const std::string list = OIIO::get_string_attribute("extension_list");
    std::vector<std::string> out;
    for (const std::string& format : OIIO::Strutil::splits(list, ";")) {
      const size_t colon = format.find(':');
      if (colon == std::string::npos) continue;
      for (const std::string& ext : OIIO::Strutil::splits(format.substr(colon + 1), ","))
        if (!ext.empty()) out.push_back(std::string(1, '.').append(OIIO::Strutil::lower(ext)));
    }
    return out;
  }();
  const std::string name = file.filename().string();
  if (name.empty() || name[0] == '.') return false;
  const std::string ext = lower_extension(file);
  return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}

ImageHeader read_image_header(const fs::path& file) {
  const std::string name = file.string();
  auto fail = [&](const std::string& why) { return Error(name + ": cannot read image: " + why); };
  if (const std::string why = unreadable_reason(file); !why.empty()) throw fail(why);
  auto in = OIIO::ImageInput::open(name);
  if (!in) throw fail(one_line(OIIO::geterror()));
  const OIIO::ImageSpec& spec = in->spec();
  ImageHeader header{spec.width, spec.height, spec.nchannels, int(spec.format.size()) * 8};
  in->close();
  if (header.width < 1 || header.height < 1) throw fail("it has no pixels");
  return header;
}

namespace {

void rename_into_place(const fs::path& tmp, const fs::path& file) {
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    const std::string why = ec.message();  // before remove() overwrites ec
    fs::remove(tmp, ec);
    throw Error(file.string() + ": cannot write: " + why);
  }
}

}  // namespace

void write_image(const fs::path& file, const Image& image, const WriteOptions& options) {
  const std::string name = file.string();
  if (image.width < 1 || image.height < 1 ||
      image.pixels.size() != size_t(image.width) * size_t(image.height)) {
    throw Error(name + ": cannot write image: it has no pixels or an inconsistent size");
  }
  if (const std::string bad = detail::first_nonfinite(image); !bad.empty()) {
    throw Error(name + ": cannot write image: " + bad);
  }

  const std::string ext = lower_extension(file);
  const bool exr = ext == ".exr";
  const bool tiff = ext == ".tif" || ext == ".tiff";
  if (options.png_bits != 8 && options.png_bits != 16) {
    throw Error(name + ": cannot write image: " + std::to_string(options.png_bits) +
                "-bit PNG asked for; 8 or 16");
  }
  const bool sixteen = tiff || (ext == ".png" && options.png_bits == 16);
  std::error_code dir_ec;
  if (fs::is_directory(file, dir_ec)) throw Error(name + ": cannot write image: it is a folder");
  const fs::path tmp = detail::temp_sibling(file, /*keep_extension=*/true);
  // Whether the folder takes a new file, asked of the system first: the encoder's own message
  // would name the temporary file instead of the folder and the reason.
  if (const int probe = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
      probe < 0) {
    const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
    throw Error(name + ": cannot write image: cannot create a file in " + folder.string() + ": " +
                std::strerror(errno));
  } else {
    ::close(probe);
    ::unlink(tmp.c_str());
  }
  auto out = OIIO::ImageOutput::create(tmp.string());
  if (!out) throw Error(name + ": cannot write image: " + one_line(OIIO::geterror()));

  const bool opaque = std::all_of(image.pixels.begin(), image.pixels.end(),
                                  [](const Rgba& p) { return p.a == 1.0f; });
  const bool with_alpha = !opaque && out->supports("alpha");
  const int nch = with_alpha ? 4 : 3;
  const size_t npix = image.pixels.size();

  OIIO::TypeDesc type =
      exr ? OIIO::TypeDesc::HALF : (sixteen ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8);
  OIIO::ImageSpec spec(image.width, image.height, nch, type);
  if (with_alpha) spec.alpha_channel = 3;
  std::vector<float> linear;
  std::vector<uint16_t> encoded16;
  std::vector<uint8_t> encoded8;
  const void* data = nullptr;
  OIIO::TypeDesc data_type;
  if (exr) {
    spec.attribute("oiio:ColorSpace", "Linear");
    linear.resize(npix * nch);
    for (size_t p = 0; p < npix; ++p) {
      for (int c = 0; c < nch; ++c) linear[p * nch + c] = image.pixels[p][c];
    }
    data = linear.data();
    data_type = OIIO::TypeDesc::FLOAT;
  } else {
    // Straight alpha for the file; a pixel with alpha 0 has no colour to recover: write 0.
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (with_alpha) spec.attribute("oiio:UnassociatedAlpha", 1);
    // zlib level 3 instead of 6: on HCI views files within 6% of the size in a quarter of the
    // time (23 against 98 ms for a 512x512 view), which is most of the time an ingest takes.
    spec.attribute("png:compressionLevel", 3);
    auto straight = [&](const Rgba& p, int c) {
      if (!with_alpha) return p[c];
      return p.a > 0.0f ? p[c] / p.a : 0.0f;
    };
    if (sixteen) {
      encoded16.resize(npix * nch);
      for (size_t p = 0; p < npix; ++p) {
        const Rgba& px = image.pixels[p];
        for (int c = 0; c < nch; ++c) {
          const float v = c == 3 ? std::clamp(px.a, 0.0f, 1.0f) : linear_to_srgb(straight(px, c));
          encoded16[p * nch + c] = uint16_t(std::lround(v * 65535.0f));
        }
      }
      data = encoded16.data();
      data_type = OIIO::TypeDesc::UINT16;
    } else {
      encoded8.resize(npix * nch);
      for (size_t p = 0; p < npix; ++p) {
        const Rgba& px = image.pixels[p];
        for (int c = 0; c < 3; ++c) encoded8[p * nch + c] = linear_to_srgb8(straight(px, c));
        if (with_alpha) {
          encoded8[p * nch + 3] = uint8_t(std::lround(std::clamp(px.a, 0.0f, 1.0f) * 255.0f));
        }
      }
      data = encoded8.data();
      data_type = OIIO::TypeDesc::UINT8;
    }
  }

  bool ok = out->open(tmp.string(), spec) && out->write_image(data_type, data);
  ok = out->close() && ok;
  if (!ok) {
    const std::string why = one_line(out->geterror());
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(name + ": cannot write image: " + why);
  }
  rename_into_place(tmp, file);
}

void write_file_atomic(const fs::path& file, const std::string& bytes) {
  // fsync before the rename (AtomicFile::commit): after a crash the name points at either the
  // old or the whole new content, never at a file of zeros.
  detail::AtomicFile out(file);
  out.write(bytes.data(), bytes.size());
  out.commit();
}

namespace {

void check_same_size(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) {
    throw Error("cannot compare images of different sizes: " + std::to_string(a.width) + "x" +
                std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                std::to_string(b.height));
  }
}

double psnr_from_mse(double sum_sq, size_t count) {
  if (count == 0 || sum_sq == 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(1.0 / (sum_sq / double(count)));
}

}  // namespace

double psnr_srgb(const Image& a, const Image& b) {
  check_same_size(a, b);
  double sum = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double d = double(linear_to_srgb(a.pixels[i][c])) - linear_to_srgb(b.pixels[i][c]);
      sum += d * d;
    }
  }
  return psnr_from_mse(sum, a.pixels.size() * 3);
}

double psnr_linear(const Image& a, const Image& b) {
  check_same_size(a, b);
  double sum = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    for (int c = 0; c < 4; ++c) {
      const double d = double(a.pixels[i][c]) - b.pixels[i][c];
      sum += d * d;
    }
  }
  return psnr_from_mse(sum, a.pixels.size() * 4);
}

}  // namespace lf
