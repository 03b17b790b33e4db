// KTX 2.0 container (Khronos KTX 2.0 specification; Data Format Descriptor per the Khronos Data
// Format Specification 1.3) and the CPU S3TC decoder. See lf/ktx2.hpp for what lfedit writes.
#include "lf/ktx2.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <numeric>
#include <sstream>

#include "files.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"

namespace lf {
namespace {

constexpr uint8_t kIdentifier[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32,
                                     0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
// Byte offsets of the fixed parts of a file.
constexpr size_t kHeaderEnd = 48;   // identifier + 9 header words
constexpr size_t kIndexEnd = 80;    // + dfd/kvd offsets and lengths, sgd offset and length
constexpr size_t kLevelEntry = 24;  // byteOffset, byteLength, uncompressedByteLength
constexpr size_t kLevelIndexEnd = kIndexEnd + kLevelEntry;  // lfedit files hold one level

// Sanity limits far above any GPU's, so that sizes computed from header fields cannot overflow
// 64 bits before they are compared with the file's length.
constexpr uint32_t kMaxSide = 65536;
constexpr uint32_t kMaxLayers = 65536;

// Khronos Data Format Specification constants (khr_df.h names in comments).
constexpr uint32_t kDfVersion13 = 2;         // KHR_DF_VERSIONNUMBER_1_3
constexpr uint32_t kModelRgbsda = 1;         // KHR_DF_MODEL_RGBSDA
constexpr uint32_t kModelBc1a = 128;         // KHR_DF_MODEL_BC1A
constexpr uint32_t kModelBc3 = 130;          // KHR_DF_MODEL_BC3
constexpr uint32_t kPrimariesBt709 = 1;      // KHR_DF_PRIMARIES_BT709
constexpr uint32_t kTransferSrgb = 2;        // KHR_DF_TRANSFER_SRGB
constexpr uint32_t kFlagPremultiplied = 1;   // KHR_DF_FLAG_ALPHA_PREMULTIPLIED
constexpr uint32_t kQualifierLinear = 0x10;  // KHR_DF_SAMPLE_DATATYPE_LINEAR
constexpr uint32_t kChannelColor = 0;        // RGBSDA_RED, BC1A_COLOR, BC3_COLOR
constexpr uint32_t kChannelGreen = 1;        // RGBSDA_GREEN
constexpr uint32_t kChannelBlue = 2;         // RGBSDA_BLUE
constexpr uint32_t kChannelBc1aAlpha = 1;    // BC1A_ALPHAPRESENT
constexpr uint32_t kChannelAlpha = 15;       // RGBSDA_ALPHA, BC3_ALPHA
constexpr size_t kDfdBlockHeader = 24;       // bytes of the basic block before its samples
constexpr size_t kDfdSample = 16;

// One sample of a basic descriptor block, as the format requires it.
struct DfdSample {
  uint32_t bit_offset, bit_length, channel;  // bit_length as stored: bits - 1
  uint32_t lower, upper;
};

uint32_t dfd_model(TextureFormat f) {
  switch (f) {
    case TextureFormat::Bc1Srgb:
      return kModelBc1a;
    case TextureFormat::Bc3Srgb:
      return kModelBc3;
    case TextureFormat::Rgba8Srgb:
      return kModelRgbsda;
    case TextureFormat::Rgba32F:
    case TextureFormat::Rgba16:
      break;  // not written to KTX2 files
  }
  internal_error(__FILE__, __LINE__, "unknown texture format");
}

// The samples the Khronos Data Format Specification gives each format: BC formats describe
// whole 64-bit blocks, RGBA8 one byte per channel. Alpha is never sRGB-encoded, hence LINEAR.
std::vector<DfdSample> dfd_samples(TextureFormat f) {
  switch (f) {
    case TextureFormat::Bc1Srgb:
      return {{0, 63, kChannelBc1aAlpha, 0, 0xFFFFFFFFu}};
    case TextureFormat::Bc3Srgb:
      return {{0, 63, kChannelAlpha | kQualifierLinear, 0, 0xFFFFFFFFu},
              {64, 63, kChannelColor, 0, 0xFFFFFFFFu}};
    case TextureFormat::Rgba8Srgb:
      return {{0, 7, kChannelColor, 0, 255},
              {8, 7, kChannelGreen, 0, 255},
              {16, 7, kChannelBlue, 0, 255},
              {24, 7, kChannelAlpha | kQualifierLinear, 0, 255}};
    case TextureFormat::Rgba32F:
    case TextureFormat::Rgba16:
      break;  // not written to KTX2 files
  }
  internal_error(__FILE__, __LINE__, "unknown texture format");
}

// Level data starts at a multiple of lcm(texel block size, 4) (KTX 2.0, "mip level alignment").
size_t level_alignment(TextureFormat f) { return std::lcm(size_t(block_bytes(f)), size_t(4)); }

size_t align_up(size_t v, size_t a) { return (v + a - 1) / a * a; }

void put32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(char((v >> (8 * i)) & 0xFF));
}
void set32(std::string& out, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) out[at + i] = char((v >> (8 * i)) & 0xFF);
}
void set64(std::string& out, size_t at, uint64_t v) {
  for (int i = 0; i < 8; ++i) out[at + i] = char((v >> (8 * i)) & 0xFF);
}

std::string vk_format_list() {
  std::ostringstream s;
  s << vk_format(TextureFormat::Bc1Srgb) << " (BC1_RGBA_SRGB_BLOCK), "
    << vk_format(TextureFormat::Bc3Srgb) << " (BC3_SRGB_BLOCK) or "
    << vk_format(TextureFormat::Rgba8Srgb) << " (R8G8B8A8_SRGB)";
  return s.str();
}

// Reads little-endian fields of the first bytes of a file (all of it, or everything before its
// level data) held in memory; size() is the whole file's length, which region checks compare
// against. Every read is bounds-checked by the caller's region checks first; the LF_CHECK here
// is the last line of defence (a bug, not bad input).
class Parser {
 public:
  Parser(const std::string& bytes, uint64_t file_size, const std::string& name)
      : bytes_(bytes), file_size_(file_size), name_(name) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw Error(name_ + ": KTX2 " + field + ": " + what);
  }
  template <typename A, typename B>
  [[noreturn]] void fail(const std::string& field, const std::string& what, const A& expected,
                         const B& found) const {
    std::ostringstream s;
    s << what << " (expected " << expected << ", found " << found << ")";
    fail(field, s.str());
  }

