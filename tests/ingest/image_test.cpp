// Image I/O: the sRGB transfer function, PNG/EXR/TIFF round trips with straight and
// premultiplied alpha, bad files, non-finite pixels, atomic writes, and PSNR.
#include "lf/image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include "ingest_support.hpp"
#include "lf/error.hpp"
#include "memory_budget.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

// A minimal uncompressed scanline OpenEXR file, written byte by byte, for values lfedit's own
// writer refuses to produce (NaN) and channel layouts it never writes (grey + alpha).
// `channels` maps each channel name (in the alphabetical order EXR requires) to w*h halves.
void write_raw_exr(const fs::path& file, int w, int h,
                   const std::vector<std::pair<std::string, std::vector<uint16_t>>>& channels) {
  std::string out;
  auto put = [&](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
  auto i32 = [&](int32_t v) { put(&v, 4); };
  auto attr = [&](const std::string& name, const std::string& type, const std::string& value) {
    out += name + '\0' + type + '\0';
    i32(int32_t(value.size()));
    out += value;
  };
  auto bytes = [](std::initializer_list<int32_t> ints) {
    return std::string(reinterpret_cast<const char*>(ints.begin()), ints.size() * 4);
  };
  const uint32_t magic = 20000630, version = 2;
  put(&magic, 4);
  put(&version, 4);
  std::string chlist;
  for (const auto& [name, data] : channels) {
    chlist += name + '\0';
    chlist += bytes({1});            // HALF
    chlist += std::string(4, '\0');  // pLinear + reserved
    chlist += bytes({1, 1});         // sampling
  }
  chlist += '\0';
  attr("channels", "chlist", chlist);
  attr("compression", "compression", std::string(1, '\0'));
  attr("dataWindow", "box2i", bytes({0, 0, w - 1, h - 1}));
  attr("displayWindow", "box2i", bytes({0, 0, w - 1, h - 1}));
  attr("lineOrder", "lineOrder", std::string(1, '\0'));
  const float one = 1.0f, zero2[2] = {0.0f, 0.0f};
  attr("pixelAspectRatio", "float", std::string(reinterpret_cast<const char*>(&one), 4));
  attr("screenWindowCenter", "v2f", std::string(reinterpret_cast<const char*>(zero2), 8));
  attr("screenWindowWidth", "float", std::string(reinterpret_cast<const char*>(&one), 4));
  out += '\0';
  const size_t table = out.size();
  out.append(size_t(h) * 8, '\0');
  for (int y = 0; y < h; ++y) {
    const uint64_t offset = out.size();
    std::memcpy(&out[table + size_t(y) * 8], &offset, 8);
    i32(y);
    i32(int32_t(size_t(w) * channels.size() * 2));
    for (const auto& [name, data] : channels) put(&data[size_t(y) * size_t(w)], size_t(w) * 2);
  }
  write_text(file, out);
}

TEST(Srgb, All256CodesRoundTrip) {
  const float* table = srgb8_to_linear_table();
  EXPECT_EQ(table[0], 0.0f);
  EXPECT_EQ(table[255], 1.0f);
  for (int c = 0; c < 256; ++c) {
    EXPECT_EQ(linear_to_srgb8(table[c]), c) << c;
    EXPECT_EQ(int(std::lround(255.0f * linear_to_srgb(table[c]))), c) << c;
    EXPECT_NEAR(table[c], srgb_to_linear(c / 255.0f), 1e-7) << c;
    if (c > 0) {
      EXPECT_GT(table[c], table[c - 1]) << c;
    }
  }
}

TEST(Srgb, TransferFunctionMatchesTheStandardAndIsSafe) {
  // IEC 61966-2-1 reference points: the linear segment and the power segment.
  EXPECT_NEAR(srgb_to_linear(0.04045f), 0.04045f / 12.92f, 1e-7);
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.21404114f, 1e-6);
  EXPECT_NEAR(linear_to_srgb(0.21404114f), 0.5f, 1e-6);
  EXPECT_NEAR(linear_to_srgb(0.0031308f), 0.0404499f, 1e-6);
  for (float x = 0.0f; x <= 1.0f; x += 1.0f / 1024) {
    EXPECT_NEAR(srgb_to_linear(linear_to_srgb(x)), x, 2e-6) << x;
  }
  // Clamped, and NaN becomes 0 rather than escaping into pixels.
  EXPECT_EQ(srgb_to_linear(-1.0f), 0.0f);
  EXPECT_EQ(linear_to_srgb(7.0f), 1.0f);
  EXPECT_EQ(linear_to_srgb(std::numeric_limits<float>::quiet_NaN()), 0.0f);
  EXPECT_EQ(linear_to_srgb8(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(linear_to_srgb8(2.0f), 255);
}

TEST(Srgb, TableEncoderAgreesWithRoundingThePowerLaw) {
  for (int i = 0; i <= 100000; ++i) {
    const float x = float(i) / 100000.0f;
    const double e = 255.0 * linear_to_srgb(x);
    if (std::abs(e - std::floor(e) - 0.5) < 1e-3) continue;  // a tie: either code is right
    EXPECT_EQ(int(linear_to_srgb8(x)), int(std::lround(e))) << x;
  }
}

// A test image whose straight colours are exact 8-bit sRGB codes, alpha exact 8-bit codes.
Image coded_image(int w, int h, bool with_alpha) {
  const float* t = srgb8_to_linear_table();
  Image im(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int a = with_alpha ? (x * 37 + y * 11) % 256 : 255;
      const float alpha = a / 255.0f;
      im.at(x, y) = Rgba(t[(x * 13 + y) % 256] * alpha, t[(y * 29 + 5) % 256] * alpha,
                         t[(x * y) % 256] * alpha, alpha);
    }
  }
  return im;
}

TEST(ImageIo, PngRoundTripsStraightAlphaThroughPremultiplied) {
  const fs::path dir = scratch_dir();
  Image im = coded_image(33, 17, true);
  im.at(2, 3) = Rgba(0.0f);  // alpha 0
  write_image(dir / "a.png", im);
  Image back = read_image(dir / "a.png");
  ASSERT_EQ(back.width, 33);
  ASSERT_EQ(back.height, 17);
  EXPECT_LE(max_abs_diff(back, im), 1e-6f);
  EXPECT_EQ(back.at(2, 3), Rgba(0.0f));

  // Reading straight colour (the file as it is) ignores alpha altogether.
  ReadOptions opaque;
  opaque.alpha = AlphaMode::Opaque;
  Image colour = read_image(dir / "a.png", opaque);
  const int x = 5, y = 4;
  ASSERT_GT(im.at(x, y).a, 0.1f);
  EXPECT_EQ(colour.at(x, y).a, 1.0f);
  EXPECT_NEAR(colour.at(x, y).r, im.at(x, y).r / im.at(x, y).a, 1e-6);
  // Alpha 0 stores colour 0 (there is no colour to recover).
  EXPECT_EQ(colour.at(2, 3), Rgba(0, 0, 0, 1));
}

TEST(ImageIo, OpaqueImagesRoundTripExactly) {
  const fs::path dir = scratch_dir();
  Image im = coded_image(16, 9, false);
  write_image(dir / "o.png", im);
  Image back = read_image(dir / "o.png");
  EXPECT_EQ(max_abs_diff(back, im), 0.0f);
  // Declared as premultiplied, a file without alpha still reads alpha 1.
  ReadOptions premult;
  premult.alpha = AlphaMode::Premultiplied;
  EXPECT_EQ(read_image(dir / "o.png", premult).at(3, 3).a, 1.0f);
}

TEST(ImageIo, ExrRoundTripsLinearPremultipliedHalf) {
  const fs::path dir = scratch_dir();
  Image im(4, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) im.at(x, y) = Rgba(0.25f * x, 0.5f * y, 2.0f, 0.5f);  // HDR colour
  im.at(1, 1) = Rgba(0.3f, 0.0f, 0.0f, 0.0f);  // additive: kept as is by the file format
  write_image(dir / "a.exr", im);
  Image back = read_image(dir / "a.exr");
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(back.at(x, y)[c], im.at(x, y)[c], 1e-3 * std::max(1.0f, im.at(x, y)[c]));
  EXPECT_EQ(back.at(0, 0), Rgba(0.0f, 0.0f, 2.0f, 0.5f));  // exactly representable in half
}

TEST(ImageIo, TiffIs16BitSrgb) {
  const fs::path dir = scratch_dir();
  Image im(8, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const float a = 0.25f + 0.05f * x;
      im.at(x, y) = Rgba(0.001f * x * a, 0.1f * y * a, 0.77f * a, a);
    }
  write_image(dir / "a.tif", im);
  Image back = read_image(dir / "a.tif");
  EXPECT_LE(max_abs_diff(back, im), 2e-4f);  // far finer than 8 bits (1/255 = 4e-3)
}

TEST(ImageIo, GreyscaleFilesAreReplicated) {
  LF_REQUIRE_DATA("chessboard_stereo/left01.jpg");
  Image im = read_image(shared_data() / "chessboard_stereo" / "left01.jpg");
  EXPECT_EQ(im.width, 640);
  EXPECT_EQ(im.height, 480);
  bool some_grey_level = false;
  for (const auto& p : im.pixels) {
    ASSERT_EQ(p.r, p.g);
    ASSERT_EQ(p.r, p.b);
    ASSERT_EQ(p.a, 1.0f);
    some_grey_level = some_grey_level || (p.r > 0.05f && p.r < 0.95f);
  }
  EXPECT_TRUE(some_grey_level);
}

TEST(ImageIo, GreyAndAlphaChannelsAreReplicatedAndPremultiplied) {
  const fs::path dir = scratch_dir();
  // Y = 0.5 everywhere, A = 0.25 at (0, 0) and 1 elsewhere (0x3400 = 0.25, 0x3c00 = 1).
  std::vector<uint16_t> y(2 * 2, 0x3800), a(2 * 2, 0x3c00);
  a[0] = 0x3400;
  write_raw_exr(dir / "ya.exr", 2, 2, {{"A", a}, {"Y", y}});
  const Image im = read_image(dir / "ya.exr");
  EXPECT_EQ(im.at(1, 1), Rgba(0.5f, 0.5f, 0.5f, 1.0f));
  EXPECT_EQ(im.at(0, 0), Rgba(0.5f, 0.5f, 0.5f, 0.25f));  // EXR: already premultiplied
  ReadOptions straight;
  straight.alpha = AlphaMode::Straight;
  EXPECT_EQ(read_image(dir / "ya.exr", straight).at(0, 0), Rgba(0.125f, 0.125f, 0.125f, 0.25f));
  write_raw_exr(dir / "y.exr", 2, 2, {{"Y", y}});
  EXPECT_EQ(read_image(dir / "y.exr").at(1, 0), Rgba(0.5f, 0.5f, 0.5f, 1.0f));
}

TEST(ImageIo, TruncatedPngIsAnErrorNamingTheFile) {
  const fs::path dir = scratch_dir();
  Image im(64, 64);
  std::mt19937 rng(3);
  for (auto& p : im.pixels) p = Rgba((rng() % 256) / 255.0f, (rng() % 256) / 255.0f, 0.5f, 1.0f);
  write_image(dir / "full.png", im);
  const std::string bytes = read_text(dir / "full.png");
  write_text(dir / "cut.png", bytes.substr(0, bytes.size() / 2));
  const std::string msg = error_of([&] { read_image(dir / "cut.png"); });
  EXPECT_NE(msg.find((dir / "cut.png").string() + ": cannot read image: "), std::string::npos)
      << msg;
  // Only the header survives: still an error, not a black image.
  write_text(dir / "head.png", bytes.substr(0, 60));
  EXPECT_THROW(read_image(dir / "head.png"), Error);
}

// CRC-32 of PNG chunks (ISO 3309, polynomial 0xEDB88320), for a header rewritten by hand.
uint32_t png_crc(const std::string& bytes) {
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

TEST(ImageIo, AHeaderThatLiesAboutItsSizeIsRefusedBeforeAllocating) {
  // A real 4x4 PNG whose IHDR (valid CRC) claims 100000 x 100000 pixels: 120 GB as float RGB.
  const fs::path dir = scratch_dir();
  write_image(dir / "small.png", Image(4, 4, Rgba(0.5f, 0.25f, 0.125f, 1.0f)));
  std::string bytes = read_text(dir / "small.png");
  ASSERT_EQ(bytes.substr(12, 4), "IHDR");
  auto put32 = [&](size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) bytes[at + size_t(k)] = char((v >> (24 - 8 * k)) & 0xFF);
  };
  put32(16, 100000);
  put32(20, 100000);
  put32(29, png_crc(bytes.substr(12, 17)));
  write_text(dir / "huge.png", bytes);
  const uint64_t peak_before = peak_resident_bytes();
  const std::string msg = error_of([&] { read_image(dir / "huge.png"); });
  EXPECT_EQ(msg.rfind((dir / "huge.png").string() + ": cannot read image: its header says "
                                                    "100000x100000 pixels",
                      0),
            0u)
      << msg;
  EXPECT_NE(msg.find("at most 65536 pixels a side"), std::string::npos) << msg;
  EXPECT_LT(peak_resident_bytes(), peak_before + (64u << 20)) << "refused before allocating";
  // Within the limits but beyond the memory available: refused with the numbers.
  put32(16, 60000);
  put32(20, 30000);
  put32(29, png_crc(bytes.substr(12, 17)));
  write_text(dir / "big.png", bytes);
  const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "1G");
  const std::string big = error_of([&] { read_image(dir / "big.png"); });
  EXPECT_NE(big.find((dir / "big.png").string() + ": needs "), std::string::npos) << big;
  EXPECT_NE(big.find("decoding an image of 60000x30000 pixels, as its header says"),
            std::string::npos)
      << big;
  EXPECT_NE(big.find("1.00 GiB is available (LFEDIT_MEMORY_LIMIT)"), std::string::npos) << big;
}

