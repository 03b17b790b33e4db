// `lfedit bench lut`: ray tables against the direct trace through the sphere they sample.
//
// The scene: a synthetic light field of a checkered plane at z = -3 (its ST plane is the checker
// itself, so every view holds the same texels and sampling it is exact up to the texels), seen
// through the canonical pinhole past a glass sphere off the axis. The reference image traces
// each pixel's ray through the sphere exactly (trace_sphere) and samples the background along
// the ray that leaves it, or along the pixel's own ray where it misses: what
// `project(warp(bg, lut(T)) over bg)` means. The table image does the same with
// sample_ray_table. Per resolution: the table's size and build time, the lookup loop's time on
// the CPU, and the PSNR of the table image against the reference (all pixels, and the sphere's
// pixels only), the median angle between the table's and the trace's outgoing rays, the
// index-1 table against the background seen directly, and a mirror sphere's table against its
// trace.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <optional>
#include <sstream>

#include "args.hpp"
#include "bench.hpp"
#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/raytable.hpp"
#include "lf/render.hpp"
#include "lf/synthetic.hpp"
#include "parallel.hpp"
#include "render_commands.hpp"

namespace lf {

namespace {

using Clock = std::chrono::steady_clock;

struct Resolution {
  int positions, slopes;
};

// "8,12,32x16": N is N positions and N slopes; AxB is A positions and B slopes.
std::vector<Resolution> parse_sizes(const std::string& text) {
  std::vector<Resolution> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    const size_t x = item.find('x');
    Resolution r;
    if (x == std::string::npos) {
      r.positions = r.slopes = parse_positive_int(item, "--sizes");
    } else {
      r.positions = parse_positive_int(item.substr(0, x), "--sizes");
      r.slopes = parse_positive_int(item.substr(x + 1), "--sizes");
    }
    out.push_back(r);
  }
  if (out.empty())
    throw Error("--sizes: expected resolutions such as 8,16,32x16, got '" + text + "'");
  return out;
}

// The bench's scene.
const Vec3 kSphereCenter(0.15, 0.05, -1.5);
constexpr double kSphereRadius = 0.3;
constexpr double kIor = 1.5;

std::shared_ptr<LightField> background() {
  CaptureOptions cap;
  // Two by two cameras 4 m apart: a UV rectangle of +-4 m, wide enough for the lines the sphere
  // bends (they are read where they cross the planes, whatever their origin).
  cap.rows = cap.cols = 2;
  cap.spacing = 4.0;
  cap.st_depth = 3.0;
  cap.st_half_width = cap.st_half_height = 4.5;
  cap.width = cap.height = 512;
  cap.source = "synthetic:bench-lut";
  const SynthScene plane = synth_checker_plane(3.0, 4.5, 0.2);
  Capture capture = render_capture(plane, cap);
  return LightField::from_views(capture.info, std::move(capture.views));
}

// The pixel ray of the canonical pinhole (render/lang/LANGUAGE.md, "Projection").
Ray pixel_ray(int x, int y, int w, int h) {
  return Ray{Vec3(0.0), Vec3(2.0 * (x + 0.5) / w - 1.0, 1.0 - 2.0 * (y + 0.5) / h, -1.0)};
}

// One image of `warp(bg, F) over bg` by a per-ray map F (`bend` replaces the ray and returns true
// on a hit; false: F gives no ray), and the rays it produced. Returns the loop's milliseconds.
template <typename Bend>
double render_by(const LightField& bg, int w, int h, Bend bend, Image* image,
                 std::vector<Ray>* rays, std::vector<char>* hits) {
  *image = Image(w, h);
  rays->assign(size_t(w) * size_t(h), Ray{});
  hits->assign(size_t(w) * size_t(h), 0);
  const auto t0 = Clock::now();
  parallel_for(0, size_t(h), [&](size_t y) {
    for (int x = 0; x < w; ++x) {
      const Ray pixel = pixel_ray(x, int(y), w, h);
      Ray r = pixel;
      const size_t p = y * size_t(w) + size_t(x);
      const bool hit = bend(r);
      (*hits)[p] = hit ? 1 : 0;
      (*rays)[p] = r;
      // warp(bg, F) over bg: where the bent ray leaves the light field (clear), or misses, the
      // background along the pixel's own ray shows.
      const Rgba behind = bg.sample(pixel);
      if (!hit) {
        image->at(x, int(y)) = behind;
        continue;
      }
      const Rgba front = bg.sample(r);
      image->at(x, int(y)) = front + behind * (1.0f - front.a);
    }
  });
  return seconds_since(t0) * 1000.0;
}

// PSNR over the pixels where `mask` is set (the sphere's), as psnr_srgb computes it.
double masked_psnr(const Image& a, const Image& b, const std::vector<char>& mask) {
  size_t n = 0;
  for (char m : mask) n += m != 0;
  if (n == 0) return NAN;
  Image ma(int(n), 1), mb(int(n), 1);
  size_t k = 0;
  for (size_t p = 0; p < mask.size(); ++p)
    if (mask[p]) {
      ma.pixels[k] = a.pixels[p];
      mb.pixels[k] = b.pixels[p];
      ++k;
    }
  return psnr_srgb(ma, mb);
}

// The median angle in degrees between the two ray sets' directions where both hit.
double median_angle_deg(const std::vector<Ray>& a, const std::vector<char>& ha,
                        const std::vector<Ray>& b, const std::vector<char>& hb) {
  std::vector<double> angles;
  for (size_t p = 0; p < a.size(); ++p) {
    if (!ha[p] || !hb[p]) continue;
    const double c = glm::dot(glm::normalize(a[p].dir), glm::normalize(b[p].dir));
    angles.push_back(std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / 3.14159265358979323846);
  }
  return median(angles);
}

struct Reference {
  Image image;
  std::vector<Ray> rays;
  std::vector<char> hits;
  double ms = 0.0;
};

Reference trace_reference(const LightField& bg, int w, int h, double ior, bool reflect) {
  Reference r;
  const Sphere sphere{kSphereCenter, kSphereRadius};
  r.ms = render_by(
      bg, w, h,
      [&](Ray& ray) {
        const std::optional<Ray> out = trace_sphere(sphere, ior, reflect, ray);
        if (out) ray = *out;
        return out.has_value();
      },
      &r.image, &r.rays, &r.hits);
  return r;
}

// The independent reference: the sphere refracting a picture 5 m square on the plane z = -3
// (an analytic pattern, no light field), the exit ray found in the plane of incidence from the
// angles alone (Snell's sin θi = n sin θt, a chord of 2R cos θt, each surface turning the ray
// by θi − θt toward the centre), not by the library's trace.
Vec3 picture_at(const Ray& r) {
  const Vec3 d = glm::normalize(r.dir);
  if (!(d.z < -1e-9)) return Vec3(0.0);
  const Vec3 p = r.origin + ((-3.0 - r.origin.z) / d.z) * d;
  if (!(std::abs(p.x) <= 2.5 && std::abs(p.y) <= 2.5)) return Vec3(0.0);
  const double u = 6.0 * p.x, v = 6.0 * p.y;
  const double c = 0.5 + 0.25 * std::sin(3.1 * u) * std::cos(2.3 * v) +
                   0.2 * double((int(std::floor(u)) + int(std::floor(v))) & 1);
  return Vec3(c, 0.5 * c + 0.25 * std::sin(7.0 * p.x), 1.0 - c);
}

std::optional<Ray> refract_by_angles(const Ray& ray, double ior) {
  const Vec3 centre = kSphereCenter;
  const double radius = kSphereRadius;
  const Vec3 u = glm::normalize(ray.dir);
  const Vec3 m = ray.origin - centre;
  const Vec3 h = m - glm::dot(m, u) * u;  // from the centre to the line's nearest point
  const double b = glm::length(h);
  if (!(b < radius)) return std::nullopt;
  const Vec3 out_from_centre = b > 0.0 ? h / b : Vec3(0.0);
  const double ti = std::asin(b / radius), tt = std::asin(std::sin(ti) / ior);
  const Vec3 entry = centre + b * out_from_centre - radius * std::cos(ti) * u;
  const auto turned = [&](double a) {
    return std::cos(a) * u - std::sin(a) * out_from_centre;  // toward the centre by a
  };
  const Vec3 exit = entry + 2.0 * radius * std::cos(tt) * turned(ti - tt);
  return Ray{exit, turned(2.0 * (ti - tt))};
}

// PSNR of the table's picture image against the angles' one.
double picture_psnr(const RayTable& table, int w, int h) {
  double se = 0.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Ray pixel = pixel_ray(x, y, w, h);
      const std::optional<Ray> exact = refract_by_angles(pixel, kIor);
      const Vec3 want = picture_at(exact ? *exact : pixel);
      Ray r = pixel;
      const Vec3 got = picture_at(sample_ray_table(table, r) ? r : pixel);
      const Vec3 e = got - want;
      se += glm::dot(e, e) / 3.0;
    }
  const double mse = se / (double(w) * double(h));
  return mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : 200.0;
}

