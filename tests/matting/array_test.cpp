// The array mode of the Bayes matting (issue 23): the other cameras of a rectified array tell a
// real hole in the object (it shows the wall, which moves with the wall) from a patch of the
// wall's colour (which moves with the object), where one image cannot.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "lf/error.hpp"
#include "lf/matting.hpp"
#include "matting_capture.hpp"

namespace lf::matting {
namespace {

std::string data_dir() { return std::string(LF_SOURCE_DIR) + "/../shared/data"; }

// Mean alpha of `matte` over the pixels of `mask`.
double mean_over(const Matte& matte, const std::vector<uint8_t>& mask) {
  double s = 0.0;
  size_t k = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    s += matte.alpha[i];
    ++k;
  }
  return k ? s / double(k) : std::nan("");
}

double sad(const Matte& matte, const Image& truth) {
  double s = 0.0;
  for (size_t i = 0; i < truth.pixels.size(); ++i)
    s += std::abs(matte.alpha[i] - truth.pixels[i].a);
  return s / 1000.0;
}

struct Mattes {
  std::vector<Matte> single, array;
  ArrayEvidence evidence;
};

// The capture's images and plates, row-major, as array_evidence takes them.
void view_pointers(const MattingCapture& c, std::vector<const Image*>* images,
                   std::vector<const Image*>* plates) {
  for (size_t v = 0; v < c.images.views.size(); ++v) {
    images->push_back(&c.images.views[v]);
    plates->push_back(&c.plates.views[v]);
  }
}

// Labels inside a mask: (object, hole).
std::pair<size_t, size_t> labels_in(const std::vector<uint8_t>& labels,
                                    const std::vector<uint8_t>& mask) {
  size_t o = 0, h = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    o += labels[i] == uint8_t(ArrayLabel::Object);
    h += labels[i] == uint8_t(ArrayLabel::Hole);
  }
  return {o, h};
}

void print_view(const ArrayMattingCapture& a, const Matte& single, const Matte& array,
                const std::vector<uint8_t>& labels, size_t v) {
  const auto [ho, hh] = labels_in(labels, a.hole[v]);
  const auto [po, ph] = labels_in(labels, a.patch[v]);
  size_t hn = 0, pn = 0;
  for (size_t i = 0; i < a.hole[v].size(); ++i) {
    hn += a.hole[v][i];
    pn += a.patch[v][i];
  }
  std::printf(
      "view %zu: hole %zu px (object %zu, hole %zu), patch %zu px (object %zu, hole %zu) | "
      "single hole %.3f patch %.3f sad %.3f | array hole %.3f patch %.3f sad %.3f\n",
      v, hn, ho, hh, pn, po, ph, mean_over(single, a.hole[v]), mean_over(single, a.patch[v]),
      sad(single, a.capture.truth.views[v]), mean_over(array, a.hole[v]),
      mean_over(array, a.patch[v]), sad(array, a.capture.truth.views[v]));
}

Mattes matte_capture(const ArrayMattingCapture& a, const ArrayOptions& options = {}) {
  const MattingCapture& c = a.capture;
  std::vector<const Image*> images, plates;
  view_pointers(c, &images, &plates);
  Mattes m;
  const BayesOptions bayes;
  m.evidence = array_evidence(images, plates, c.images.info, bayes, options);
  for (size_t v = 0; v < images.size(); ++v) {
    m.single.push_back(matte_bayes(*images[v], *plates[v], bayes));
    m.array.push_back(
        matte_bayes(*images[v], *plates[v], bayes, nullptr, nullptr, &m.evidence.labels[v]));
  }
  return m;
}

TEST(MattingArray, TellsTheHoleFromThePlateColouredPatchInEveryView) {
  ArrayCaptureOptions o;
  o.size = 160;  // the bench's 240 gives the README's figures; this keeps the sanitized run short
  const ArrayMattingCapture a = array_matting_capture(data_dir(), o);
  const Mattes m = matte_capture(a);
  std::printf("range %.3f..%.3f m (estimated %d), %.2f s\n", m.evidence.near, m.evidence.far,
              int(m.evidence.estimated), m.evidence.seconds);
  for (size_t v = 0; v < m.array.size(); ++v) {
    print_view(a, m.single[v], m.array[v], m.evidence.labels[v], v);
    EXPECT_LE(mean_over(m.array[v], a.hole[v]), 0.05) << "view " << v;
    EXPECT_GE(mean_over(m.array[v], a.patch[v]), 0.95) << "view " << v;
  }
}