TEST(ImageIo, AnExrAttributeLargerThanTheFileIsRefusedBeforeOpenExrAllocatesIt) {
  // OpenEXR allocates what an attribute's size field claims before reading it (fuzz_image found
  // a 426-byte file asking for 2 GB): the header is walked first.
  const fs::path dir = scratch_dir();
  write_image(dir / "a.exr", Image(4, 3, Rgba(0.5f, 0.25f, 0.125f, 1.0f)));
  std::string bytes = read_text(dir / "a.exr");
  const std::string attribute = std::string("compression") + '\0' + "compression" + '\0';
  const size_t at = bytes.find(attribute);
  ASSERT_NE(at, std::string::npos);
  const size_t field = at + attribute.size();
  for (int k = 0; k < 4; ++k) bytes[field + size_t(k)] = char(k == 3 ? 0x7f : 0xff);
  write_text(dir / "liar.exr", bytes);
  const uint64_t peak_before = peak_resident_bytes();
  const std::string msg = error_of([&] { read_image(dir / "liar.exr"); });
  EXPECT_EQ(msg, (dir / "liar.exr").string() +
                     ": cannot read image: the file is truncated or corrupt: its OpenEXR header "
                     "claims 2147483647 bytes for attribute 'compression' (compression) at byte " +
                     std::to_string(field) + ", but the file has " + std::to_string(bytes.size()) +
                     " bytes");
  EXPECT_LT(peak_resident_bytes(), peak_before + (64u << 20)) << "refused before allocating";
  // Cut inside the header: named too. The whole file still reads.
  write_text(dir / "cut.exr", bytes.substr(0, at + 5));
  EXPECT_NE(error_of([&] { read_image(dir / "cut.exr"); }).find("its OpenEXR header ends inside"),
            std::string::npos);
  EXPECT_EQ(read_image(dir / "a.exr").at(1, 1), Rgba(0.5f, 0.25f, 0.125f, 1.0f));
}

