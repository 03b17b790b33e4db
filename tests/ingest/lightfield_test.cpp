// LightField sampling: exact texels at pixel centres, hand-computed quadrilinear weights,
// clamping, misses and parallel rays, tiny grids, views_at_uv, alpha 0 texels, and loading.
#include "lf/lightfield.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ingest_support.hpp"
#include "lf/error.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

Rgba pattern(int v, int x, int y) {
  return Rgba(0.05f * v + 0.01f * x, 0.5f - 0.02f * y, 0.003f * x * y, 1.0f);
}

TEST(LightFieldSample, PixelCentresReproduceTexelsExactly) {
  for (ColorSpace space : {ColorSpace::Linear, ColorSpace::Srgb}) {
    const LightFieldInfo info = grid_info(3, 4, 7, 5, space);
    auto lf = make_lf(info, pattern);
    for (int v = 0; v < info.view_count(); ++v) {
      for (int y = 0; y < info.height; ++y) {
        for (int x = 0; x < info.width; ++x) {
          const Rgba t = lf->texel(v, x, y);
          const double a = (x + 0.5) / info.width, b = 1.0 - (y + 0.5) / info.height;
          ASSERT_EQ(lf->sample_view(v, a, b), t) << v << " " << x << " " << y;
          ASSERT_EQ(lf->sample(pixel_ray(info, v, x, y)), t) << v << " " << x << " " << y;
        }
      }
    }
  }
}

TEST(LightFieldSample, EightBitStorageHoldsSrgbCodesOfPremultipliedColour) {
  const LightFieldInfo info = grid_info(1, 1, 2, 1, ColorSpace::Srgb);
  const float* table = srgb8_to_linear_table();
  auto lf = make_lf(info, [&](int, int x, int) {
    return x == 0 ? Rgba(table[200], table[10], 0.0f, 1.0f) : Rgba(table[100], 0, 0, 0.4f);
  });
  EXPECT_EQ(lf->texel(0, 0, 0), Rgba(table[200], table[10], 0.0f, 1.0f));
  // Premultiplied colour is what is encoded (an sRGB texture of premultiplied values).
  EXPECT_EQ(lf->texel(0, 1, 0).r, table[100]);
  EXPECT_EQ(lf->texel(0, 1, 0).a, 102.0f / 255.0f);
  EXPECT_EQ(lf->bytes_loaded(), size_t(2 * 4));
}

TEST(LightFieldSample, QuadrilinearEqualsHandComputedWeights) {
  // 2x2 cameras, 2x2 texels; each texel value is distinct.
  const LightFieldInfo info = grid_info(2, 2, 2, 2);
  auto texel = [](int v, int x, int y) {
    return Rgba(float(v) + 0.1f * x + 0.01f * y, 1.0f, 0.0f, 1.0f);
  };
  auto lf = make_lf(info, texel);
  // UV point 30% of the way from column 0 to column 1 and 60% from row 0 to row 1.
  const double a = 0.25 + 0.3 * 0.5, b = 0.75 - 0.6 * 0.5;
  // ST point (0.4, 0.7): texel coordinates x = 0.4 * 2 - 0.5 = 0.3, y = 0.3 * 2 - 0.5 = 0.1.
  const Vec3 eye = info.uv.at(a, b), target = info.st.at(0.4, 0.7);
  const Rgba got = lf->sample(Ray{eye, target - eye});
  double want = 0.0;
  const double wc[2] = {0.7, 0.3}, wr[2] = {0.4, 0.6}, wx[2] = {0.7, 0.3}, wy[2] = {0.9, 0.1};
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c)
      for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x)
          want += wr[r] * wc[c] * wy[y] * wx[x] * texel(r * 2 + c, x, y).r;
  EXPECT_NEAR(got.r, want, 1e-6);
  EXPECT_NEAR(got.g, 1.0, 1e-6);  // the weights sum to 1
  EXPECT_NEAR(got.a, 1.0, 1e-6);
  // The same through sample_view, view by view.
  Rgba by_view(0.0f);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c)
      by_view += float(wr[r] * wc[c]) * lf->sample_view(r * 2 + c, 0.4, 0.7);
  EXPECT_NEAR(got.r, by_view.r, 1e-6);
}

