// The paper's refraction and shadow operators in the renderer: lut() against a sphere traced in
// this test, to_light() against the analytic shadow of a square, on both backends.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "eval_support.hpp"
#include "field_program.hpp"
#include "lf/raytable.hpp"

namespace lf::test {
namespace {

// A light field whose content lies on its ST plane (z = -depth, half extent `half`), seen by
// rows x rows cameras `spacing` apart on z = 0: every ray through the ST rectangle and the wide
// UV rectangle reads colour(X, Y) at its ST point, whatever the camera, so a bent ray samples it
// exactly as a ray tracer would.
std::shared_ptr<LightField> plane_lightfield(double depth, double half, int res, int rows,
                                             double spacing,
                                             const std::function<Rgba(double, double)>& colour) {
  CaptureOptions c;
  c.rows = c.cols = rows;
  c.spacing = spacing;
  c.st_depth = depth;
  c.st_half_width = c.st_half_height = half;
  c.width = c.height = res;
  c.color_space = ColorSpace::Linear;
  Capture cap = render_capture(SynthScene{}, c);
  bool opaque = true;
  for (auto& view : cap.views)
    for (int y = 0; y < res; ++y)
      for (int x = 0; x < res; ++x) {
        const double X = -half + 2.0 * half * (x + 0.5) / res;
        const double Y = -half + 2.0 * half * (1.0 - (y + 0.5) / res);
        view.at(x, y) = colour(X, Y);
        opaque = opaque && view.at(x, y).a == 1.0f;
      }
  cap.info.alpha = opaque ? AlphaMode::Opaque : AlphaMode::Premultiplied;
  cap.info.color_space = ColorSpace::Linear;
  return LightField::from_views(cap.info, cap.views);
}

// A smooth opaque background 3 m away; blue ramps with X, so an inverted image shows as a ramp
// that falls.
std::shared_ptr<LightField> background() {
  return plane_lightfield(3.0, 3.0, 160, 3, 1.5, [](double X, double Y) {
    return Rgba(float(0.5 + 0.35 * std::sin(2.0 * M_PI * X / 0.9)),
                float(0.5 + 0.35 * std::sin(2.0 * M_PI * Y / 0.8)), float(0.5 + 0.15 * X), 1.0f);
  });
}

// An independent trace of a glass sphere (vector Snell's law), for the reference images.
bool refract_dir(const Vec3& d, const Vec3& n, double eta, Vec3* out) {
  const double c = -glm::dot(n, d);
  const double k = 1.0 - eta * eta * (1.0 - c * c);
  if (k < 0.0) return false;
  *out = glm::normalize(eta * d + (eta * c - std::sqrt(k)) * n);
  return true;
}

std::optional<Ray> glass(const Vec3& centre, double radius, double ior, const Ray& ray) {
  const Vec3 d = glm::normalize(ray.dir);
  const Vec3 oc = ray.origin - centre;
  const double b = glm::dot(oc, d), disc = b * b - (glm::dot(oc, oc) - radius * radius);
  if (!(disc > 0.0)) return std::nullopt;
  const Vec3 p1 = ray.origin + (-b - std::sqrt(disc)) * d;
  Vec3 inside;
  if (!refract_dir(d, glm::normalize(p1 - centre), 1.0 / ior, &inside)) return std::nullopt;
  const Vec3 p2 = p1 - 2.0 * glm::dot(p1 - centre, inside) * inside;
  Vec3 out;
  if (!refract_dir(inside, -glm::normalize(p2 - centre), ior, &out)) return std::nullopt;
  return Ray{p2, out};
}

constexpr const char* kScreen =
    "(0, 0, 0), plane(center: (0, 0, -1), right: (0.45, 0, 0), "
    "up: (0, 0.45, 0))";

class Refraction : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { bg_ = new std::shared_ptr<LightField>(background()); }
  static void TearDownTestSuite() { delete bg_; }
  // Each test's own folder (CTest runs the tests of a suite side by side).
  void SetUp() override { dir_ = new std::filesystem::path(scratch_dir()); }
  void TearDown() override {
    delete dir_;
    dir_ = nullptr;
  }

