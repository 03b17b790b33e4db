// Analytic scenes (textured planes and spheres with soft alpha edges) and their light field
// captures: the ground truth of the renderer tests and the data of the demo.
#include "lf/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "files.hpp"
#include "lf/error.hpp"
#include "parallel.hpp"

namespace lf {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Rgba mix(const Rgba& a, const Rgba& b, double t) { return a + float(t) * (b - a); }

Rgba premultiply(const Rgba& straight, float alpha) {
  const float a = std::clamp(straight.a * alpha, 0.0f, 1.0f);
  return Rgba(straight.r * a, straight.g * a, straight.b * a, a);
}

struct Hit {
  double t;
  Rgba color;  // premultiplied
};

// The front-most root t > 0 of a plane or sphere, with its premultiplied colour; alpha 0 hits
// are dropped.
void hit_plane(const SynthPlane& plane, const Ray& ray, std::vector<Hit>& hits) {
  const auto h = intersect_plane(ray, plane.rect);
  if (!h || !(h->t > 0.0) || h->a < 0.0 || h->a > 1.0 || h->b < 0.0 || h->b > 1.0) return;
  const double width = glm::length(plane.rect.right);
  const double height = glm::length(plane.rect.up);
  float edge = 1.0f;
  if (plane.soft_edge > 0.0) {
    const double inside =
        std::min(std::min(h->a, 1.0 - h->a) * width, std::min(h->b, 1.0 - h->b) * height);
    edge = float(std::clamp(inside / plane.soft_edge, 0.0, 1.0));
  }
  const Rgba c = premultiply(plane.texture.at(h->a * width, h->b * height), plane.opacity * edge);
  if (c.a > 0.0f) hits.push_back({h->t, c});
}

void hit_sphere(const SynthSphere& s, const Ray& ray, std::vector<Hit>& hits) {
  if (!(s.radius > 0.0)) return;
  const double dd = glm::dot(ray.dir, ray.dir);
  if (!(dd > 0.0)) return;
  const Vec3 oc = ray.origin - s.center;
  // Closest approach of the line to the centre; measured directly (not via the discriminant)
  // so the silhouette distance keeps its precision for grazing rays.
  const double t_close = -glm::dot(oc, ray.dir) / dd;
  const double dist = glm::length(oc + t_close * ray.dir);
  if (!(dist < s.radius)) return;
  const double half_chord = std::sqrt(std::max(0.0, s.radius * s.radius - dist * dist) / dd);
  double t = t_close - half_chord;
  if (!(t > 0.0)) t = t_close + half_chord;  // the eye is inside the sphere
  if (!(t > 0.0)) return;                    // the sphere is behind the eye

  float edge = 1.0f;
  if (s.soft_edge > 0.0) {
    const double inner = (1.0 - std::min(s.soft_edge, 1.0)) * s.radius;
    if (dist > inner) edge = float(std::clamp((s.radius - dist) / (s.radius - inner), 0.0, 1.0));
  }
  Vec3 n = oc + t * ray.dir;
  const double len = glm::length(n);
  n = len > 0.0 ? n / len : Vec3(0.0, 0.0, 1.0);
  const double longitude = std::atan2(n.x, n.z);
  const double latitude = std::asin(std::clamp(n.y, -1.0, 1.0));
  Rgba straight = s.texture.at(longitude * s.radius, latitude * s.radius);
  if (s.shading != 0.0f) {
    static const Vec3 light = glm::normalize(Vec3(-0.4, 0.5, 1.0));
    const float lit = float(std::max(0.0, glm::dot(n, light)));
    const float factor = 1.0f - s.shading + s.shading * lit;
    straight.r *= factor;
    straight.g *= factor;
    straight.b *= factor;
  }
  const Rgba c = premultiply(straight, s.opacity * edge);
  if (c.a > 0.0f) hits.push_back({t, c});
}

std::vector<Hit> collect_hits(const SynthScene& scene, const Ray& ray) {
  std::vector<Hit> hits;
  if (!finite(ray.origin) || !finite(ray.dir)) return hits;
  for (const auto& p : scene.planes) hit_plane(p, ray, hits);
  for (const auto& s : scene.spheres) hit_sphere(s, ray, hits);
  std::sort(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.t < y.t; });
  return hits;
}

bool finite_rgba(const Rgba& c) {
  return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && std::isfinite(c.a);
}

}  // namespace