TEST(LightFieldSample, ClampsToOutermostCamerasAndEdgeTexels) {
  const LightFieldInfo info = grid_info(2, 3, 4, 4);
  auto lf = make_lf(info, pattern);
  // Inside the UV rectangle but left of and above the outermost cameras: camera 0 alone.
  const Vec3 eye = info.uv.at(0.02, 0.98);
  const Vec3 target = info.st.at((1 + 0.5) / 4.0, 1.0 - (2 + 0.5) / 4.0);
  EXPECT_EQ(lf->sample(Ray{eye, target - eye}), lf->texel(0, 1, 2));
  // Within the half-texel border of the ST rectangle: the edge texel.
  EXPECT_EQ(lf->sample_view(4, 0.01, 0.995), lf->texel(4, 0, 0));
  EXPECT_EQ(lf->sample_view(4, 1.0, 0.0), lf->texel(4, 3, 3));
  // Outside the unit square: clear.
  EXPECT_EQ(lf->sample_view(4, 1.01, 0.5), Rgba(0.0f));
  EXPECT_EQ(lf->sample_view(4, 0.5, -0.01), Rgba(0.0f));
}

TEST(LightFieldSample, MissesAndParallelRaysAreClear) {
  const LightFieldInfo info = grid_info(3, 3, 4, 4);
  auto lf = make_lf(info, [](int, int, int) { return Rgba(0.5f, 0.4f, 0.3f, 1.0f); });
  const Vec3 centre = info.uv.at(0.5, 0.5);
  EXPECT_EQ(lf->sample(Ray{centre, Vec3(0, 0, -1)}), Rgba(0.5f, 0.4f, 0.3f, 1.0f));
  // Parallel to both planes.
  EXPECT_EQ(lf->sample(Ray{centre, Vec3(1, 0.3, 0)}), Rgba(0.0f));
  // Zero and non-finite directions.
  EXPECT_EQ(lf->sample(Ray{centre, Vec3(0)}), Rgba(0.0f));
  EXPECT_EQ(lf->sample(Ray{centre, Vec3(std::numeric_limits<double>::quiet_NaN(), 0, -1)}),
            Rgba(0.0f));
  // Misses the UV rectangle (starts outside it, parallel to the axis).
  EXPECT_EQ(lf->sample(Ray{Vec3(0.5, 0, 0), Vec3(0, 0, -1)}), Rgba(0.0f));
  // Meets the UV rectangle but leaves the ST rectangle (steep ray).
  EXPECT_EQ(lf->sample(Ray{centre, Vec3(0.6, 0, -1)}), Rgba(0.0f));

  // A tilted ST plane: a ray parallel to it (but not to UV) is clear.
  LightFieldInfo tilted = grid_info(3, 3, 4, 4);
  tilted.st = Rect{Vec3(-0.5, -0.5, -1.0), Vec3(1.0, 0.0, -1.0), Vec3(0.0, 1.0, 0.0)};
  auto lt = make_lf(tilted, [](int, int, int) { return Rgba(1.0f); });
  EXPECT_EQ(lt->sample(Ray{centre, Vec3(1.0, 0.0, -1.0)}), Rgba(0.0f));
  EXPECT_NEAR(lt->sample(Ray{centre, Vec3(0.1, 0.0, -1.0)}).a, 1.0f, 1e-6);
}

TEST(LightFieldSample, TinyGrids) {
  // 1x1: every ray through the UV and ST rectangles reads the one view.
  const LightFieldInfo one = grid_info(1, 1, 3, 3);
  auto l1 = make_lf(one, pattern);
  const Vec3 off = one.uv.at(0.9, 0.1);
  const Vec3 t = one.st.at(0.5, 0.5);
  EXPECT_EQ(l1->sample(Ray{off, t - off}), l1->texel(0, 1, 1));
  // 1xN: half way between two cameras is the mean of the two views.
  const LightFieldInfo row = grid_info(1, 4, 2, 2);
  auto l4 = make_lf(row, pattern);
  const Vec3 mid = 0.5 * (row.camera_position(1) + row.camera_position(2));
  const Vec3 px = row.st.at(0.25, 0.75);  // the centre of texel (0, 0)
  const Rgba got = l4->sample(Ray{mid, px - mid});
  const Rgba want = 0.5f * (l4->texel(1, 0, 0) + l4->texel(2, 0, 0));
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], 1e-6);
  // Nx1 as well.
  const LightFieldInfo column = grid_info(3, 1, 2, 2);
  auto l3 = make_lf(column, pattern);
  const Vec3 q = column.uv.at(0.5, 1.0 / 3.0);  // half way between rows 1 (b = 1/2) and 2 (1/6)
  EXPECT_NEAR(l3->sample(Ray{q, px - q}).r, 0.5 * (l3->texel(1, 0, 0).r + l3->texel(2, 0, 0).r),
              1e-6);
  // 1-pixel views: every ray inside the ST rectangle reads that pixel.
  const LightFieldInfo dot = grid_info(2, 2, 1, 1);
  auto ld = make_lf(dot, pattern);
  const Vec3 eye = dot.camera_position(3);
  for (double s : {0.0, 0.3, 0.99}) {
    const Vec3 p = dot.st.at(s, 1.0 - s);
    EXPECT_EQ(ld->sample(Ray{eye, p - eye}), ld->texel(3, 0, 0));
  }
}