  uint64_t size() const { return file_size_; }
  uint32_t u8(size_t at) const {
    LF_CHECK(at < bytes_.size(), "KTX2 read past the end");
    return uint8_t(bytes_[at]);
  }
  uint32_t u32(size_t at) const {
    LF_CHECK(at <= bytes_.size() && bytes_.size() - at >= 4, "KTX2 read past the end");
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | uint8_t(bytes_[at + i]);
    return v;
  }
  uint64_t u64(size_t at) const { return u32(at) | (uint64_t(u32(at + 4)) << 32); }
  const std::string& bytes() const { return bytes_; }

  // Checks that [offset, offset + length) lies in the file, after `after` (the end of the
  // previous section, so sections never overlap) and at a multiple of `alignment`.
  void check_region(const std::string& field, uint64_t offset, uint64_t length, uint64_t after,
                    uint64_t alignment) const {
    if (offset < after) {
      fail(field, "section overlaps the one before it", "byteOffset >= " + std::to_string(after),
           offset);
    }
    if (offset % alignment != 0) {
      fail(field, "byteOffset is misaligned", "a multiple of " + std::to_string(alignment), offset);
    }
    if (offset > size() || length > size() - offset) {
      fail(field, "section runs past the end of the file",
           "byteOffset + byteLength <= " + std::to_string(size()),
           std::to_string(offset) + " + " + std::to_string(length));
    }
  }

 private:
  const std::string& bytes_;
  uint64_t file_size_;
  const std::string& name_;
};

// Where level 0's data lies in the file.
struct Level {
  uint64_t offset = 0, length = 0;
};

TextureFormat format_of_vk(const Parser& p, uint32_t vk) {
  for (TextureFormat f :
       {TextureFormat::Bc1Srgb, TextureFormat::Bc3Srgb, TextureFormat::Rgba8Srgb}) {
    if (uint32_t(vk_format(f)) == vk) return f;
  }
  p.fail("vkFormat", "unsupported format", vk_format_list(), vk);
}