Rgba SynthTexture::at(double u, double v) const {
  if (kind == Kind::Solid || !(period > 0.0) || !std::isfinite(u) || !std::isfinite(v)) {
    return color0;
  }
  switch (kind) {
    case Kind::Checker: {
      const long long i = (long long)std::floor(u / period) + (long long)std::floor(v / period);
      return (i & 1) == 0 ? color0 : color1;
    }
    case Kind::Rings: {
      const long long i = (long long)std::floor(std::sqrt(u * u + v * v) / period);
      return (i & 1) == 0 ? color0 : color1;
    }
    case Kind::Smooth: {
      // A few sines of wavelength around `period`, at angles that do not line up with the
      // axes: band-limited (the capture is not aliased) but with detail in every direction.
      const double x = kTwoPi * u / period, y = kTwoPi * v / period;
      const double s = 0.40 * std::sin(x + 0.3) + 0.30 * std::sin(0.8 * y + 1.7) +
                       0.20 * std::sin(0.6 * x + 0.9 * y + 0.5) +
                       0.10 * std::sin(1.3 * x - 0.7 * y + 2.1);
      return mix(color0, color1, 0.5 + 0.5 * s);
    }
    case Kind::Solid:
      break;
  }
  return color0;
}

Rgba SynthScene::radiance(const Ray& ray) const {
  if (!finite(ray.origin) || !finite(ray.dir) || glm::dot(ray.dir, ray.dir) == 0.0) {
    return Rgba(0.0f);
  }
  Rgba sum(0.0f);
  for (const Hit& h : collect_hits(*this, ray)) {
    sum += (1.0f - sum.a) * h.color;  // front to back: sum over h
    if (sum.a >= 1.0f) break;
  }
  if (background && sum.a < 1.0f) sum += (1.0f - sum.a) * premultiply(*background, 1.0f);
  return finite_rgba(sum) ? sum : Rgba(0.0f);
}

double SynthScene::depth(const Ray& ray) const {
  const auto hits = collect_hits(*this, ray);
  if (hits.empty()) return std::numeric_limits<double>::infinity();
  return hits.front().t * glm::length(ray.dir);
}

Image render_capture_view(const SynthScene& scene, const LightFieldInfo& info, int i) {
  LF_CHECK(i >= 0 && i < info.view_count(), "render_capture_view: no such view");
  const Vec3 eye = info.camera_position(i);
  Image view(info.width, info.height);
  // A parallel_for inside a worker (write_lightfield's) runs serially on it.
  parallel_for(0, size_t(info.height), [&](size_t row) {
    const int y = int(row);
    for (int x = 0; x < info.width; ++x) {
      const Vec3 target = info.st.at((x + 0.5) / info.width, 1.0 - (y + 0.5) / info.height);
      view.at(x, y) = scene.radiance(Ray{eye, target - eye});
    }
  });
  return view;
}

LightFieldInfo write_synthetic_capture(const std::filesystem::path& dir, const SynthScene& scene,
                                       const CaptureOptions& options, bool opaque, bool quiet) {
  // The geometry of the capture without its views: one texel each, then the real size.
  CaptureOptions small = options;
  small.width = small.height = 1;
  LightFieldInfo info = render_capture(scene, small).info;
  info.width = options.width;
  info.height = options.height;
  info.alpha = opaque ? AlphaMode::Opaque
                      : (options.color_space == ColorSpace::Srgb ? AlphaMode::Straight
                                                                 : AlphaMode::Premultiplied);
  write_lightfield(
      dir, info,
      [&](int i) {
        Image view = render_capture_view(scene, info, i);
        if (opaque && !std::all_of(view.pixels.begin(), view.pixels.end(),
                                   [](const Rgba& p) { return p.a == 1.0f; }))
          throw Error(dir.string() + ": synthetic view " + std::to_string(i) +
                      " has alpha below 1 but the capture was to be opaque");
        return view;
      },
      quiet);
  return read_manifest(dir / "lightfield.json");
}

Capture render_capture(const SynthScene& scene, const CaptureOptions& o) {
  auto bad = [](const std::string& what) { return Error("synthetic capture: " + what); };
  if (o.rows < 1 || o.cols < 1) throw bad("rows and cols must be at least 1");
  if (o.width < 1 || o.height < 1) throw bad("width and height must be at least 1");
  if (!(o.spacing > 0.0) || !std::isfinite(o.spacing)) throw bad("spacing must be positive");
  if (!(o.st_depth > 0.0) || !std::isfinite(o.st_depth)) {
    throw bad("st_depth must be positive (the ST plane lies in front of the cameras)");
  }
  if (!(o.st_half_width > 0.0) || !(o.st_half_height > 0.0) || !std::isfinite(o.st_half_width) ||
      !std::isfinite(o.st_half_height)) {
    throw bad("st_half_width and st_half_height must be positive");
  }

  Capture cap;
  LightFieldInfo& info = cap.info;
  info.rows = o.rows;
  info.cols = o.cols;
  info.width = o.width;
  info.height = o.height;
  info.uv = Rect{Vec3(-0.5 * o.cols * o.spacing, -0.5 * o.rows * o.spacing, 0.0),
                 Vec3(o.cols * o.spacing, 0.0, 0.0), Vec3(0.0, o.rows * o.spacing, 0.0)};
  info.st = Rect::from_center(Vec3(0.0, 0.0, -o.st_depth), Vec3(o.st_half_width, 0.0, 0.0),
                              Vec3(0.0, o.st_half_height, 0.0));
  info.color_space = o.color_space;
  info.provenance.source = o.source;
  info.provenance.tool = "lfedit synthetic capture";
  for (int row = 0; row < o.rows; ++row) {
    for (int col = 0; col < o.cols; ++col) {
      ViewInfo v;
      v.row = row;
      v.col = col;
      v.a = (col + 0.5) / o.cols;
      v.b = 1.0 - (row + 0.5) / o.rows;
      v.file = view_file_name(row, col, o.color_space);
      info.views.push_back(v);
    }
  }

  // Each pixel is the ray from the camera through the pixel's centre on the ST plane, computed
  // with the same expressions a reader would use (camera_position, st.at), so that sampling the
  // light field along that ray reproduces the pixel.
  cap.views.resize(info.views.size());
  parallel_for(0, info.views.size(),
               [&](size_t i) { cap.views[i] = render_capture_view(scene, info, int(i)); });

  const bool opaque = std::all_of(cap.views.begin(), cap.views.end(), [](const Image& v) {
    return std::all_of(v.pixels.begin(), v.pixels.end(), [](const Rgba& p) { return p.a == 1.0f; });
  });
  // The alpha mode of the files write_lightfield would make: PNG straight, EXR premultiplied.
  info.alpha =
      opaque ? AlphaMode::Opaque
             : (o.color_space == ColorSpace::Srgb ? AlphaMode::Straight : AlphaMode::Premultiplied);
  return cap;
}