TEST(LightFieldViewsAtUv, OneAtACameraTwoOnAGridLineFourBetween) {
  const LightFieldInfo info = grid_info(3, 3, 2, 2);
  auto lf = make_lf(info, pattern);
  for (int v = 0; v < 9; ++v) {
    EXPECT_EQ(lf->views_at_uv(info.views[v].a, info.views[v].b), std::vector<int>{v});
  }
  // A ray through camera 4 computed in floating point still reads exactly one view.
  const Vec3 c4 = info.camera_position(4);
  const Vec3 from = c4 + Vec3(0.3, -0.1, 1.7);
  auto h = intersect_plane(Ray{from, c4 - from}, info.uv);
  ASSERT_TRUE(h);
  EXPECT_EQ(lf->views_at_uv(h->a, h->b), std::vector<int>{4});
  EXPECT_EQ(lf->views_at_uv(0.5, 0.6), (std::vector<int>{1, 4}));
  EXPECT_EQ(lf->views_at_uv(0.4, 0.6), (std::vector<int>{0, 1, 3, 4}));
  EXPECT_EQ(lf->views_at_uv(0.9, 0.1), (std::vector<int>{8}));  // beyond the last camera
  EXPECT_TRUE(lf->views_at_uv(1.2, 0.5).empty());
  EXPECT_TRUE(lf->views_at_uv(0.5, -0.1).empty());
  EXPECT_TRUE(lf->views_at_uv(std::numeric_limits<double>::quiet_NaN(), 0.5).empty());
}

TEST(LightFieldSample, OnlyTouchesTheViewsViewsAtUvNames) {
  // Open from disk, load just the views pruning asks for, and sample: no other view is needed.
  const fs::path dir = scratch_dir();
  const LightFieldInfo info = grid_info(3, 3, 4, 4, ColorSpace::Srgb);
  write_lightfield(dir / "g.lf", info, make_views(info, pattern));
  auto lf = LightField::open(dir / "g.lf");
  EXPECT_EQ(lf->views_loaded(), 0);
  EXPECT_EQ(lf->bytes_loaded(), 0u);
  const double a = 0.4, b = 0.6;
  const auto needed = lf->views_at_uv(a, b);
  lf->load_views(needed, Channels::Rgba);
  EXPECT_EQ(lf->views_loaded(), 4);
  EXPECT_EQ(lf->bytes_loaded(), size_t(4 * 4 * 4 * 4));
  const Vec3 eye = info.uv.at(a, b), t = info.st.at(0.3, 0.3);
  const Rgba got = lf->sample(Ray{eye, t - eye});
  EXPECT_GT(got.a, 0.99f);
  // A ray needing an unloaded view is a bug of the caller, reported as such.
  const Vec3 far = info.camera_position(8);
  EXPECT_THROW(lf->sample(Ray{far, t - far}), InternalError);
}

TEST(LightFieldTexels, AlphaZeroTexelsHoldNoColour) {
  for (ColorSpace space : {ColorSpace::Linear, ColorSpace::Srgb}) {
    const LightFieldInfo info = grid_info(1, 1, 3, 1, space);
    auto lf = make_lf(info, [](int, int x, int) {
      if (x == 0) return Rgba(0.3f, 0.2f, 0.1f, 0.0f);        // "additive" premultiplied colour
      if (x == 1) return Rgba(0.001f, 0.001f, 0.0f, 0.001f);  // alpha rounds to 0 in 8 bits
      return Rgba(0.25f, 0.0f, 0.0f, 0.5f);
    });
    EXPECT_EQ(lf->texel(0, 0, 0), Rgba(0.0f));
    if (space == ColorSpace::Srgb) {
      EXPECT_EQ(lf->texel(0, 1, 0), Rgba(0.0f));
    } else {
      EXPECT_EQ(lf->texel(0, 1, 0), Rgba(0.001f, 0.001f, 0.0f, 0.001f));
    }
    EXPECT_NEAR(lf->texel(0, 2, 0).r, 0.25f, 2e-3);
  }
  // The same for a premultiplied EXR view on disk.
  const fs::path dir = scratch_dir();
  LightFieldInfo info = grid_info(1, 1, 2, 1, ColorSpace::Linear);
  Image view(2, 1);
  view.at(0, 0) = Rgba(0.5f, 0.25f, 0.125f, 0.0f);
  view.at(1, 0) = Rgba(0.25f, 0.25f, 0.25f, 0.5f);
  write_lightfield(dir / "z.lf", info, {view});
  auto lf = LightField::open(dir / "z.lf");
  lf->load_all_views(Channels::Rgba);
  EXPECT_EQ(lf->texel(0, 0, 0), Rgba(0.0f));
  EXPECT_EQ(lf->texel(0, 1, 0), Rgba(0.25f, 0.25f, 0.25f, 0.5f));
}