  // The sphere off the axis, its table at the default resolution.
  static constexpr double kX = 0.12, kY = 0.06, kZ = -1.5, kR = 0.3;
  static std::string table(double ior) {
    SphereTableOptions o;
    o.sphere = Sphere{Vec3(kX, kY, kZ), kR};
    o.ior = ior;
    std::string file = (*dir_ / ("sphere_" + std::to_string(ior) + ".lut")).string();
    if (!std::filesystem::exists(file)) write_ray_table(file, build_sphere_table(o));
    return file;
  }
  static std::string scene(const std::string& lut) {
    return "lightfield bg = load(\"/mem/bg.lf\")\nrender project(" + std::string(kScreen) +
           ", warp(bg, lut(\"" + lut + "\")) over bg)\n";
  }
  // The reference: `warp(bg, lut) over bg` with the lut replaced by the trace above.
  static Image reference(double ior, int size) {
    Image out(size, size);
    const Rect screen = Rect::from_center(Vec3(0, 0, -1), Vec3(0.45, 0, 0), Vec3(0, 0.45, 0));
    const LightField& bg = **bg_;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const Ray r = detail::pixel_ray(Vec3(0.0), screen, x, y, size, size);
        auto bent = glass(Vec3(kX, kY, kZ), kR, ior, r);
        Rgba c = bent ? bg.sample(*bent) : Rgba(0.0f);
        out.at(x, y) = c + bg.sample(r) * (1.0f - c.a);
      }
    return out;
  }
  LightFieldMap lfs() const { return {{"/mem/bg.lf", *bg_}}; }

  static std::shared_ptr<LightField>* bg_;
  static std::filesystem::path* dir_;
};
std::shared_ptr<LightField>* Refraction::bg_ = nullptr;
std::filesystem::path* Refraction::dir_ = nullptr;

TEST_F(Refraction, MatchesATracedSphereOnBothBackends) {
  const int size = 96;
  const std::string text = scene(table(1.5));
  const Image ref = reference(1.5, size);
  const Image cpu = render_backend(text, lfs(), Backend::Cpu, size);
  const Image gpu = render_backend(text, lfs(), Backend::Gpu, size);
  const double p_cpu = psnr_rgba(cpu, ref), p_gpu = psnr_rgba(gpu, ref);
  std::printf("refraction at the default resolution: CPU %.2f dB, GPU %.2f dB against the trace\n",
              p_cpu, p_gpu);
  EXPECT_GE(p_cpu, 75.0);  // 79.5 measured (README); the GPU's single precision stops lower
  EXPECT_GE(p_gpu, 50.0);
  EXPECT_GE(psnr_rgba(gpu, cpu), 45.0);
  // The sphere does bend the picture: the direct view is far from the refracted one.
  const Image direct = render_backend(
      "lightfield bg = load(\"/mem/bg.lf\")\nrender project(" + std::string(kScreen) + ", bg)\n",
      lfs(), Backend::Cpu, size);
  EXPECT_LT(psnr_rgba(direct, ref), 25.0);
}

TEST_F(Refraction, IndexOneIsTheDirectImage) {
  const int size = 96;
  const Image direct = render_backend(
      "lightfield bg = load(\"/mem/bg.lf\")\nrender project(" + std::string(kScreen) + ", bg)\n",
      lfs(), Backend::Cpu, size);
  const std::string text = scene(table(1.0));
  const Image cpu = render_backend(text, lfs(), Backend::Cpu, size);
  const Image gpu = render_backend(text, lfs(), Backend::Gpu, size);
  std::printf("index 1.0: CPU %.2f dB, GPU %.2f dB against the direct image\n",
              psnr_rgba(cpu, direct), psnr_rgba(gpu, direct));
  EXPECT_GE(psnr_rgba(cpu, direct), 100.0);  // exact: an unbent line stores zeros
  EXPECT_GE(psnr_rgba(gpu, direct), 40.0);
}

