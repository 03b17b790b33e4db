// S3TC block encoders behind one call: squish (range, cluster and iterative cluster fit) and
// stb_dxt (normal and high quality), both packaged libraries that lfedit only calls.
#include <squish.h>

#include <cstring>  // stb_dxt uses memcpy without including it

#include "lf/error.hpp"
#include "lf/pack.hpp"

// stb_dxt is a single header; its implementation is compiled here, once in lfedit.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_DXT_IMPLEMENTATION
#include <stb/stb_dxt.h>
#pragma GCC diagnostic pop

namespace lf {

namespace {

int squish_fit(BlockEncoder e) {
  switch (e) {
    case BlockEncoder::SquishRange:
      return squish::kColourRangeFit;
    case BlockEncoder::SquishIterative:
      return squish::kColourIterativeClusterFit;
    default:
      return squish::kColourClusterFit;
  }
}

}  // namespace

void encode_block(BlockEncoder encoder, TextureFormat format, const uint8_t rgba[64],
                  uint8_t* block) {
  LF_CHECK(format == TextureFormat::Bc1Srgb || format == TextureFormat::Bc3Srgb,
           "encode_block: not a BC format");
  const bool bc3 = format == TextureFormat::Bc3Srgb;
  switch (encoder) {
    case BlockEncoder::SquishRange:
    case BlockEncoder::SquishCluster:
    case BlockEncoder::SquishIterative: {
      // No kWeightColourByAlpha: premultiplied colour already shrinks with alpha, weighting it
      // again would neglect the colour of faint texels twice. Uniform channel weights (null
      // metric): PSNR is reported per channel, not perceptually.
      const int flags = (bc3 ? squish::kDxt5 : squish::kDxt1) | squish_fit(encoder);
      squish::Compress(rgba, block, flags, nullptr);
      return;
    }
    case BlockEncoder::Stb:
    case BlockEncoder::StbHq:
      // stb_dxt writes DXT5 (alpha block then colour block) when asked for alpha, else DXT1.
      // Its DXT1 is always four-colour mode, so opaque data never turns transparent.
      stb_compress_dxt_block(block, rgba, bc3 ? 1 : 0,
                             encoder == BlockEncoder::StbHq ? STB_DXT_HIGHQUAL : STB_DXT_NORMAL);
      return;
  }
  LF_CHECK(false, "encode_block: unknown encoder");
}

}  // namespace lf