void parse_dfd(const Parser& p, size_t at, size_t length, TextureFormat format, Ktx2Texture& tex) {
  const std::vector<DfdSample> want = dfd_samples(format);
  if (length < 4 + kDfdBlockHeader) {
    p.fail("dfdByteLength", "too short for a basic descriptor block",
           "at least " + std::to_string(4 + kDfdBlockHeader), length);
  }
  const uint32_t total = p.u32(at);
  if (total != length) p.fail("DFD dfdTotalSize", "disagrees with dfdByteLength", length, total);
  const size_t block = at + 4;
  const uint32_t vendor_type = p.u32(block);
  if (vendor_type != 0) {
    p.fail("DFD vendorId/descriptorType", "not a Khronos basic descriptor block", 0, vendor_type);
  }
  const uint32_t version = p.u32(block + 4) & 0xFFFF;
  const uint32_t block_len = p.u32(block + 4) >> 16;
  if (version != kDfVersion13) {
    p.fail("DFD versionNumber", "unsupported version", kDfVersion13, version);
  }
  const size_t want_block = kDfdBlockHeader + kDfdSample * want.size();
  if (block_len != want_block || length != 4 + want_block) {
    p.fail("DFD descriptorBlockSize",
           std::string("wrong size for one ") + format_name(format) + " block with " +
               std::to_string(want.size()) + " samples",
           want_block, std::to_string(block_len) + " in " + std::to_string(length) + " bytes");
  }
  const uint32_t model = p.u8(block + 8), primaries = p.u8(block + 9);
  const uint32_t transfer = p.u8(block + 10), flags = p.u8(block + 11);
  if (model != dfd_model(format)) {
    p.fail("DFD colorModel",
           std::string("disagrees with vkFormat ") + std::to_string(vk_format(format)),
           dfd_model(format), model);
  }
  if (primaries != kPrimariesBt709) {
    p.fail("DFD colorPrimaries", "sRGB data needs BT.709 primaries", kPrimariesBt709, primaries);
  }
  if (transfer != kTransferSrgb) {
    p.fail("DFD transferFunction", "an _SRGB vkFormat needs the sRGB transfer", kTransferSrgb,
           transfer);
  }
  if ((flags & ~kFlagPremultiplied) != 0) {
    p.fail("DFD flags", "unknown flag bits", "0 or 1", flags);
  }
  tex.alpha_premultiplied = (flags & kFlagPremultiplied) != 0;
  const uint32_t dims = p.u32(block + 12);
  const uint32_t want_dims = uint32_t(block_size(format) - 1) * 0x0101u;
  if (dims != want_dims) {
    std::ostringstream e, f;
    e << block_size(format) << "x" << block_size(format) << "x1x1";
    f << (dims & 0xFF) + 1 << "x" << ((dims >> 8) & 0xFF) + 1 << "x" << ((dims >> 16) & 0xFF) + 1
      << "x" << (dims >> 24) + 1;
    p.fail("DFD texelBlockDimension", "disagrees with vkFormat", e.str(), f.str());
  }
  const uint32_t planes0 = p.u32(block + 16), planes4 = p.u32(block + 20);
  if (planes0 != uint32_t(block_bytes(format)) || planes4 != 0) {
    p.fail(
        "DFD bytesPlane", "disagrees with vkFormat",
        "bytesPlane0 " + std::to_string(block_bytes(format)) + ", others 0",
        "bytesPlane0-3 " + std::to_string(planes0) + ", bytesPlane4-7 " + std::to_string(planes4));
  }
  for (size_t i = 0; i < want.size(); ++i) {
    const size_t s = block + kDfdBlockHeader + i * kDfdSample;
    const DfdSample& w = want[i];
    const uint32_t word0 = p.u32(s);
    const uint32_t want0 = w.bit_offset | (w.bit_length << 16) | (w.channel << 24);
    const std::string field = "DFD sample " + std::to_string(i);
    if (word0 != want0) {
      std::ostringstream e, f;
      e << "bitOffset " << w.bit_offset << ", bitLength " << w.bit_length << ", channelType 0x"
        << std::hex << w.channel;
      f << "bitOffset " << (word0 & 0xFFFF) << ", bitLength " << ((word0 >> 16) & 0xFF)
        << ", channelType 0x" << std::hex << (word0 >> 24);
      p.fail(field, std::string("disagrees with ") + format_name(format), e.str(), f.str());
    }
    if (p.u32(s + 4) != 0) p.fail(field, "samplePosition must be 0", 0, p.u32(s + 4));
    if (p.u32(s + 8) != w.lower || p.u32(s + 12) != w.upper) {
      p.fail(field, "sampleLower/sampleUpper disagree with an unsigned normalized format",
             std::to_string(w.lower) + "/" + std::to_string(w.upper),
             std::to_string(p.u32(s + 8)) + "/" + std::to_string(p.u32(s + 12)));
    }
  }
}

void parse_kvd(const Parser& p, size_t at, size_t length, Ktx2Texture& tex) {
  const size_t end = at + length;  // region already checked against the file
  size_t pos = at;
  while (pos < end) {
    const std::string field = "key/value entry " + std::to_string(tex.key_values.size());
    if (end - pos < 4) {
      p.fail(field, "keyAndValueByteLength runs past the key/value data", "4 bytes",
             std::to_string(end - pos) + " left");
    }
    const uint32_t n = p.u32(pos);
    pos += 4;
    if (n > end - pos) {
      p.fail(field, "keyAndValueByteLength runs past the key/value data",
             "at most " + std::to_string(end - pos), n);
    }
    const char* kv = p.bytes().data() + pos;
    const void* nul = std::memchr(kv, '\0', n);
    if (nul == nullptr) p.fail(field, "key is not NUL-terminated");
    const size_t key_len = static_cast<const char*>(nul) - kv;
    if (key_len == 0) p.fail(field, "empty key");
    std::string key(kv, key_len);
    std::string value(kv + key_len + 1, n - key_len - 1);
    if (!value.empty() && value.back() == '\0') value.pop_back();
    if (!tex.key_values.empty() && !(tex.key_values.back().first < key)) {
      p.fail(field, "keys not sorted or repeated",
             "a key after '" + tex.key_values.back().first + "'", "'" + key + "'");
    }
    tex.key_values.emplace_back(std::move(key), std::move(value));
    pos += n;
    const size_t padded = align_up(pos, 4);
    if (padded > end) {
      p.fail(field, "padding runs past the key/value data",
             "kvdByteLength >= " + std::to_string(padded - at), length);
    }
    pos = padded;
  }
}