TEST_F(Refraction, IndexOnePointFiveInvertsTheBackground) {
  // Along the row through the sphere's centre, the blue ramp (blue grows with X on the
  // background) rises in the direct view and falls through the ball: the image is inverted.
  const int size = 96;
  const Image cpu = render_backend(scene(table(1.5)), lfs(), Backend::Cpu, size);
  const Image direct = render_backend(scene(table(1.0)), lfs(), Backend::Cpu, size);
  // The sphere's centre seen from the eye, in pixels.
  const double cx = (kX / -kZ / 0.45 + 1.0) * 0.5 * size, cy = (1.0 - kY / -kZ / 0.45) * 0.5 * size;
  const double rad = (kR / -kZ) / 0.45 * 0.5 * size;
  auto slope = [&](const Image& im) {
    // Least-squares slope of blue against x over the inner half of the disk's row.
    double sx = 0, sb = 0, sxx = 0, sxb = 0;
    int n = 0;
    for (int x = int(cx - 0.5 * rad); x <= int(cx + 0.5 * rad); ++x) {
      const double b = im.at(x, int(cy)).b;
      sx += x;
      sb += b;
      sxx += double(x) * x;
      sxb += x * b;
      ++n;
    }
    return (n * sxb - sx * sb) / (n * sxx - sx * sx);
  };
  EXPECT_GT(slope(direct), 0.0);
  EXPECT_LT(slope(cpu), 0.0);
  EXPECT_LT(slope(cpu), -0.5 * slope(direct));  // clearly inverted, not just flattened
}

TEST_F(Refraction, ReflectionTableAddsAHighlightWhereTheSphereIs) {
  // Figure 4's form: apply(add, refraction, reflection of an environment).
  SphereTableOptions o;
  o.sphere = Sphere{Vec3(kX, kY, kZ), kR};
  o.reflect = true;
  const std::string refl = (*dir_ / "reflect.lut").string();
  write_ray_table(refl, build_sphere_table(o));
  // The environment: a bright square lamp up and to the right behind the viewer, on a plane
  // at z = +2 (the reflected rays head back toward the viewer): a capture of a plane at z = -2
  // turned about y.
  auto env = plane_lightfield(2.0, 4.0, 64, 3, 1.5, [](double X, double Y) {
    const bool lamp = std::abs(X + 0.6) < 0.5 && std::abs(Y - 0.6) < 0.5;
    return lamp ? Rgba(2.0f, 2.0f, 1.8f, 1.0f) : Rgba(0.0f, 0.0f, 0.0f, 1.0f);
  });
  LightFieldMap m = lfs();
  m["/mem/env.lf"] = env;
  const std::string text =
      "lightfield bg = load(\"/mem/bg.lf\")\nlightfield env = load(\"/mem/env.lf\")\n"
      "render project(" +
      std::string(kScreen) + ", apply(add, warp(bg, lut(\"" + table(1.5) +
      "\")), warp(env at rotate(axis: (0, 1, 0), degrees: 180), lut(\"" + refl + "\"))) over bg)\n";
  const int size = 64;
  const Image cpu = render_backend(text, m, Backend::Cpu, size);
  const Image gpu = render_backend(text, m, Backend::Gpu, size);
  EXPECT_GE(psnr_rgba(gpu, cpu), 45.0);
  const Image refr = render_backend(scene(table(1.5)), lfs(), Backend::Cpu, size);
  // Brighter than the refraction alone somewhere on the sphere, never outside it.
  int brighter = 0, outside = 0;
  const double cx = (kX / -kZ / 0.45 + 1.0) * 0.5 * size, cy = (1.0 - kY / -kZ / 0.45) * 0.5 * size;
  const double rad = (kR / -kZ) / 0.45 * 0.5 * size;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const bool more = cpu.at(x, y).r > refr.at(x, y).r + 0.5f;
      const double dist = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      brighter += more;
      outside += more && dist > rad * 1.2;
    }
  EXPECT_GT(brighter, 0);
  EXPECT_EQ(outside, 0);
}