SynthScene synth_checker_plane(double depth, double half_extent, double period) {
  SynthPlane plane;
  plane.rect = Rect::from_center(Vec3(0.0, 0.0, -depth), Vec3(half_extent, 0.0, 0.0),
                                 Vec3(0.0, half_extent, 0.0));
  plane.texture.kind = SynthTexture::Kind::Checker;
  plane.texture.color0 = Rgba(0.85f, 0.78f, 0.62f, 1.0f);  // warm ivory
  plane.texture.color1 = Rgba(0.06f, 0.12f, 0.30f, 1.0f);  // deep blue
  plane.texture.period = period;
  SynthScene scene;
  scene.planes.push_back(plane);
  return scene;
}

SynthScene synth_spheres() {
  SynthScene scene;
  SynthSphere front;
  front.center = Vec3(-0.12, 0.04, -0.8);
  front.radius = 0.15;
  front.texture.kind = SynthTexture::Kind::Rings;
  front.texture.color0 = Rgba(0.90f, 0.35f, 0.08f, 1.0f);  // orange
  front.texture.color1 = Rgba(0.98f, 0.85f, 0.45f, 1.0f);  // pale gold
  front.texture.period = 0.03;
  front.soft_edge = 0.12;
  front.shading = 0.5f;
  SynthSphere back;
  back.center = Vec3(0.14, -0.05, -1.3);
  back.radius = 0.25;
  back.texture.kind = SynthTexture::Kind::Checker;
  back.texture.color0 = Rgba(0.10f, 0.55f, 0.55f, 1.0f);  // teal
  back.texture.color1 = Rgba(0.92f, 0.95f, 0.92f, 1.0f);  // off-white
  back.texture.period = 0.06;
  back.soft_edge = 0.08;
  back.shading = 0.5f;
  scene.spheres = {front, back};
  return scene;
}

SynthScene synth_backdrop() {
  SynthScene scene;
  SynthPlane wall;
  // Wide enough to fill every view of a default capture (and of much wider ones).
  wall.rect = Rect::from_center(Vec3(0.0, 0.0, -2.0), Vec3(3.0, 0.0, 0.0), Vec3(0.0, 3.0, 0.0));
  wall.texture.kind = SynthTexture::Kind::Smooth;
  wall.texture.color0 = Rgba(0.08f, 0.16f, 0.35f, 1.0f);  // dusk blue
  wall.texture.color1 = Rgba(0.75f, 0.62f, 0.42f, 1.0f);  // sand
  wall.texture.period = 0.35;
  SynthPlane card;
  // Turned 12 degrees in its plane so its edges do not line up with the pixel grid.
  const double angle = 12.0 * std::numbers::pi / 180.0;
  const Vec3 right = 0.24 * Vec3(std::cos(angle), std::sin(angle), 0.0);
  const Vec3 up = 0.17 * Vec3(-std::sin(angle), std::cos(angle), 0.0);
  card.rect = Rect::from_center(Vec3(0.05, 0.02, -1.0), right, up);
  card.texture.kind = SynthTexture::Kind::Checker;
  card.texture.color0 = Rgba(0.95f, 0.93f, 0.88f, 1.0f);
  card.texture.color1 = Rgba(0.70f, 0.08f, 0.10f, 1.0f);  // crimson
  card.texture.period = 0.04;
  card.soft_edge = 0.015;
  scene.planes = {wall, card};
  scene.background = Rgba(0.02f, 0.02f, 0.03f, 1.0f);  // opaque for rays past the wall's edge
  return scene;
}

}  // namespace lf