struct LutRow {
  Resolution res{};
  double mb = 0, build_s = 0, lookup_ms = 0, psnr = 0, psnr_sphere = 0, angle_deg = 0,
         picture_psnr = 0, identity_psnr = 0, reflect_psnr = 0, reflect_angle_deg = 0;
  double cpu_ms = NAN, cpu_psnr = NAN, gpu_ms = NAN, gpu_psnr = NAN;
};

constexpr const char* kBgPath = "/lfedit-bench/bg.lf";

// `project(warp(bg, lut(T)) over bg)` through the renderer: the median of `repeats` frames after
// a warm-up one (start-up, the table's and views' reading, not counted), and the last image.
double time_render(const std::filesystem::path& table, const LightFieldMap& lfs, Backend backend,
                   int w, int h, int repeats, Image* image) {
  const std::string text = std::string("lightfield bg = load(\"") + kBgPath +
                           "\")\nrender project(warp(bg, lut(\"" + table.string() +
                           "\")) over bg)\n";
  RenderOptions ro;
  ro.width = w;
  ro.height = h;
  ro.quiet = true;
  ro.backend = backend;
  const Scene scene = parse_scene_text(text, "/lfedit-bench/bench-lut.lfs");
  SceneNeeds needs = analyze_scene(scene, ro, &lfs);
  load_needed_views(needs, true);
  std::vector<double> ms;
  if (backend == Backend::Cpu) {
    *image = render_cpu(scene, needs, ro);  // warm-up
    for (int k = 0; k < repeats; ++k) {
      RenderStats st;
      *image = render_cpu(scene, needs, ro, &st);
      ms.push_back(st.seconds * 1000.0);
    }
  } else {
    RenderStats st;
    GpuRenderer gpu(scene, needs, ro, &st);
    *image = gpu.draw(&st);  // warm-up
    st.draw_ms.clear();
    for (int k = 0; k < repeats; ++k) *image = gpu.draw(&st);
    ms = st.draw_ms;
  }
  return median(ms);
}

}  // namespace

