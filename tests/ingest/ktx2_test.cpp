// KTX 2.0 files and S3TC decoding: write -> read round trips for every format, every written file
// checked by an independent reader written here from the KTX 2.0 and Khronos Data Format
// specifications, BC1/BC3 blocks against texels computed by hand, and bad files (every prefix
// of a file, each broken field, random corruption) failing with lf::Error.
#include "lf/ktx2.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <random>

#include "lf/error.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

// ---- an independent reader: fixed offsets and numbers straight from the specifications ----

uint32_t le32(const std::string& b, size_t at) {
  EXPECT_LE(at + 4, b.size());
  if (at + 4 > b.size()) return 0;
  return uint32_t(uint8_t(b[at])) | uint32_t(uint8_t(b[at + 1])) << 8 |
         uint32_t(uint8_t(b[at + 2])) << 16 | uint32_t(uint8_t(b[at + 3])) << 24;
}
uint64_t le64(const std::string& b, size_t at) {
  return le32(b, at) | uint64_t(le32(b, at + 4)) << 32;
}

struct Expected {
  uint32_t vk_format;              // the Vulkan registry's number
  uint32_t model;                  // KHR_DF_MODEL_*
  uint32_t block;                  // texels per block side
  uint32_t bytes;                  // bytes per block (texel for RGBA8)
  std::vector<uint32_t> channels;  // channelType byte of each DFD sample, qualifiers included
  uint32_t bits;                   // bitLength + 1 of each sample
};

Expected expected_for(TextureFormat f) {
  switch (f) {
    case TextureFormat::Bc1Srgb:
      return {134, 128, 4, 8, {0x01}, 64};
    case TextureFormat::Bc3Srgb:
      return {138, 130, 4, 16, {0x1F, 0x00}, 64};
    case TextureFormat::Rgba8Srgb:
      return {43, 1, 1, 4, {0x00, 0x01, 0x02, 0x1F}, 8};
    case TextureFormat::Rgba32F:
    case TextureFormat::Rgba16:
      break;  // never in a KTX2 file
  }
  return {};
}