// Endpoint colour of a 5:6:5 word, each channel expanded to 8 bits by bit replication.
void expand565(uint32_t c, int rgb[3]) {
  const int r = (c >> 11) & 31, g = (c >> 5) & 63, b = c & 31;
  rgb[0] = (r << 3) | (r >> 2);
  rgb[1] = (g << 2) | (g >> 4);
  rgb[2] = (b << 3) | (b >> 2);
}

// c0 + floor(num * (c1 - c0) / 256): llvmpipe's fixed-point lerp (see lf/ktx2.hpp). The shift
// of a negative product floors, as the 16-bit logical shift and 8-bit wrap-around in gallivm do.
int lerp256(int c0, int c1, int num) { return c0 + ((num * (c1 - c0)) >> 8); }

// Colour half of a BC1/BC3 block. `four_colour_only`: BC3 ignores the c0 <= c1 mode switch.
void decode_colour(const uint8_t* block, bool four_colour_only, uint8_t rgba[64]) {
  const uint32_t c0 = block[0] | (block[1] << 8), c1 = block[2] | (block[3] << 8);
  const uint32_t indices =
      block[4] | (block[5] << 8) | (block[6] << 16) | (uint32_t(block[7]) << 24);
  int palette[4][4];
  expand565(c0, palette[0]);
  expand565(c1, palette[1]);
  palette[0][3] = palette[1][3] = palette[2][3] = palette[3][3] = 255;
  const bool four = four_colour_only || c0 > c1;
  for (int ch = 0; ch < 3; ++ch) {
    const int a = palette[0][ch], b = palette[1][ch];
    if (four) {
      palette[2][ch] = lerp256(a, b, 85);
      palette[3][ch] = lerp256(a, b, 170);
    } else {
      palette[2][ch] = (a + b + 1) >> 1;
      palette[3][ch] = 0;
    }
  }
  if (!four) palette[3][3] = 0;
  for (int t = 0; t < 16; ++t) {
    const int* c = palette[(indices >> (2 * t)) & 3];
    for (int ch = 0; ch < 4; ++ch) rgba[4 * t + ch] = uint8_t(c[ch]);
  }
}

}  // namespace

int vk_format(TextureFormat f) {
  switch (f) {
    case TextureFormat::Bc1Srgb:
      return 134;  // VK_FORMAT_BC1_RGBA_SRGB_BLOCK
    case TextureFormat::Bc3Srgb:
      return 138;  // VK_FORMAT_BC3_SRGB_BLOCK
    case TextureFormat::Rgba8Srgb:
      return 43;  // VK_FORMAT_R8G8B8A8_SRGB
    case TextureFormat::Rgba32F:
    case TextureFormat::Rgba16:
      break;  // not written to KTX2 files
  }
  internal_error(__FILE__, __LINE__, "unknown texture format");
}

size_t Ktx2Texture::layer_bytes() const {
  const size_t bs = size_t(block_size(format));
  return (size_t(width) / bs) * (size_t(height) / bs) * size_t(block_bytes(format));
}