int run_bench_lut(const std::vector<std::string>& argv) {
  const Args args(argv, {"--sizes", "--size"}, {});
  if (!args.positional().empty())
    throw Error("bench lut: unexpected argument '" + args.positional()[0] + "'");
  int w = 256, h = 256;
  if (const auto s = args.value("--size")) parse_size(*s, "--size", &w, &h);
  {
    // The size's range and its images' memory, before any work (an absurd --size was a
    // std::bad_alloc).
    RenderOptions size;
    size.width = w;
    size.height = h;
    size.check();
  }
  const std::vector<Resolution> sizes = parse_sizes(args.value("--sizes").value_or(
      "8,12,16,24x4,32,48x4,48,64x4,96x2,96x4,96x10,128x4,160x4,192x4"));
  const bool quiet = args.flag("--quiet");
  // Every resolution checked before the work starts.
  for (const Resolution& r : sizes) {
    SphereTableOptions o;
    o.sphere = Sphere{kSphereCenter, kSphereRadius};
    o.position_resolution = r.positions;
    o.slope_resolution = r.slopes;
    try {
      o.check();
    } catch (const Error& e) {
      throw Error(std::string("--sizes: ") + e.what());
    }
  }

  const std::shared_ptr<LightField> bg = background();
  const LightFieldMap lfs{{kBgPath, bg}};
  const TempDir scratch("bench-lut");  // the tables the renderer reads
  std::string gpu_note;                // why the GPU columns are empty, when they are
  const Reference refraction = trace_reference(*bg, w, h, kIor, false);
  const Reference direct = trace_reference(*bg, w, h, 1.0, false);  // index 1: no bending
  const Reference mirror = trace_reference(*bg, w, h, 1.0, true);
  // The background seen along the pixel rays themselves, what an index-1 sphere must give.
  Reference plain;
  plain.ms = render_by(
      *bg, w, h, [](Ray&) { return false; }, &plain.image, &plain.rays, &plain.hits);
  size_t sphere_pixels = 0;
  for (char c : refraction.hits) sphere_pixels += c != 0;

  Progress progress("tables", sizes.size() * 3, quiet);
  std::vector<LutRow> rows;
  for (const Resolution& res : sizes) {
    LutRow row;
    row.res = res;
    auto table_for = [&](double ior, bool reflect, double* build_s) {
      SphereTableOptions o;
      o.sphere = Sphere{kSphereCenter, kSphereRadius};
      o.ior = ior;
      o.reflect = reflect;
      o.position_resolution = res.positions;
      o.slope_resolution = res.slopes;
      const auto t0 = Clock::now();
      RayTable t = build_sphere_table(o);
      if (build_s) *build_s = seconds_since(t0);
      progress.advance();
      return t;
    };
    auto lookup = [&](const RayTable& t, Reference* out, int repeats) {
      std::vector<double> ms;
      for (int k = 0; k < repeats; ++k)
        ms.push_back(render_by(
            *bg, w, h, [&](Ray& ray) { return sample_ray_table(t, ray); }, &out->image, &out->rays,
            &out->hits));
      out->ms = median(ms);
    };
    {
      const RayTable t = table_for(kIor, false, &row.build_s);
      row.mb = double(kRayTableHeaderBytes + t.payload_bytes()) / 1e6;
      Reference img;
      lookup(t, &img, 5);
      row.lookup_ms = img.ms;
      row.psnr = psnr_srgb(img.image, refraction.image);
      row.psnr_sphere = masked_psnr(img.image, refraction.image, refraction.hits);
      row.angle_deg = median_angle_deg(img.rays, img.hits, refraction.rays, refraction.hits);
      row.picture_psnr = picture_psnr(t, w, h);
      // The same table through the renderer, on both backends.
      const std::filesystem::path file = scratch.path() / "t.lut";
      write_ray_table(file, t);
      Image rendered;
      row.cpu_ms = time_render(file, lfs, Backend::Cpu, w, h, 3, &rendered);
      row.cpu_psnr = psnr_srgb(rendered, refraction.image);
      if (gpu_note.empty()) {
        try {
          row.gpu_ms = time_render(file, lfs, Backend::Gpu, w, h, 5, &rendered);
          row.gpu_psnr = psnr_srgb(rendered, refraction.image);
        } catch (const Error& e) {
          gpu_note = e.what();
        }
      }
      std::filesystem::remove(file);
    }
    {
      const RayTable t = table_for(1.0, false, nullptr);
      Reference img;
      lookup(t, &img, 1);
      row.identity_psnr = psnr_srgb(img.image, plain.image);
    }
    {
      const RayTable t = table_for(1.0, true, nullptr);
      Reference img;
      lookup(t, &img, 1);
      row.reflect_psnr = psnr_srgb(img.image, mirror.image);
      row.reflect_angle_deg = median_angle_deg(img.rays, img.hits, mirror.rays, mirror.hits);
    }
    rows.push_back(row);
  }
  progress.finish();

  std::ostringstream t;
  t << "lfedit bench lut: " << worker_count() << " CPU threads; " << w << "x" << h
    << " canonical pinhole; a checkered plane at z = -3 (2x2 views of 512x512, 8-bit) seen past "
       "a sphere at (0.15, 0.05, -1.5), radius 0.3 ("
    << sphere_pixels << " of its pixels); tables facing the eye, max angle 30 degrees\n";
  t << "reference: the exact trace per pixel (" << fmt(refraction.ms, 1)
    << " ms for the image, index 1.5); PSNR of the table image against it; index 1 against the "
       "background seen directly (exact trace of index 1 against it: "
    << fmt(psnr_srgb(direct.image, plain.image), 2) << " dB)\n\n";
  t << std::right << std::setw(10) << "nodes" << std::setw(10) << "MB" << std::setw(9) << "build s"
    << std::setw(11) << "lookup ms" << std::setw(11) << "refr dB" << std::setw(12) << "sphere dB"
    << std::setw(11) << "refr deg" << std::setw(10) << "pic dB" << std::setw(11) << "ior1 dB"
    << std::setw(11) << "mirror dB" << std::setw(11) << "mirror deg" << std::setw(10) << "cpu ms"
    << std::setw(9) << "cpu dB" << std::setw(10) << "gpu ms" << std::setw(9) << "gpu dB\n";
  for (const LutRow& r : rows) {
    const std::string name = std::to_string(r.res.positions) + "," + std::to_string(r.res.slopes);
    t << std::setw(10) << name << std::setw(10) << fmt(r.mb, 1) << std::setw(9) << fmt(r.build_s, 2)
      << std::setw(11) << fmt(r.lookup_ms, 1) << std::setw(11) << fmt(r.psnr, 2) << std::setw(12)
      << fmt(r.psnr_sphere, 2) << std::setw(11) << fmt(r.angle_deg, 4) << std::setw(10)
      << fmt(r.picture_psnr, 2) << std::setw(11) << fmt(r.identity_psnr, 2) << std::setw(11)
      << fmt(r.reflect_psnr, 2) << std::setw(11) << fmt(r.reflect_angle_deg, 4) << std::setw(10)
      << fmt(r.cpu_ms, 1) << std::setw(9) << fmt(r.cpu_psnr, 2) << std::setw(10) << fmt(r.gpu_ms, 1)
      << std::setw(9) << fmt(r.gpu_psnr, 2) << "\n";
  }
  t << "\nnodes: positions,slopes per axis. refr/sphere dB: the index-1.5 table image against "
       "the trace, over all pixels / the sphere's; deg: median angle between the table's and "
       "the trace's outgoing rays over the sphere's pixels; pic dB: the table over an analytic "
       "picture 5 m square at z = -3 against an independent trace (the exit ray from the "
       "angles of incidence and refraction, not the library's trace); lookup ms: the lookup loop "
       "(table "
       "+ background sample per pixel) on the CPU, median of 5; cpu/gpu: lfedit's renderer "
       "drawing project(warp(bg, lut(T)) over bg), ms per frame (median of 3 / 5 after a "
       "warm-up; start-up and reading the table not counted) and PSNR against the trace.\n";
  if (!gpu_note.empty()) t << "GPU: none (" << gpu_note << ")\n";
  t << gpu_description() << "\n";
  std::fputs(t.str().c_str(), stdout);
  return 0;
}

}  // namespace lf