// Checks every field of `file` against what `tex` says it holds.
void check_file_independently(const std::string& file, const Ktx2Texture& tex) {
  const Expected want = expected_for(tex.format);
  const uint8_t id[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
  ASSERT_GE(file.size(), 104u);
  EXPECT_EQ(std::memcmp(file.data(), id, 12), 0);
  EXPECT_EQ(le32(file, 12), want.vk_format);
  EXPECT_EQ(le32(file, 16), 1u);  // typeSize
  EXPECT_EQ(le32(file, 20), uint32_t(tex.width));
  EXPECT_EQ(le32(file, 24), uint32_t(tex.height));
  EXPECT_EQ(le32(file, 28), 0u);  // pixelDepth
  EXPECT_EQ(le32(file, 32), uint32_t(tex.layers));
  EXPECT_EQ(le32(file, 36), 1u);  // faceCount
  EXPECT_EQ(le32(file, 40), 1u);  // levelCount
  EXPECT_EQ(le32(file, 44), 0u);  // supercompressionScheme
  const uint32_t dfd_at = le32(file, 48), dfd_len = le32(file, 52);
  const uint32_t kvd_at = le32(file, 56), kvd_len = le32(file, 60);
  EXPECT_EQ(le64(file, 64), 0u);  // sgd
  EXPECT_EQ(le64(file, 72), 0u);
  const uint64_t level_at = le64(file, 80), level_len = le64(file, 88);
  EXPECT_EQ(le64(file, 96), level_len);

  // DFD right after the level index, one basic block.
  EXPECT_EQ(dfd_at, 104u);
  const size_t samples = want.channels.size();
  ASSERT_EQ(dfd_len, 4 + 24 + 16 * samples);
  ASSERT_LE(dfd_at + dfd_len, file.size());
  EXPECT_EQ(le32(file, dfd_at), dfd_len);
  EXPECT_EQ(le32(file, dfd_at + 4), 0u);  // Khronos, basic
  EXPECT_EQ(le32(file, dfd_at + 8), 2u | uint32_t(24 + 16 * samples) << 16);
  const uint32_t model_word = le32(file, dfd_at + 12);
  EXPECT_EQ(model_word & 0xFF, want.model);
  EXPECT_EQ((model_word >> 8) & 0xFF, 1u);   // BT.709
  EXPECT_EQ((model_word >> 16) & 0xFF, 2u);  // sRGB
  EXPECT_EQ(model_word >> 24, tex.alpha_premultiplied ? 1u : 0u);
  const uint32_t dims = le32(file, dfd_at + 16);
  EXPECT_EQ(dims & 0xFF, want.block - 1);
  EXPECT_EQ((dims >> 8) & 0xFF, want.block - 1);
  EXPECT_EQ(dims >> 16, 0u);
  EXPECT_EQ(le32(file, dfd_at + 20), want.bytes);
  EXPECT_EQ(le32(file, dfd_at + 24), 0u);
  for (size_t s = 0; s < samples; ++s) {
    const size_t at = dfd_at + 28 + 16 * s;
    const uint32_t w0 = le32(file, at);
    EXPECT_EQ(w0 & 0xFFFF, s * want.bits) << "sample " << s;
    EXPECT_EQ((w0 >> 16) & 0xFF, want.bits - 1) << "sample " << s;
    EXPECT_EQ(w0 >> 24, want.channels[s]) << "sample " << s;
    EXPECT_EQ(le32(file, at + 4), 0u);
    EXPECT_EQ(le32(file, at + 8), 0u);
    EXPECT_EQ(le32(file, at + 12), want.bits == 8 ? 255u : 0xFFFFFFFFu);
  }

  // Key/value data: sorted, NUL-terminated, 4-byte padded, KTXwriter present.
  EXPECT_EQ(kvd_at, dfd_at + dfd_len);
  std::map<std::string, std::string> kv;
  std::string last;
  for (size_t pos = kvd_at; pos < kvd_at + kvd_len;) {
    const uint32_t n = le32(file, pos);
    ASSERT_LE(pos + 4 + n, kvd_at + kvd_len);
    const std::string entry = file.substr(pos + 4, n);
    const size_t nul = entry.find('\0');
    ASSERT_NE(nul, std::string::npos);
    ASSERT_EQ(entry.back(), '\0');
    const std::string key = entry.substr(0, nul);
    EXPECT_LT(last, key);
    last = key;
    kv[key] = entry.substr(nul + 1, n - nul - 2);
    pos += 4 + n;
    pos = (pos + 3) / 4 * 4;
  }
  EXPECT_EQ((kvd_len % 4), 0u);
  EXPECT_EQ(kv.count("KTXwriter"), 1u);
  for (const auto& [key, value] : tex.key_values) EXPECT_EQ(kv[key], value) << key;

  // Level data: aligned to lcm(block bytes, 4), the exact size, the bytes given, then the end.
  const uint64_t align = want.bytes == 8 ? 8 : want.bytes == 16 ? 16 : 4;
  EXPECT_EQ(level_at % align, 0u);
  EXPECT_GE(level_at, uint64_t(kvd_at) + kvd_len);
  const uint64_t blocks = uint64_t(tex.width / want.block) * (tex.height / want.block);
  EXPECT_EQ(level_len, blocks * want.bytes * tex.layers);
  EXPECT_EQ(level_at + level_len, file.size());
  ASSERT_EQ(level_len, tex.data.size());
  EXPECT_EQ(std::memcmp(file.data() + level_at, tex.data.data(), tex.data.size()), 0);
}

Ktx2Texture make_texture(TextureFormat f, int w, int h, int layers, uint32_t seed) {
  Ktx2Texture tex;
  tex.format = f;
  tex.width = w;
  tex.height = h;
  tex.layers = layers;
  tex.data.resize(tex.layer_bytes() * layers);
  std::mt19937 rng(seed);
  for (uint8_t& b : tex.data) b = uint8_t(rng());
  return tex;
}

std::string read_all(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(Ktx2Format, NumbersAndNames) {
  EXPECT_EQ(vk_format(TextureFormat::Bc1Srgb), 134);
  EXPECT_EQ(vk_format(TextureFormat::Bc3Srgb), 138);
  EXPECT_EQ(vk_format(TextureFormat::Rgba8Srgb), 43);
  EXPECT_STREQ(format_name(TextureFormat::Bc1Srgb), "bc1");
  EXPECT_STREQ(format_name(TextureFormat::Bc3Srgb), "bc3");
  EXPECT_STREQ(format_name(TextureFormat::Rgba8Srgb), "rgba8");
  EXPECT_EQ(block_bytes(TextureFormat::Bc1Srgb), 8);
  EXPECT_EQ(block_bytes(TextureFormat::Bc3Srgb), 16);
  EXPECT_EQ(block_bytes(TextureFormat::Rgba8Srgb), 4);
  Ktx2Texture t = make_texture(TextureFormat::Bc3Srgb, 8, 12, 1, 0);
  EXPECT_EQ(t.layer_bytes(), 2u * 3u * 16u);
}

TEST(Ktx2, RoundTripEveryFormatAndLayerCount) {
  const fs::path dir = scratch_dir();
  uint32_t seed = 1;
  for (TextureFormat f :
       {TextureFormat::Bc1Srgb, TextureFormat::Bc3Srgb, TextureFormat::Rgba8Srgb}) {
    for (int layers : {1, 5}) {
      for (bool premultiplied : {false, true}) {
        SCOPED_TRACE(std::string(format_name(f)) + " layers " + std::to_string(layers));
        Ktx2Texture tex = make_texture(f, 12, 8, layers, seed++);
        tex.alpha_premultiplied = premultiplied;
        tex.key_values = {{"lfedit.lightfield", "{\"version\": 1, \"rows\": 9}"},
                          {"a.odd", "x"},  // sorts between KTXwriter and lfedit.*: 'K' < 'a' < 'l'
                          {"lfedit.empty", ""}};
        const fs::path file = dir / (std::string(format_name(f)) + std::to_string(seed) + ".ktx2");
        write_ktx2(file, tex);
        const std::string bytes = read_all(file);
        check_file_independently(bytes, tex);

        const Ktx2Texture back = read_ktx2(file);
        EXPECT_EQ(back.format, f);
        EXPECT_EQ(back.width, 12);
        EXPECT_EQ(back.height, 8);
        EXPECT_EQ(back.layers, layers);
        EXPECT_EQ(back.alpha_premultiplied, premultiplied);
        EXPECT_EQ(back.data, tex.data);
        auto kv = tex.key_values;
        kv.emplace_back("KTXwriter", "lfedit");
        std::sort(kv.begin(), kv.end());
        EXPECT_EQ(back.key_values, kv);

        // Writing what was read gives the same bytes (KTXwriter is kept, not added twice).
        EXPECT_EQ(encode_ktx2(back), bytes);
      }
    }
  }
}

TEST(Ktx2, LayerCountZeroIsOneLayer) {
  // KTX 2.0 writes 0 for a texture that is not an array; lfedit reads it as one layer.
  Ktx2Texture tex = make_texture(TextureFormat::Bc3Srgb, 4, 8, 1, 9);
  std::string bytes = encode_ktx2(tex);
  for (int i = 0; i < 4; ++i) bytes[32 + i] = 0;
  const Ktx2Texture back = parse_ktx2(bytes, "plain.ktx2");
  EXPECT_EQ(back.layers, 1);
  EXPECT_EQ(back.data, tex.data);
}

TEST(Ktx2, MissingFileIsAnError) {
  const std::string msg = error_of([] { read_ktx2(scratch_dir() / "none.ktx2"); });
  EXPECT_NE(msg.find("none.ktx2"), std::string::npos) << msg;
}

// ---- BC1/BC3 blocks against texels worked out by hand ----

// A block's 2-bit indices with every row reading 0, 1, 2, 3 left to right.
constexpr uint8_t kRowsOf0123 = 0b11100100;

void expect_texel(const uint8_t* rgba, int t, int r, int g, int b, int a) {
  EXPECT_EQ(rgba[4 * t + 0], r) << "texel " << t;
  EXPECT_EQ(rgba[4 * t + 1], g) << "texel " << t;
  EXPECT_EQ(rgba[4 * t + 2], b) << "texel " << t;
  EXPECT_EQ(rgba[4 * t + 3], a) << "texel " << t;
}

TEST(Bc1, FourColourMode) {
  // c0 = 0xF800 (pure red, 31 -> 255), c1 = 0x001F (pure blue); c0 > c1: four colours.
  //   c2 = c0 + floor(85 * (c1 - c0) / 256): r 255 + floor(-21675/256 = -84.7) = 170,
  //        b 0 + floor(21675/256 = 84.7) = 84
  //   c3 = c0 + floor(170 * (c1 - c0) / 256): r 255 - 170 = 85, b floor(169.3) = 169
  const uint8_t block[8] = {0x00,        0xF8,        0x1F,        0x00,
                            kRowsOf0123, kRowsOf0123, kRowsOf0123, kRowsOf0123};
  uint8_t rgba[64];
  decode_bc1_block(block, rgba);
  for (int row = 0; row < 4; ++row) {
    expect_texel(rgba, 4 * row + 0, 255, 0, 0, 255);
    expect_texel(rgba, 4 * row + 1, 0, 0, 255, 255);
    expect_texel(rgba, 4 * row + 2, 170, 0, 84, 255);
    expect_texel(rgba, 4 * row + 3, 85, 0, 169, 255);
  }
}

TEST(Bc1, EndpointExpansionByBitReplication) {
  // c0 = 0x8410: r 16 -> 16<<3 | 16>>2 = 132, g 32 -> 32<<2 | 32>>4 = 130, b 16 -> 132.
  // c1 = 0x0020: g 1 -> 1<<2 | 1>>4 = 4. Green interpolates 130 -> 4:
  //   c2 = 130 + floor(85 * -126 / 256 = -41.8) = 88; c3 = 130 + floor(-83.7) = 46.
  //   r, b 132 -> 0: c2 = 132 + floor(-43.8) = 88; c3 = 132 + floor(-87.7) = 44.
  const uint8_t block[8] = {0x10, 0x84, 0x20, 0x00, kRowsOf0123, 0, 0, 0};
  uint8_t rgba[64];
  decode_bc1_block(block, rgba);
  expect_texel(rgba, 0, 132, 130, 132, 255);
  expect_texel(rgba, 1, 0, 4, 0, 255);
  expect_texel(rgba, 2, 88, 88, 88, 255);
  expect_texel(rgba, 3, 44, 46, 44, 255);
  expect_texel(rgba, 4, 132, 130, 132, 255);  // second row: all index 0
}

TEST(Bc1, ThreeColourModeWithTransparentBlack) {
  // c0 = 0x001F (blue) <= c1 = 0xF800 (red): three colours and transparent black.
  //   c2 = (c0 + c1 + 1) / 2 per channel: r (0 + 255 + 1) / 2 = 128, b 128.
  const uint8_t block[8] = {0x1F,        0x00,        0x00,        0xF8,
                            kRowsOf0123, kRowsOf0123, kRowsOf0123, kRowsOf0123};
  uint8_t rgba[64];
  decode_bc1_block(block, rgba);
  for (int row = 0; row < 4; ++row) {
    expect_texel(rgba, 4 * row + 0, 0, 0, 255, 255);
    expect_texel(rgba, 4 * row + 1, 255, 0, 0, 255);
    expect_texel(rgba, 4 * row + 2, 128, 0, 128, 255);
    expect_texel(rgba, 4 * row + 3, 0, 0, 0, 0);
  }
  // Equal endpoints are the three-colour mode too: index 3 stays transparent.
  const uint8_t equal[8] = {0xE0, 0x07, 0xE0, 0x07, 0xFF, 0, 0, 0};
  decode_bc1_block(equal, rgba);
  expect_texel(rgba, 0, 0, 0, 0, 0);
  expect_texel(rgba, 4, 0, 255, 0, 255);
}

// A BC3 alpha block: a0, a1 and the 3-bit code of each texel.
void alpha_block(uint8_t a0, uint8_t a1, const int codes[16], uint8_t out[8]) {
  out[0] = a0;
  out[1] = a1;
  uint64_t bits = 0;
  for (int t = 0; t < 16; ++t) bits |= uint64_t(codes[t]) << (3 * t);
  for (int i = 0; i < 6; ++i) out[2 + i] = uint8_t(bits >> (8 * i));
}

TEST(Bc3, EightValueAlpha) {
  // a0 = 255 > a1 = 0: codes 2..7 are a0 + floor((a1 - a0) * w / 256) with
  // w = floor(2331 * (code - 1) / 64) = 36, 72, 109, 145, 182, 218:
  //   255 + floor(-9180/256 = -35.9) = 219, 255 - 72 (-71.7) = 183, 255 - 109 (-108.6) = 146,
  //   255 - 145 (-144.4) = 110, 255 - 182 (-181.3) = 73, 255 - 218 (-217.2) = 37.
  const int codes[16] = {0, 1, 2, 3, 4, 5, 6, 7, 7, 6, 5, 4, 3, 2, 1, 0};
  const int want[8] = {255, 0, 219, 183, 146, 110, 73, 37};
  uint8_t block[16];
  alpha_block(255, 0, codes, block);
  // Colour: c0 = 0x001F <= c1 = 0xF800, which BC3 still reads as four colours:
  //   c2 = (0 + floor(85*255/256) = 84, 0, 255 + floor(-84.7) = 170), c3 = (169, 0, 85).
  const uint8_t colour[8] = {0x1F,        0x00,        0x00,        0xF8,
                             kRowsOf0123, kRowsOf0123, kRowsOf0123, kRowsOf0123};
  std::memcpy(block + 8, colour, 8);
  uint8_t rgba[64];
  decode_bc3_block(block, rgba);
  const int rgb[4][3] = {{0, 0, 255}, {255, 0, 0}, {84, 0, 170}, {169, 0, 85}};
  for (int t = 0; t < 16; ++t) {
    expect_texel(rgba, t, rgb[t % 4][0], rgb[t % 4][1], rgb[t % 4][2], want[codes[t]]);
  }
}

TEST(Bc3, SixValueAlphaWithZeroAndOne) {
  // a0 = 0 <= a1 = 255: codes 2..5 with w = 51 * (code - 1): floor(51*255/256 = 50.8) = 50,
  // 101 (101.6), 152 (152.4), 203 (203.2); code 6 is 0 and code 7 is 255.
  const int codes[16] = {0, 1, 2, 3, 4, 5, 6, 7, 7, 6, 5, 4, 3, 2, 1, 0};
  const int want[8] = {0, 255, 50, 101, 152, 203, 0, 255};
  uint8_t block[16] = {};
  alpha_block(0, 255, codes, block);
  uint8_t rgba[64];
  decode_bc3_block(block, rgba);
  for (int t = 0; t < 16; ++t) EXPECT_EQ(rgba[4 * t + 3], want[codes[t]]) << "texel " << t;
  // a0 = 40, a1 = 90: code 2 = 40 + floor(50 * 51 / 256 = 9.96) = 49.
  alpha_block(40, 90, codes, block);
  decode_bc3_block(block, rgba);
  EXPECT_EQ(rgba[4 * 2 + 3], 49);
  EXPECT_EQ(rgba[4 * 6 + 3], 0);
  EXPECT_EQ(rgba[4 * 7 + 3], 255);
}

TEST(DecodeLayer, PlacesBlocksAndLayers) {
  // 8x4 BC1, two layers: layer 1's second block is solid red (c0 = c1 = 0xF800, index 0).
  Ktx2Texture tex = make_texture(TextureFormat::Bc1Srgb, 8, 4, 2, 3);
  const uint8_t red[8] = {0x00, 0xF8, 0x00, 0xF8, 0, 0, 0, 0};
  std::memcpy(tex.data.data() + tex.layer_bytes() + 8, red, 8);
  const std::vector<uint8_t> texels = decode_layer(tex, 1);
  ASSERT_EQ(texels.size(), 8u * 4u * 4u);
  for (int y = 0; y < 4; ++y) {
    for (int x = 4; x < 8; ++x) {
      expect_texel(&texels[(y * 8 + x) * 4], 0, 255, 0, 0, 255);
    }
  }
  uint8_t first[64];
  decode_bc1_block(tex.data.data() + tex.layer_bytes(), first);
  for (int y = 0; y < 4; ++y) {
    EXPECT_EQ(std::memcmp(&texels[y * 8 * 4], &first[y * 16], 16), 0) << "row " << y;
  }
  Ktx2Texture plain = make_texture(TextureFormat::Rgba8Srgb, 3, 2, 2, 4);
  const std::vector<uint8_t> second = decode_layer(plain, 1);
  EXPECT_EQ(second, std::vector<uint8_t>(plain.data.begin() + 24, plain.data.end()));
}

// ---- bad files ----

class Ktx2Bad : public ::testing::Test {
 protected:
  void SetUp() override {
    Ktx2Texture tex = make_texture(TextureFormat::Bc1Srgb, 8, 4, 2, 7);
    tex.key_values = {{"lfedit.lightfield", "{}"}};
    good_ = encode_ktx2(tex);
  }
  static void put32(std::string& b, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = char(v >> (8 * i));
  }
  static void put64(std::string& b, size_t at, uint64_t v) {
    put32(b, at, uint32_t(v));
    put32(b, at + 4, uint32_t(v >> 32));
  }
  std::string error_for(const std::string& bytes) {
    return error_of([&] { parse_ktx2(bytes, "bad.ktx2"); });
  }
  void expect_error(const std::string& bytes, const std::string& part) {
    const std::string msg = error_for(bytes);
    EXPECT_EQ(msg.rfind("bad.ktx2: KTX2 ", 0), 0u) << msg;
    EXPECT_NE(msg.find(part), std::string::npos) << msg;
  }
  std::string good_;
};

TEST_F(Ktx2Bad, TheGoodFileParses) { EXPECT_EQ(parse_ktx2(good_, "good").layers, 2); }

TEST_F(Ktx2Bad, EveryPrefixIsAnError) {
  for (size_t n = 0; n < good_.size(); ++n) {
    try {
      parse_ktx2(good_.substr(0, n), "cut.ktx2");
      ADD_FAILURE() << "a prefix of " << n << " bytes parsed";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cut.ktx2: KTX2 ", 0), 0u) << e.what();
    }
  }
}

TEST_F(Ktx2Bad, Identifier) {
  std::string b = good_;
  b[5] = '1';  // "KTX 10"
  expect_error(b, "identifier");
}

TEST_F(Ktx2Bad, UnsupportedVkFormat) {
  std::string b = good_;
  put32(b, 12, 37);  // R8G8B8A8_UNORM: lfedit stores sRGB
  expect_error(b, "vkFormat: unsupported format (expected 134");
  put32(b, 12, 132);  // BC1_RGB_SRGB
  expect_error(b, "found 132)");
}

TEST_F(Ktx2Bad, HeaderFields) {
  auto with = [&](size_t at, uint32_t v) {
    std::string b = good_;
    put32(b, at, v);
    return b;
  };
  expect_error(with(16, 4), "typeSize");
  expect_error(with(20, 0), "pixelWidth");
  expect_error(with(20, 6), "pixelWidth: not a whole number of bc1 blocks");
  expect_error(with(24, 0xFFFFFFFF), "pixelHeight: out of range");
  expect_error(with(28, 1), "pixelDepth");
  expect_error(with(36, 6), "faceCount");
  expect_error(with(40, 0), "levelCount: 0 asks the loader to generate mipmaps");
  expect_error(with(40, 2), "levelCount");
  expect_error(with(44, 1), "supercompressionScheme");
  expect_error(with(32, 3), "level size disagrees with its format");
}

TEST_F(Ktx2Bad, LevelSizeDisagreesWithFormat) {
  // A level one block short, with the file cut to match: only the format can tell.
  std::string b = good_.substr(0, good_.size() - 8);
  const uint64_t len = le64(good_, 88) - 8;
  put64(b, 88, len);
  put64(b, 96, len);
  expect_error(b, "level 0 byteLength: level size disagrees with its format");
  std::string c = good_;
  put64(c, 96, len);
  expect_error(c, "uncompressedByteLength");
}

TEST_F(Ktx2Bad, OffsetsPastTheEnd) {
  std::string b = good_;
  put32(b, 48, uint32_t(good_.size()) + 100);
  expect_error(b, "dfdByteOffset");
  b = good_;
  put32(b, 60, 0xFFFFFFF0);
  expect_error(b, "kvdByteOffset: section runs past the end");
  b = good_;
  put64(b, 80, 0xFFFFFFFFFFFFFFF8ull);  // would wrap around with unchecked arithmetic
  expect_error(b, "level 0 byteOffset: section runs past the end");
  b = good_;
  put64(b, 80, 104);  // level data on top of the DFD
  expect_error(b, "overlaps");
  b = good_;
  put64(b, 72, 16);
  expect_error(b, "sgdByteLength");
  b = good_ + std::string(8, '\0');
  expect_error(b, "bytes after the level data");
}

TEST_F(Ktx2Bad, DfdDisagreesWithVkFormat) {
  const size_t dfd = le32(good_, 48);
  std::string b = good_;
  b[dfd + 4 + 8] = char(130);  // BC3's colour model in a BC1 file
  expect_error(b, "DFD colorModel: disagrees with vkFormat 134 (expected 128, found 130)");
  b = good_;
  b[dfd + 4 + 10] = 1;  // linear transfer
  expect_error(b, "DFD transferFunction");
  b = good_;
  b[dfd + 4 + 12] = 7;  // 8x4 blocks
  expect_error(b, "DFD texelBlockDimension");
  b = good_;
  b[dfd + 4 + 16] = 16;
  expect_error(b, "DFD bytesPlane");
  b = good_;
  b[dfd + 4 + 24 + 3] = 0;  // BC1 colour-only channel in a BC1-with-alpha file
  expect_error(b, "DFD sample 0");
  b = good_;
  put32(b, dfd, 40);
  expect_error(b, "dfdTotalSize");
}

TEST_F(Ktx2Bad, KeyValueData) {
  const size_t kvd = le32(good_, 56);
  std::string b = good_;
  put32(b, kvd, 0xFFFF);
  expect_error(b, "key/value entry 0: keyAndValueByteLength runs past");
  // The first entry is "KTXwriter\0lfedit\0"; without its NULs the key never ends.
  b = good_;
  std::replace(b.begin() + kvd + 4, b.begin() + kvd + 4 + 17, '\0', 'x');
  expect_error(b, "key is not NUL-terminated");
  // Swapping the first letters of the keys ("KTXwriter" < "lfedit...") unsorts them.
  b = good_;
  std::swap(b[kvd + 4], b[kvd + 4 + 20 + 4]);
  expect_error(b, "not sorted");
}

TEST_F(Ktx2Bad, RandomCorruptionNeverEscapesAsAnythingButError) {
  std::mt19937 rng(11);
  const size_t head = le64(good_, 80);  // everything before the texel data
  int parsed = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::string b = good_;
    const int flips = 1 + int(rng() % 4);
    for (int i = 0; i < flips; ++i) b[rng() % head] = char(rng());
    if (rng() % 4 == 0) b.resize(rng() % b.size());
    try {
      parse_ktx2(b, "fuzz.ktx2");
      ++parsed;
    } catch (const Error&) {
    }
  }
  // Most corruptions are caught; some (inside key/value text) are harmless and parse.
  EXPECT_LT(parsed, 4000);
}

// Ktx2File reads the part before the level data and then single layers; on any file it must
// agree with the whole-file parser: the same error, or the same fields and the same layers.
TEST_F(Ktx2Bad, TheFileReaderAgreesWithTheParserOnCorruptAndCutFiles) {
  std::mt19937 rng(5);
  const size_t head = le64(good_, 80);
  const std::filesystem::path file = scratch_dir() / "f.ktx2";
  const std::string name = file.string();
  int errors = 0;
  for (int trial = 0; trial < 600; ++trial) {
    std::string b = good_;
    if (trial % 3 != 0) {
      const int flips = 1 + int(rng() % 3);
      for (int i = 0; i < flips; ++i) b[rng() % head] = char(rng());
    }
    if (trial % 3 != 1) b.resize(rng() % (b.size() + 1));
    { std::ofstream(file, std::ios::binary) << b; }
    std::string parse_error, file_error;
    Ktx2Texture parsed;
    try {
      parsed = parse_ktx2(b, name);
    } catch (const Error& e) {
      parse_error = e.what();
    }
    try {
      const Ktx2File f(file);
      EXPECT_EQ(f.bytes_read(), f.header_bytes());
      const Ktx2Texture& t = f.texture();
      ASSERT_TRUE(parse_error.empty())
          << "Ktx2File opened what parse_ktx2 refused: " << parse_error;
      EXPECT_EQ(t.format, parsed.format);
      EXPECT_EQ(t.width, parsed.width);
      EXPECT_EQ(t.height, parsed.height);
      EXPECT_EQ(t.layers, parsed.layers);
      EXPECT_EQ(t.alpha_premultiplied, parsed.alpha_premultiplied);
      EXPECT_EQ(t.key_values, parsed.key_values);
      EXPECT_EQ(f.header_bytes() + t.layer_bytes() * size_t(t.layers), b.size());
      for (int layer = t.layers - 1; layer >= 0; --layer) {
        const std::vector<uint8_t> got = f.read_layer(layer);
        EXPECT_TRUE(std::equal(got.begin(), got.end(),
                               parsed.data.begin() + std::ptrdiff_t(t.layer_bytes() * layer)));
      }
      EXPECT_EQ(f.bytes_read(), b.size());
    } catch (const Error& e) {
      file_error = e.what();
      ++errors;
    }
    EXPECT_EQ(file_error, parse_error);
  }
  EXPECT_GT(errors, 300);  // most of these files are bad
}

}  // namespace
}  // namespace lf::test