namespace {

// Everything before the level data of a texture of `data_bytes` bytes of level data.
std::string encode_ktx2_header(const Ktx2Texture& tex, size_t data_bytes) {
  const int bs = block_size(tex.format);
  LF_CHECK(packable(tex.format), "KTX2 texture in a format lfedit does not write");
  LF_CHECK(tex.width > 0 && tex.height > 0 && tex.layers > 0, "KTX2 texture without texels");
  LF_CHECK(tex.width % bs == 0 && tex.height % bs == 0, "KTX2 size not block-aligned");
  LF_CHECK(uint32_t(tex.width) <= kMaxSide && uint32_t(tex.height) <= kMaxSide &&
               uint32_t(tex.layers) <= kMaxLayers,
           "KTX2 texture too large");
  LF_CHECK(data_bytes == tex.layer_bytes() * size_t(tex.layers),
           "KTX2 data size disagrees with format, size and layers");

  std::vector<std::pair<std::string, std::string>> kv = tex.key_values;
  const bool has_writer =
      std::any_of(kv.begin(), kv.end(), [](const auto& e) { return e.first == "KTXwriter"; });
  if (!has_writer) kv.emplace_back("KTXwriter", "lfedit");
  std::sort(kv.begin(), kv.end());
  for (size_t i = 0; i < kv.size(); ++i) {
    LF_CHECK(!kv[i].first.empty(), "KTX2 key/value with an empty key");
    LF_CHECK(
        kv[i].first.find('\0') == std::string::npos && kv[i].second.find('\0') == std::string::npos,
        "KTX2 key/value with a NUL inside");
    LF_CHECK(i == 0 || kv[i - 1].first != kv[i].first, "KTX2 key repeated: " + kv[i].first);
  }

  std::string out(reinterpret_cast<const char*>(kIdentifier), sizeof kIdentifier);
  put32(out, uint32_t(vk_format(tex.format)));
  put32(out, 1);  // typeSize: block-compressed and 8-bit formats need no byte swapping
  put32(out, uint32_t(tex.width));
  put32(out, uint32_t(tex.height));
  put32(out, 0);  // pixelDepth: 2D
  put32(out, uint32_t(tex.layers));
  put32(out, 1);                     // faceCount
  put32(out, 1);                     // levelCount
  put32(out, 0);                     // supercompressionScheme: none
  out.resize(kLevelIndexEnd, '\0');  // index and level index, filled in below

  // Data Format Descriptor: dfdTotalSize, then one basic descriptor block.
  const size_t dfd_at = out.size();
  const std::vector<DfdSample> samples = dfd_samples(tex.format);
  const uint32_t block_size_bytes = uint32_t(kDfdBlockHeader + kDfdSample * samples.size());
  put32(out, 4 + block_size_bytes);
  put32(out, 0);  // vendorId Khronos, descriptorType basic
  put32(out, kDfVersion13 | (block_size_bytes << 16));
  put32(out, dfd_model(tex.format) | (kPrimariesBt709 << 8) | (kTransferSrgb << 16) |
                 ((tex.alpha_premultiplied ? kFlagPremultiplied : 0) << 24));
  put32(out, uint32_t(bs - 1) * 0x0101u);         // texelBlockDimension0..3, each stored minus one
  put32(out, uint32_t(block_bytes(tex.format)));  // bytesPlane0; bytesPlane1..3 zero
  put32(out, 0);                                  // bytesPlane4..7
  for (const DfdSample& s : samples) {
    put32(out, s.bit_offset | (s.bit_length << 16) | (s.channel << 24));
    put32(out, 0);  // samplePosition0..3: the sample covers the whole block or texel
    put32(out, s.lower);
    put32(out, s.upper);
  }
  const size_t dfd_len = out.size() - dfd_at;

  // Key/value data: NUL-terminated key and value, each entry padded to 4 bytes.
  const size_t kvd_at = out.size();
  for (const auto& [key, value] : kv) {
    put32(out, uint32_t(key.size() + 1 + value.size() + 1));
    out += key;
    out.push_back('\0');
    out += value;
    out.push_back('\0');
    out.resize(align_up(out.size(), 4), '\0');
  }
  const size_t kvd_len = out.size() - kvd_at;

  out.resize(align_up(out.size(), level_alignment(tex.format)), '\0');
  const size_t level_at = out.size();

  set32(out, kHeaderEnd + 0, uint32_t(dfd_at));
  set32(out, kHeaderEnd + 4, uint32_t(dfd_len));
  set32(out, kHeaderEnd + 8, uint32_t(kvd_at));
  set32(out, kHeaderEnd + 12, uint32_t(kvd_len));
  set64(out, kHeaderEnd + 16, 0);  // sgdByteOffset
  set64(out, kHeaderEnd + 24, 0);  // sgdByteLength
  set64(out, kIndexEnd + 0, level_at);
  set64(out, kIndexEnd + 8, data_bytes);
  set64(out, kIndexEnd + 16, data_bytes);
  return out;
}

}  // namespace

std::string encode_ktx2(const Ktx2Texture& tex) {
  std::string out = encode_ktx2_header(tex, tex.data.size());
  out.append(reinterpret_cast<const char*>(tex.data.data()), tex.data.size());
  return out;
}

void write_ktx2(const std::filesystem::path& file, const Ktx2Texture& tex) {
  write_file_atomic(file, encode_ktx2(tex));
}

struct Ktx2Writer::Impl {
  explicit Impl(const std::filesystem::path& file) : out(file) {}
  Impl(const std::filesystem::path& file, const std::filesystem::path& temp) : out(file, temp) {}
  detail::AtomicFile out;
  size_t layer_bytes = 0;
  int layers = 0;
  bool finished = false;
};