TEST_F(Refraction, BadTablesAreReportedAtTheLut) {
  // A truncated table: the error names the scene's place and the file.
  const std::string good = table(1.5);
  const std::string cut = (*dir_ / "cut.lut").string();
  {
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  std::string e = error_of([&] { render_backend(scene(cut), lfs(), Backend::Cpu, 8); });
  EXPECT_NE(e.find("scene.lfs:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("cut.lut"), std::string::npos) << e;
  e = error_of(
      [&] { render_backend(scene((*dir_ / "none.lut").string()), lfs(), Backend::Cpu, 8); });
  EXPECT_NE(e.find("none.lut"), std::string::npos) << e;
}

TEST_F(Refraction, ExplainListsTheTableAndReadsNothingElse) {
  Scene s = parse_scene_text(scene(table(1.5)), "/mem/scene.lfs");
  RenderOptions o;
  o.backend = Backend::Cpu;
  LightFieldMap m = lfs();
  SceneNeeds needs = analyze_scene(s, o, &m);
  ASSERT_EQ(needs.tables.size(), 1u);
  EXPECT_TRUE(needs.tables[0].table->nodes.empty());  // the header only, until the render
  EXPECT_TRUE(needs.operators.count("lut"));
  const std::string text = explain(s, needs, o);
  EXPECT_NE(text.find("ray table"), std::string::npos) << text;
  EXPECT_NE(text.find("refraction by a sphere of radius 0.3"), std::string::npos) << text;
}

// ---- Shadows ----------------------------------------------------------------------------------

class Shadows : public ::testing::Test {
 protected:
  // The receiver: an opaque white wall 2 m away. The occluder: a square card of half size 0.15
  // at z = -1.2 (alpha 1 inside, 0 outside). The light: a point up and to the right.
  static constexpr double kHalf = 0.15, kCardZ = -1.2, kWallZ = -2.0;
  static void SetUpTestSuite() {
    lfs_ = new LightFieldMap{
        {"/mem/wall.lf",
         plane_lightfield(-kWallZ, 1.5, 128, 3, 1.0, [](double, double) { return Rgba(1.0f); })},
        {"/mem/card.lf", plane_lightfield(-kCardZ, 1.0, 200, 3, 1.0, [](double X, double Y) {
           return std::abs(X) <= kHalf && std::abs(Y) <= kHalf ? Rgba(0.2f, 0.2f, 0.2f, 1.0f)
                                                               : Rgba(0.0f);
         })}};
  }
  static void TearDownTestSuite() { delete lfs_; }
  static LightFieldMap* lfs_;

  // The wall with the card's shadow from a light at `light` (a point, or with `soft` a lens of
  // lights summed over).
  static std::string scene(const std::string& light, bool soft) {
    std::string text =
        "lightfield wall = load(\"/mem/wall.lf\")\nlightfield card = load(\"/mem/card.lf\")\n"
        "render ";
    if (soft) {
      text += "sum(p in ";
      text += light;
      text += ") ";
    }
    text += "project((0, 0, 0), plane(center: (0, 0, -1), right: (0.4, 0, 0), up: (0, 0.4, 0)), ";
    text += "wall out warp(card, to_light(light: ";
    text += soft ? std::string("p") : light;
    text += ", receiver: wall)))\n";
    return text;
  }
};
LightFieldMap* Shadows::lfs_ = nullptr;

TEST_F(Shadows, HardShadowMatchesTheAnalyticOutline) {
  const Vec3 light(0.6, 0.8, 0.5);
  const std::string text = scene("(0.6, 0.8, 0.5)", false);
  const int size = 128;
  const Image cpu = render_backend(text, *lfs_, Backend::Cpu, size);
  const Image gpu = render_backend(text, *lfs_, Backend::Gpu, size);
  EXPECT_GE(psnr_rgba(gpu, cpu), 45.0);
  const Rect screen = Rect::from_center(Vec3(0, 0, -1), Vec3(0.4, 0, 0), Vec3(0, 0.4, 0));
  for (const Image* im : {&cpu, &gpu}) {
    int both = 0, either = 0, truth_count = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const Ray r = detail::pixel_ray(Vec3(0.0), screen, x, y, size, size);
        const Vec3 p = r.origin + (kWallZ / r.dir.z) * r.dir;               // on the wall
        const Vec3 q = p + (kCardZ - p.z) / (light.z - p.z) * (light - p);  // on the card's plane
        const bool truth = std::abs(q.x) <= kHalf && std::abs(q.y) <= kHalf;
        const bool shadow = im->at(x, y).a < 0.5f;
        both += truth && shadow;
        either += truth || shadow;
        truth_count += truth;
      }
    ASSERT_GT(truth_count, 300);  // the shadow is well inside the picture
    const double iou = double(both) / either;
    std::printf("hard shadow: intersection over union %.4f (%d shadow pixels)\n", iou, truth_count);
    EXPECT_GE(iou, 0.95);
  }
}

TEST_F(Shadows, SoftShadowPenumbraGrowsWithTheLight) {
  const int size = 96;
  int last_penumbra = -1;
  for (double extent : {0.05, 0.15, 0.3}) {
    const std::string e = std::to_string(extent);
    const std::string lens = "disk(center: (0.6, 0.8, 0.5), right: (" + e + ", 0, 0), up: (0, " +
                             e + ", 0), samples: 48)";
    const std::string text = scene(lens, true);
    const Image cpu = render_backend(text, *lfs_, Backend::Cpu, size);
    int penumbra = 0, umbra = 0;
    for (const auto& p : cpu.pixels) {
      penumbra += p.a > 0.05f && p.a < 0.95f;
      umbra += p.a <= 0.05f;
    }
    std::printf("light of half extent %.2f m: %d penumbra pixels, %d umbra pixels\n", extent,
                penumbra, umbra);
    EXPECT_GT(penumbra, last_penumbra);
    last_penumbra = penumbra;
    if (extent == 0.15) {
      const Image gpu = render_backend(text, *lfs_, Backend::Gpu, size);
      EXPECT_GE(psnr_rgba(gpu, cpu), 45.0);
    }
  }
}

TEST_F(Shadows, ReceiverGivesOnlyItsPlane) {
  // to_light()'s receiver needs its ST plane, not its views: a scene that only casts onto it
  // reads none of them.
  Scene s = parse_scene_text(
      "lightfield wall = load(\"/mem/wall.lf\")\nlightfield card = load(\"/mem/card.lf\")\n"
      "render project(warp(card, to_light(light: (0, 1, 0), receiver: wall)))\n",
      "/mem/scene.lfs");
  RenderOptions o;
  o.backend = Backend::Cpu;
  SceneNeeds needs = analyze_scene(s, o, lfs_);
  EXPECT_FALSE(needs.lightfields[0].views_read);
  EXPECT_TRUE(needs.lightfields[1].views_read);
  // The receiver must be a light field or an instance: a composite is refused at its place.
  std::string e = error_of([&] {
    parse_scene_text(
        "lightfield wall = load(\"/mem/wall.lf\")\nlightfield card = load(\"/mem/card.lf\")\n"
        "render project(warp(card, to_light(light: (0, 1, 0), receiver: card over wall)))\n",
        "/mem/scene.lfs");
  });
  EXPECT_NE(e.find("scene.lfs:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("receiver needs a loaded light field"), std::string::npos) << e;
}

}  // namespace
}  // namespace lf::test