TEST(ImageIo, CorruptAndMissingFilesAreErrors) {
  const fs::path dir = scratch_dir();
  write_text(dir / "junk.png", "this is not a png file at all, just text");
  std::string msg = error_of([&] { read_image(dir / "junk.png"); });
  EXPECT_NE(msg.find("junk.png: cannot read image"), std::string::npos) << msg;
  msg = error_of([&] { read_image(dir / "absent.png"); });
  EXPECT_NE(msg.find("absent.png: cannot read image: no such file"), std::string::npos) << msg;
}

TEST(ImageIo, NonFinitePixelsAreRejectedByNameAndPlace) {
  const fs::path dir = scratch_dir();
  // 1e6 is finite in memory but overflows half precision: the EXR holds +Inf at (3, 2).
  Image im(5, 4, Rgba(0.5f));
  im.at(3, 2).g = 1e6f;
  write_image(dir / "inf.exr", im);
  std::string msg = error_of([&] { read_image(dir / "inf.exr"); });
  EXPECT_NE(msg.find("inf.exr"), std::string::npos) << msg;
  EXPECT_NE(msg.find("pixel (3, 2) channel G is infinite"), std::string::npos) << msg;

  // A NaN in an EXR: half 0x7e00 at (1, 2) in the red channel; 0x3800 is 0.5.
  std::vector<uint16_t> half(4 * 3, 0x3800);
  std::vector<uint16_t> red = half;
  red[2 * 4 + 1] = 0x7e00;
  write_raw_exr(dir / "nan.exr", 4, 3, {{"B", half}, {"G", half}, {"R", red}});
  msg = error_of([&] { read_image(dir / "nan.exr"); });
  EXPECT_NE(msg.find("nan.exr: pixel (1, 2) channel R is NaN"), std::string::npos) << msg;

  // A NaN in another float format (PFM: float32 RGB, bottom row first).
  std::string pfm = "PF\n2 2\n-1.0\n";
  std::vector<float> px(12, 0.25f);
  px[1] = std::numeric_limits<float>::quiet_NaN();  // bottom-left pixel: (0, 1) from the top
  pfm.append(reinterpret_cast<const char*>(px.data()), px.size() * sizeof(float));
  write_text(dir / "nan.pfm", pfm);
  msg = error_of([&] { read_image(dir / "nan.pfm"); });
  EXPECT_NE(msg.find("nan.pfm"), std::string::npos) << msg;
  EXPECT_NE(msg.find("pixel (0, 1) channel G is NaN"), std::string::npos) << msg;

  // Writing refuses non-finite pixels and leaves nothing behind.
  Image bad(3, 3, Rgba(0.1f));
  bad.at(2, 1).a = std::numeric_limits<float>::quiet_NaN();
  msg = error_of([&] { write_image(dir / "bad.png", bad); });
  EXPECT_NE(msg.find("bad.png: cannot write image: pixel (2, 1) channel A is NaN"),
            std::string::npos)
      << msg;
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
}