Ktx2Writer::Ktx2Writer(const std::filesystem::path& file, const Ktx2Texture& tex)
    : Ktx2Writer(file, tex, detail::temp_sibling(file, /*keep_extension=*/true)) {}

Ktx2Writer::Ktx2Writer(const std::filesystem::path& file, const Ktx2Texture& tex,
                       const std::filesystem::path& temp) {
  LF_CHECK(tex.data.empty(), "Ktx2Writer: the texture's layers are written by write_layers");
  // Checked and encoded before the file exists: a bad texture creates nothing.
  const std::string header = encode_ktx2_header(tex, tex.layer_bytes() * size_t(tex.layers));
  impl_ = std::make_unique<Impl>(file, temp);
  impl_->layer_bytes = tex.layer_bytes();
  impl_->layers = tex.layers;
  impl_->out.write(header.data(), header.size());
}

Ktx2Writer::~Ktx2Writer() = default;

void Ktx2Writer::write_layers(const uint8_t* data, int count) {
  LF_CHECK(!impl_->finished && count >= 0 && layers_written_ + count <= impl_->layers,
           "Ktx2Writer: more layers than the texture has");
  impl_->out.write(data, impl_->layer_bytes * size_t(count));
  layers_written_ += count;
}

void Ktx2Writer::finish() {
  LF_CHECK(!impl_->finished && layers_written_ == impl_->layers,
           "Ktx2Writer::finish before every layer was written");
  impl_->out.commit();
  impl_->finished = true;
}

uint64_t Ktx2Writer::bytes_written() const { return impl_->out.bytes_written(); }

namespace {

// Checks everything of a file but its level data, which must lie in the file (`p.size()`) and end
// it; fills `tex` but for its data and returns where the level lies.
Level parse_header(const Parser& p, Ktx2Texture& tex) {
  if (p.size() < sizeof kIdentifier ||
      std::memcmp(p.bytes().data(), kIdentifier, sizeof kIdentifier) != 0) {
    p.fail("identifier", "not a KTX 2.0 file",
           "\\xABKTX 20\\xBB\\r\\n\\x1A\\n in the first 12 bytes",
           p.size() < sizeof kIdentifier ? "a file of " + std::to_string(p.size()) + " bytes"
                                         : std::string("other bytes"));
  }
  if (p.size() < kIndexEnd) {
    p.fail("header", "file too short", "at least " + std::to_string(kIndexEnd) + " bytes",
           p.size());
  }
  tex.format = format_of_vk(p, p.u32(12));
  const uint32_t type_size = p.u32(16), width = p.u32(20), height = p.u32(24);
  const uint32_t depth = p.u32(28), layers = p.u32(32), faces = p.u32(36);
  const uint32_t levels = p.u32(40), scheme = p.u32(44);
  if (type_size != 1) p.fail("typeSize", "wrong for an 8-bit or block format", 1, type_size);
  const uint32_t bs = uint32_t(block_size(tex.format));
  for (auto [field, v] : {std::pair{"pixelWidth", width}, std::pair{"pixelHeight", height}}) {
    if (v == 0 || v > kMaxSide) {
      p.fail(field, "out of range", "1 to " + std::to_string(kMaxSide), v);
    }
    if (v % bs != 0) {
      p.fail(field, std::string("not a whole number of ") + format_name(tex.format) + " blocks",
             "a multiple of " + std::to_string(bs), v);
    }
  }
  if (depth != 0) p.fail("pixelDepth", "lfedit textures are 2D arrays", 0, depth);
  if (layers > kMaxLayers) {
    p.fail("layerCount", "out of range", "0 to " + std::to_string(kMaxLayers), layers);
  }
  if (faces != 1) p.fail("faceCount", "lfedit textures are not cube maps", 1, faces);
  if (levels == 0) {
    p.fail("levelCount", "0 asks the loader to generate mipmaps; lfedit stores the one level", 1,
           levels);
  }
  if (levels != 1) p.fail("levelCount", "lfedit textures hold one mip level", 1, levels);
  if (scheme != 0) p.fail("supercompressionScheme", "supercompression is not supported", 0, scheme);
  tex.width = int(width);
  tex.height = int(height);
  tex.layers = layers == 0 ? 1 : int(layers);  // 0: a plain 2D texture, one layer

  const uint32_t dfd_at = p.u32(48), dfd_len = p.u32(52);
  const uint32_t kvd_at = p.u32(56), kvd_len = p.u32(60);
  const uint64_t sgd_len = p.u64(72);
  if (p.size() < kLevelIndexEnd) {
    p.fail("level index", "file too short", "at least " + std::to_string(kLevelIndexEnd) + " bytes",
           p.size());
  }
  const uint64_t level_at = p.u64(80), level_len = p.u64(88), level_raw = p.u64(96);

  p.check_region("dfdByteOffset", dfd_at, dfd_len, kLevelIndexEnd, 4);
  parse_dfd(p, dfd_at, dfd_len, tex.format, tex);
  uint64_t end = uint64_t(dfd_at) + dfd_len;
  if (kvd_len > 0) {
    p.check_region("kvdByteOffset", kvd_at, kvd_len, end, 4);
    parse_kvd(p, kvd_at, kvd_len, tex);
    end = uint64_t(kvd_at) + kvd_len;
  }
  if (sgd_len != 0) {
    p.fail("sgdByteLength", "supercompression global data without supercompression", 0, sgd_len);
  }
  const uint64_t want_len = uint64_t(tex.layer_bytes()) * uint64_t(tex.layers);
  if (level_len != want_len) {
    std::ostringstream what;
    what << "level size disagrees with its format (" << format_name(tex.format) << ", " << width
         << "x" << height << ", " << tex.layers << " layers)";
    p.fail("level 0 byteLength", what.str(), want_len, level_len);
  }
  // byteLength first, against the format: a corrupt byteLength is then named as such, and
  // uncompressedByteLength is compared with a byteLength known to be right.
  if (level_len != level_raw) {
    p.fail("level 0 uncompressedByteLength", "disagrees with byteLength", level_len, level_raw);
  }
  if (level_at >= end && level_at % level_alignment(tex.format) == 0 && level_at <= p.size() &&
      level_len > p.size() - level_at) {
    // The file is cut short inside its level data: say so in so many words.
    p.fail("level 0", "the file is truncated: it ends inside the level data",
           std::to_string(level_at + level_len) + " bytes (byteOffset " + std::to_string(level_at) +
               " + byteLength " + std::to_string(level_len) + ")",
           std::to_string(p.size()) + " bytes");
  }
  p.check_region("level 0 byteOffset", level_at, level_len, end, level_alignment(tex.format));
  if (level_at + level_len != p.size()) {
    p.fail("level 0", "bytes after the level data",
           "the file to end at " + std::to_string(level_at + level_len),
           std::to_string(p.size()) + " bytes");
  }
  return Level{level_at, level_len};
}

// read() until `n` bytes are in or the file ends; the bytes read.
size_t pread_full(int fd, uint8_t* out, size_t n, uint64_t offset, const std::string& name) {
  size_t got = 0;
  while (got < n) {
    const ssize_t r = ::pread(fd, out + got, n - got, off_t(offset + got));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw Error(name + ": cannot read: " + std::strerror(errno));
    if (r == 0) break;
    got += size_t(r);
  }
  return got;
}

}  // namespace

