// The CPU S3TC decoder (lf::decode_layer) against the GPU sampling the same blocks: the CPU
// evaluator decodes packed light fields itself, so both backends must see the same texels.
// Exact on llvmpipe (whose rounding lf/ktx2.hpp follows); within a few codes elsewhere, where
// the S3TC specification lets drivers round the interpolated values differently. Needs an
// OpenGL 4.5 core context and FAILS without one (CI has llvmpipe).
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <utility>

#include "gpu_context.hpp"
#include "lf/image.hpp"
#include "lf/ktx2.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

// EXT_texture_sRGB + EXT_texture_compression_s3tc formats (not in glcorearb.h).
constexpr GLenum kSrgbAlphaDxt1 = 0x8C4D;
constexpr GLenum kSrgbAlphaDxt5 = 0x8C4F;

// `blocks_x` x `blocks_y` random blocks with both BC1 colour modes and both BC3 alpha modes.
Ktx2Texture random_blocks(TextureFormat format, int blocks_x, int blocks_y, uint32_t seed) {
  Ktx2Texture tex;
  tex.format = format;
  tex.width = blocks_x * 4;
  tex.height = blocks_y * 4;
  tex.data.resize(tex.layer_bytes());
  std::mt19937 rng(seed);
  for (uint8_t& b : tex.data) b = uint8_t(rng());
  const int bb = block_bytes(format);
  for (int i = 0; i < blocks_x * blocks_y; ++i) {
    uint8_t* block = tex.data.data() + size_t(i) * bb;
    uint8_t* colour = block + bb - 8;
    // Order the endpoints so that every third block is in the other colour mode, and every
    // other BC3 block in the other alpha mode, whatever the random bytes were.
    const bool swap_colour = (colour[0] | colour[1] << 8) > (colour[2] | colour[3] << 8);
    if (swap_colour == (i % 3 == 0))
      std::swap(colour[0], colour[2]), std::swap(colour[1], colour[3]);
    if (format == TextureFormat::Bc3Srgb && (block[0] > block[1]) == (i % 2 == 0)) {
      std::swap(block[0], block[1]);
    }
  }
  return tex;
}

// The 8-bit sRGB-encoded texels the GPU samples from `tex` by texelFetch, top row first.
std::vector<uint8_t> gpu_decode(const Ktx2Texture& tex) {
  GLuint texture = 0, target = 0, fbo = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D_ARRAY, texture);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glCompressedTexImage3D(GL_TEXTURE_2D_ARRAY, 0,
                         tex.format == TextureFormat::Bc1Srgb ? kSrgbAlphaDxt1 : kSrgbAlphaDxt5,
                         tex.width, tex.height, 1, 0, GLsizei(tex.data.size()), tex.data.data());
  glGenTextures(1, &target);
  glBindTexture(GL_TEXTURE_2D, target);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, tex.width, tex.height);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target, 0);
  gpu::check_gl("S3TC test texture and target");
  // Framebuffer row y shows texture row y; the read-back below is bottom row first, as GL
  // counts rows, which is texture row order too.
  std::string log;
  const GLuint program = gpu::compile_program(
      gpu::fullscreen_vertex_shader(),
      "#version 450 core\nuniform sampler2DArray t;\nout vec4 o;\n"
      "void main() { o = texelFetch(t, ivec3(ivec2(gl_FragCoord.xy), 0), 0); }\n",
      &log);
  EXPECT_NE(program, 0u) << log;
  glUseProgram(program);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D_ARRAY, texture);
  glUniform1i(glGetUniformLocation(program, "t"), 0);
  glViewport(0, 0, tex.width, tex.height);
  gpu::draw_fullscreen();
  std::vector<float> pixels(size_t(tex.width) * tex.height * 4);
  glReadPixels(0, 0, tex.width, tex.height, GL_RGBA, GL_FLOAT, pixels.data());
  gpu::check_gl("S3TC test draw and read-back");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &fbo);
  glDeleteTextures(1, &target);
  glDeleteTextures(1, &texture);
  glDeleteProgram(program);
  // The sampler decoded sRGB colour to linear; re-encode it to the stored code (alpha is linear).
  std::vector<uint8_t> codes(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    codes[i] = i % 4 == 3 ? uint8_t(std::clamp(std::lround(pixels[i] * 255.0f), 0L, 255L))
                          : linear_to_srgb8(pixels[i]);
  }
  return codes;
}

TEST(GpuS3tc, CpuDecoderMatchesTheGpu) {
  std::unique_ptr<gpu::Context> context;
  try {
    context = gpu::Context::create();
  } catch (const Error& e) {
    FAIL() << "no GPU context: " << e.what();
  }
  const bool llvmpipe = context->info().renderer.find("llvmpipe") != std::string::npos;
  const int tolerance = llvmpipe ? 0 : 3;
  for (TextureFormat format : {TextureFormat::Bc1Srgb, TextureFormat::Bc3Srgb}) {
    SCOPED_TRACE(format_name(format));
    const Ktx2Texture tex = random_blocks(format, 32, 16, 21);
    const std::vector<uint8_t> cpu = decode_layer(tex, 0);
    const std::vector<uint8_t> gpu = gpu_decode(tex);
    ASSERT_EQ(cpu.size(), gpu.size());
    int worst = 0, shown = 0;
    for (size_t i = 0; i < cpu.size(); ++i) {
      const int d = std::abs(int(cpu[i]) - int(gpu[i]));
      worst = std::max(worst, d);
      if (d > tolerance && shown++ < 5) {
        const size_t texel = i / 4;
        ADD_FAILURE() << "texel (" << texel % tex.width << ", " << texel / tex.width << ") channel "
                      << i % 4 << ": CPU " << int(cpu[i]) << ", GPU " << int(gpu[i]) << " on "
                      << context->info().renderer;
      }
    }
    EXPECT_LE(worst, tolerance);
  }
}

}  // namespace
}  // namespace lf::test