TEST(ImageIo, WritesAreAtomic) {
  const fs::path dir = scratch_dir();
  Image im = coded_image(8, 8, true);
  write_image(dir / "keep.png", im);
  write_image(dir / "keep.exr", im);
  EXPECT_TRUE(hidden_entries(dir).empty());
  const std::string before = read_text(dir / "keep.png");

  // A refused write leaves the old file as it was.
  Image bad(8, 8, Rgba(INFINITY));
  EXPECT_THROW(write_image(dir / "keep.png", bad), Error);
  EXPECT_EQ(read_text(dir / "keep.png"), before);

  // A write that fails at the rename (the target is a folder) leaves no temporary behind.
  fs::create_directories(dir / "taken.png" / "inside");
  EXPECT_THROW(write_image(dir / "taken.png", im), Error);
  EXPECT_TRUE(fs::is_directory(dir / "taken.png" / "inside"));
  // A folder that does not exist, an unknown format.
  EXPECT_THROW(write_image(dir / "no" / "such" / "dir.png", im), Error);
  EXPECT_THROW(write_image(dir / "x.notaformat", im), Error);
  EXPECT_TRUE(hidden_entries(dir).empty());

  write_file_atomic(dir / "t.txt", "hello");
  write_file_atomic(dir / "t.txt", "world");
  EXPECT_EQ(read_text(dir / "t.txt"), "world");
  EXPECT_THROW(write_file_atomic(dir / "no" / "t.txt", "x"), Error);
  EXPECT_TRUE(hidden_entries(dir).empty());
}

TEST(Psnr, KnownValuesAndIdentity) {
  Image a(4, 4, Rgba(0.0f)), b(4, 4, Rgba(0.1f, 0.1f, 0.1f, 0.1f));
  EXPECT_TRUE(std::isinf(psnr_linear(a, a)));
  EXPECT_TRUE(std::isinf(psnr_srgb(a, a)));
  EXPECT_NEAR(psnr_linear(a, b), 20.0, 1e-5);  // MSE 0.01
  // sRGB: the encoded difference is 0.1 on colour; alpha is not compared.
  Image c(4, 4, Rgba(srgb_to_linear(0.1f), srgb_to_linear(0.1f), srgb_to_linear(0.1f), 1.0f));
  EXPECT_NEAR(psnr_srgb(a, c), 20.0, 1e-4);
  Image d(5, 4);
  EXPECT_THROW(psnr_srgb(a, d), Error);
  EXPECT_THROW(psnr_linear(a, d), Error);
}

}  // namespace
}  // namespace lf::test