Ktx2Texture parse_ktx2(const std::string& bytes, const std::string& name_for_errors) {
  const Parser p(bytes, bytes.size(), name_for_errors);
  Ktx2Texture tex;
  const Level level = parse_header(p, tex);
  tex.data.assign(bytes.begin() + std::ptrdiff_t(level.offset),
                  bytes.begin() + std::ptrdiff_t(level.offset + level.length));
  return tex;
}

Ktx2File::Ktx2File(const std::filesystem::path& file) : name_(file.string()) {
  fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw Error(name_ + ": cannot open: " + std::strerror(errno));
  try {
    struct stat st {};
    if (::fstat(fd_, &st) != 0) throw Error(name_ + ": cannot stat: " + std::strerror(errno));
    if (!S_ISREG(st.st_mode)) throw Error(name_ + ": not a regular file");
    file_bytes_ = uint64_t(st.st_size);
    // The fixed part first, then everything up to the level data (or the sections' ends, should
    // the level index put it before them: parse_header says what is wrong with that), never past
    // the end of the file.
    std::string head(size_t(std::min<uint64_t>(file_bytes_, kLevelIndexEnd)), '\0');
    const auto read_head = [&](size_t from) {
      const size_t got = pread_full(fd_, reinterpret_cast<uint8_t*>(head.data()) + from,
                                    head.size() - from, from, name_);
      bytes_read_ += got;
      if (got != head.size() - from) throw Error(name_ + ": the file shrank while being read");
    };
    read_head(0);
    if (head.size() == kLevelIndexEnd) {
      const Parser fixed(head, file_bytes_, name_);
      uint64_t want = kLevelIndexEnd;
      want = std::max(want, uint64_t(fixed.u32(48)) + fixed.u32(52));  // DFD end
      want = std::max(want, uint64_t(fixed.u32(56)) + fixed.u32(60));  // key/value data end
      want = std::max(want, fixed.u64(80));                            // level 0's byteOffset
      want = std::min(want, file_bytes_);
      head.resize(size_t(want));
      read_head(kLevelIndexEnd);
    }
    const Parser p(head, file_bytes_, name_);
    const Level level = parse_header(p, tex_);
    level_offset_ = level.offset;
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

Ktx2File::~Ktx2File() {
  if (fd_ >= 0) ::close(fd_);
}

void Ktx2File::read_layers(int first, int count, uint8_t* out) const {
  LF_CHECK(first >= 0 && count >= 0 && first + count <= tex_.layers, "KTX2 layer out of range");
  const uint64_t layer = tex_.layer_bytes();
  const uint64_t at = level_offset_ + uint64_t(first) * layer;
  const size_t n = size_t(uint64_t(count) * layer);
  const size_t got = pread_full(fd_, out, n, at, name_);
  bytes_read_ += got;
  if (got != n) {
    // The length was checked when the file was opened: it has been cut since.
    std::ostringstream s;
    s << name_ << ": KTX2 layer " << first + int(got / layer)
      << ": the file ends inside the layer (it was truncated after it was opened: expected "
      << at + n << " bytes, found " << at + got << ")";
    throw Error(s.str());
  }
}

std::vector<uint8_t> Ktx2File::read_layer(int layer) const {
  std::vector<uint8_t> out(tex_.layer_bytes());
  read_layers(layer, 1, out.data());
  return out;
}

Ktx2Texture read_ktx2(const std::filesystem::path& file) {
  const Ktx2File in(file);
  Ktx2Texture tex = in.texture();
  tex.data.resize(tex.layer_bytes() * size_t(tex.layers));
  in.read_layers(0, tex.layers, tex.data.data());
  return tex;
}

void decode_bc1_block(const uint8_t block[8], uint8_t rgba[64]) {
  decode_colour(block, /*four_colour_only=*/false, rgba);
}

void decode_bc3_block(const uint8_t block[16], uint8_t rgba[64]) {
  decode_colour(block + 8, /*four_colour_only=*/true, rgba);
  const int a0 = block[0], a1 = block[1];
  uint64_t codes = 0;
  for (int i = 7; i >= 2; --i) codes = (codes << 8) | block[i];
  int alpha[8];
  alpha[0] = a0;
  alpha[1] = a1;
  for (int code = 2; code < 8; ++code) {
    // Weights in 1/256 as llvmpipe computes them: 255*64/7 and 255*64/5 in 1/64 steps.
    const int w = a0 > a1 ? (2331 * (code - 1)) >> 6 : 51 * (code - 1);
    alpha[code] = a0 + ((w * (a1 - a0)) >> 8);
  }
  if (a0 <= a1) {
    alpha[6] = 0;
    alpha[7] = 255;
  }
  for (int t = 0; t < 16; ++t) rgba[4 * t + 3] = uint8_t(alpha[(codes >> (3 * t)) & 7]);
}

std::vector<uint8_t> decode_layer(const Ktx2Texture& tex, int layer) {
  LF_CHECK(layer >= 0 && layer < tex.layers, "KTX2 layer out of range");
  const size_t layer_bytes = tex.layer_bytes();
  LF_CHECK(tex.data.size() == layer_bytes * size_t(tex.layers), "KTX2 data size disagrees");
  return decode_layer_data(tex.format, tex.width, tex.height,
                           tex.data.data() + layer_bytes * size_t(layer), layer_bytes);
}

std::vector<uint8_t> decode_layer_data(TextureFormat format, int width, int height,
                                       const uint8_t* src, size_t layer_bytes) {
  LF_CHECK(packable(format), "KTX2 texture in a format lfedit does not read");
  const int bs = block_size(format);
  LF_CHECK(
      width > 0 && height > 0 && width % bs == 0 && height % bs == 0 &&
          layer_bytes == size_t(width / bs) * size_t(height / bs) * size_t(block_bytes(format)),
      "KTX2 layer size disagrees with its format and size");
  if (format == TextureFormat::Rgba8Srgb) return std::vector<uint8_t>(src, src + layer_bytes);
  std::vector<uint8_t> out(size_t(width) * size_t(height) * 4);
  const int bw = width / 4, bh = height / 4, bb = block_bytes(format);
  uint8_t texels[64];
  for (int by = 0; by < bh; ++by) {
    for (int bx = 0; bx < bw; ++bx) {
      const uint8_t* block = src + (size_t(by) * bw + bx) * bb;
      if (format == TextureFormat::Bc1Srgb) {
        decode_bc1_block(block, texels);
      } else {
        decode_bc3_block(block, texels);
      }
      for (int y = 0; y < 4; ++y) {
        std::memcpy(&out[((size_t(by) * 4 + y) * width + size_t(bx) * 4) * 4], &texels[y * 16], 16);
      }
    }
  }
  return out;
}

}  // namespace lf