TEST(LightFieldTexels, NonFiniteViewsAreRejectedNamingTheView) {
  const LightFieldInfo info = grid_info(2, 2, 3, 3);
  auto views = make_views(info, pattern);
  views[2].at(1, 2).b = std::numeric_limits<float>::infinity();
  try {
    LightField::from_views(info, views);
    FAIL() << "expected an lf::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("view 2 (row 1, col 0): pixel (1, 2) channel B"),
              std::string::npos)
        << e.what();
  }
  // On disk: a view whose EXR holds +Inf (1e6 overflows half precision).
  const fs::path dir = scratch_dir();
  views[2].at(1, 2).b = 1e6f;
  write_lightfield(dir / "inf.lf", info, views);
  auto lf = LightField::open(dir / "inf.lf");
  try {
    lf->load_all_views(Channels::Rgba);
    FAIL() << "expected an lf::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("r001_c000.exr: pixel (1, 2) channel B is infinite"),
              std::string::npos)
        << e.what();
  }
}

TEST(LightFieldLoad, WrongSizedOrMissingViewsNameTheFile) {
  const fs::path dir = scratch_dir();
  const LightFieldInfo info = grid_info(2, 2, 4, 4, ColorSpace::Srgb);
  write_lightfield(dir / "s.lf", info, make_views(info, pattern));
  write_image(dir / "s.lf" / "views" / "r000_c001.png", Image(5, 4, Rgba(1.0f)));
  fs::remove(dir / "s.lf" / "views" / "r001_c001.png");
  auto lf = LightField::open(dir / "s.lf");
  try {
    lf->load_views({1}, Channels::Rgba);
    FAIL() << "expected an lf::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("r000_c001.png: the view is 5x4 but lightfield.json "
                                         "says 4x4"),
              std::string::npos)
        << e.what();
  }
  try {
    lf->load_views({3}, Channels::Rgba);
    FAIL() << "expected an lf::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("r001_c001.png: cannot read image: no such file"),
              std::string::npos)
        << e.what();
  }
  lf->load_views({0, 0, 2}, Channels::Rgba);
  EXPECT_EQ(lf->views_loaded(), 2);
}

TEST(LightFieldLoad, RgbSkipsPremultipliedAlphaAndRgbaReloadsIt) {
  const fs::path dir = scratch_dir();
  const LightFieldInfo info = grid_info(1, 2, 2, 2, ColorSpace::Linear);
  write_lightfield(dir / "p.lf", info,
                   make_views(info, [](int, int, int) { return Rgba(0.25f, 0.125f, 0.0f, 0.5f); }));
  auto lf = LightField::open(dir / "p.lf");
  ASSERT_EQ(lf->info().alpha, AlphaMode::Premultiplied);
  lf->load_all_views(Channels::Rgb);
  EXPECT_EQ(lf->texel(0, 0, 0), Rgba(0.25f, 0.125f, 0.0f, 1.0f));  // colour as stored
  lf->load_all_views(Channels::Rgba);
  EXPECT_EQ(lf->texel(0, 0, 0), Rgba(0.25f, 0.125f, 0.0f, 0.5f));
}

TEST(LightFieldLoad, ViewImageRoundTripsThroughDisk) {
  const fs::path dir = scratch_dir();
  const LightFieldInfo info = grid_info(2, 2, 6, 3, ColorSpace::Srgb);
  auto mem = make_lf(info, [](int v, int x, int y) {
    const float a = (x + 1) / 6.0f;
    return Rgba(0.3f * a, 0.1f * v * a, 0.05f * y * a, a);
  });
  std::vector<Image> views;
  for (int v = 0; v < 4; ++v) views.push_back(mem->view_image(v));
  write_lightfield(dir / "r.lf", info, views);
  auto disk = LightField::open(dir / "r.lf");
  disk->load_all_views(Channels::Rgba);
  // 8-bit storage of the same premultiplied values, re-derived from straight 8-bit PNGs: within
  // a code or so of sRGB.
  for (int v = 0; v < 4; ++v) {
    EXPECT_LE(max_abs_diff(disk->view_image(v), mem->view_image(v)), 0.01f) << v;
  }
}

}  // namespace
}  // namespace lf::test