// Other geometry and pictures: one row of five cameras, the object 1.5 m away with the ST plane
// on it (it does not move between views; the wall does), procedural pictures (no data folder),
// stronger noise.
TEST(MattingArray, ARowOfCamerasFarAwayWithProceduralPictures) {
  ArrayCaptureOptions o;
  o.rows = 1;
  o.cols = 5;
  o.spacing = 0.07;
  o.object_depth = 1.5;
  o.st_depth = 1.5;
  o.st_half_width = 0.45;
  o.size = 150;
  o.noise = 0.02;
  o.seed = 5;
  const ArrayMattingCapture a = array_matting_capture("/nonexistent", o);
  const Mattes m = matte_capture(a);
  EXPECT_TRUE(m.evidence.estimated);
  EXPECT_LT(m.evidence.near, 1.5);
  EXPECT_GT(m.evidence.far, 1.5);
  EXPECT_LT(m.evidence.far, 1.8);  // the wall is not in the object's range
  for (size_t v = 0; v < m.array.size(); ++v) {
    print_view(a, m.single[v], m.array[v], m.evidence.labels[v], v);
    EXPECT_LE(mean_over(m.array[v], a.hole[v]), 0.05) << "view " << v;
    EXPECT_GE(mean_over(m.array[v], a.patch[v]), 0.95) << "view " << v;
    EXPECT_LE(sad(m.array[v], a.capture.truth.views[v]),
              sad(m.single[v], a.capture.truth.views[v]) + 0.02)
        << "view " << v;
  }
}

// A wall of one colour: nothing moves against it, so through the hole every depth looks alike
// and the array must not call it object; the mattes are no worse than the single views'.
TEST(MattingArray, AFlatWallDoesNotMakeTheHoleObject) {
  ArrayCaptureOptions o;
  o.flat_wall = true;
  o.size = 120;
  const ArrayMattingCapture a = array_matting_capture(data_dir(), o);
  const Mattes m = matte_capture(a);
  for (size_t v = 0; v < m.array.size(); ++v) {
    print_view(a, m.single[v], m.array[v], m.evidence.labels[v], v);
    size_t object_in_hole = 0;
    for (size_t i = 0; i < a.hole[v].size(); ++i)
      object_in_hole += a.hole[v][i] && m.evidence.labels[v][i] == uint8_t(ArrayLabel::Object);
    EXPECT_EQ(object_in_hole, 0u) << "view " << v;
    EXPECT_LE(sad(m.array[v], a.capture.truth.views[v]),
              sad(m.single[v], a.capture.truth.views[v]) + 0.02)
        << "view " << v;
  }
}

// An object of one colour has no texture to find its depth by: a named error, unless the range
// is given.
TEST(MattingArray, AFlatObjectNeedsItsDepthRange) {
  ArrayCaptureOptions o;
  o.flat_object = true;
  o.flat_wall = true;  // the patch is the wall's colour: flat too
  o.size = 96;
  const ArrayMattingCapture a = array_matting_capture(data_dir(), o);
  try {
    matte_capture(a);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--depth"), std::string::npos) << e.what();
  }
  ArrayOptions given;
  given.near = 0.7;
  given.far = 0.9;
  const Mattes m = matte_capture(a, given);
  EXPECT_FALSE(m.evidence.estimated);
  EXPECT_NEAR(m.evidence.near, 0.7, 1e-9);
  EXPECT_NEAR(m.evidence.far, 0.9, 1e-9);
}

TEST(MattingArray, BadInputIsRefused) {
  ArrayCaptureOptions o;
  o.size = 64;
  const ArrayMattingCapture a = array_matting_capture(data_dir(), o);
  const MattingCapture& c = a.capture;
  std::vector<const Image*> images, plates;
  view_pointers(c, &images, &plates);
  const BayesOptions bayes;
  std::vector<const Image*> fewer(images.begin(), images.end() - 1);
  EXPECT_THROW(array_evidence(fewer, plates, c.images.info, bayes, {}), Error);
  const Image small(32, 32);
  std::vector<const Image*> other = plates;
  other[3] = &small;
  EXPECT_THROW(array_evidence(images, other, c.images.info, bayes, {}), Error);
  ArrayOptions backwards;
  backwards.near = 0.9;
  backwards.far = 0.7;
  EXPECT_THROW(array_evidence(images, plates, c.images.info, bayes, backwards), Error);
  std::vector<uint8_t> wrong(10, 0);
  EXPECT_THROW(matte_bayes(*images[0], *plates[0], bayes, nullptr, nullptr, &wrong), Error);
}

}  // namespace
}  // namespace lf::matting
