// The paper's figures as scenes (demo_figures.hpp): the synthetic stand-ins for the paper's
// captures, the glass ball's ray tables, and the loop that builds what a figure loads, writes its
// scene and renders it.
#include "demo_figures.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

#include "lf/error.hpp"
#include "lf/image.hpp"
#include "lf/lightfield.hpp"
#include "lf/raytable.hpp"

namespace lf::figures {

namespace {

// The scene texts, embedded from render/examples/ by render/app/CMakeLists.txt:
// kEmbeddedScenes[] = {{"fig1a_composite", "..."}, ...}.
struct EmbeddedScene {
  const char* stem;
  const char* text;
};
#include "figure_scenes.inc"

struct FigureEntry {
  const char* stem;
  const char* title;
};
// The paper's order. Each stem must have a scene in render/examples/ (the build embeds them).
constexpr FigureEntry kFigures[] = {
    {"fig1a_composite", "several turned, moved and twisted copies of the giraffe and the flower"},
    {"fig1b_selective_focus",
     "a wide aperture focused on the giraffe: the flower in front blurs, occlusions kept"},
    {"fig1c_glass_balls", "glass balls refracting the wall, focused on the image they form"},
    {"fig1d_soft_shadow", "the giraffe's soft shadow on the flower, the table and the wall"},
    {"fig2_operators", "over, in, out and atop of the flower and the giraffe"},
    {"fig4_refraction_highlight",
     "a glass ball: the wall refracted plus the window reflected, over the wall"},
    {"fig5_twist", "the giraffe as captured and twisted about its vertical axis"},
    {"fig6_pose", "pose correction: blend() bends the giraffe's neck toward the flower"},
    {"fig7_multifocal", "a multi-focal image: flower and giraffe sharp at their own depths"},
    {"fig8_soft_shadows", "a soft shadow of two occluders from 32 lights on a disk"},
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

Rgba rgb(float r, float g, float b) { return Rgba(r, g, b, 1.0f); }

SynthTexture texture(SynthTexture::Kind kind, Rgba c0, Rgba c1, double period) {
  SynthTexture t;
  t.kind = kind;
  t.color0 = c0;
  t.color1 = c1;
  t.period = period;
  return t;
}

SynthSphere sphere(Vec3 center, double radius, SynthTexture tex, double soft_edge, float shading) {
  SynthSphere s;
  s.center = center;
  s.radius = radius;
  s.texture = tex;
  s.soft_edge = soft_edge;
  s.shading = shading;
  return s;
}

// A strip from `from` to `to` (in the plane z), `half_width` across.
SynthPlane strip(Vec3 from, Vec3 to, double half_width, SynthTexture tex, double soft_edge) {
  const Vec3 along = 0.5 * (to - from);
  const Vec3 across = half_width * glm::normalize(Vec3(along.y, -along.x, 0.0));
  SynthPlane p;
  p.rect = Rect::from_center(0.5 * (from + to), across, along);
  p.texture = tex;
  p.soft_edge = soft_edge;
  return p;
}

// A camera grid on z = 0 (as render_capture places it) looking through any ST rectangle: the
// views are point samples of the scene's radiance along the rays from each camera through the
// pixel centres on `st`, so sampling the light field there reproduces them exactly.
struct GridCapture {
  int rows = 9, cols = 9;
  double spacing = 0.05;
  Rect st;
  int width = 64, height = 64;
  ColorSpace color_space = ColorSpace::Srgb;
  AlphaMode alpha = AlphaMode::Straight;  // what the views hold: Opaque only when they are
  std::string source;
};

LightFieldInfo grid_info(const GridCapture& g) {
  // render_capture's UV rectangle and view positions (its 1x1 views cost nothing).
  CaptureOptions c;
  c.rows = g.rows;
  c.cols = g.cols;
  c.spacing = g.spacing;
  c.width = 1;
  c.height = 1;
  c.color_space = g.color_space;
  c.source = g.source;
  LightFieldInfo info = render_capture(SynthScene{}, c).info;
  info.st = g.st;
  info.width = g.width;
  info.height = g.height;
  info.alpha = g.alpha;
  return info;
}

void write_grid_capture(const std::filesystem::path& dir, const SynthScene& scene,
                        const GridCapture& g, float alpha_scale = 1.0f) {
  const LightFieldInfo info = grid_info(g);
  write_lightfield(dir, info, [&](int i) {
    const Vec3 eye = info.camera_position(i);
    Image view(info.width, info.height);
    for (int y = 0; y < info.height; ++y) {
      for (int x = 0; x < info.width; ++x) {
        const Vec3 target = info.st.at((x + 0.5) / info.width, 1.0 - (y + 0.5) / info.height);
        Rgba c = scene.radiance(Ray{eye, target - eye});
        c.a *= alpha_scale;  // light without coverage (env.lf): the colour stays
        view.at(x, y) = c;
      }
    }
    return view;
  });
}

// The objects' camera array: 11x11 cameras 10 cm apart (UV half extent 0.55 m, so copies can be
// moved and turned by some 20 degrees and still be seen through the cameras), ST plane through
// the object at z = -1, 0.6 m square.
GridCapture object_capture(int view_size, const std::string& source) {
  GridCapture g;
  g.rows = g.cols = 11;
  g.spacing = 0.10;
  g.st = Rect::from_center(Vec3(0.0, 0.0, -1.0), Vec3(0.3, 0.0, 0.0), Vec3(0.0, 0.3, 0.0));
  g.width = g.height = view_size;
  g.source = source;
  return g;
}

void build_ball_table(const std::filesystem::path& file, bool reflect, const DataOptions& o) {
  SphereTableOptions t;
  t.sphere.center = kBallCenter;
  t.sphere.radius = kBallRadius;
  t.ior = reflect ? 1.0 : kBallIor;  // a mirror has no index; 1.0 as `lfedit lut sphere` says
  t.reflect = reflect;
  t.toward = Vec3(0.0);  // the viewer's side
  t.max_angle_deg = o.lut_max_angle;
  t.position_resolution = o.lut_positions;
  t.slope_resolution = o.lut_slopes;
  write_ray_table(file, build_sphere_table(t));
}

}  // namespace

SynthScene synth_flower() {
  SynthScene s;
  // About 0.3 m tall: a head of seven soft petals around a chequered centre at eye height, on a
  // stem whose foot is 0.26 m below the eye (on the table), with two leaves.
  const Vec3 head(0.0, 0.03, -1.0);
  const SynthTexture petal_tex =
      texture(SynthTexture::Kind::Rings, rgb(0.92f, 0.30f, 0.55f), rgb(0.98f, 0.70f, 0.82f), 0.009);
  for (int k = 0; k < 7; ++k) {
    const double a = 2.0 * std::numbers::pi * (k + 0.25) / 7.0;
    SynthSphere p = sphere(head + Vec3(0.05 * std::cos(a), 0.05 * std::sin(a), -0.01), 0.031,
                           petal_tex, 0.35, 0.45f);
    p.opacity = 0.96f;
    s.spheres.push_back(p);
  }
  s.spheres.push_back(sphere(head + Vec3(0.0, 0.0, 0.015), 0.026,
                             texture(SynthTexture::Kind::Checker, rgb(0.98f, 0.78f, 0.10f),
                                     rgb(0.80f, 0.42f, 0.05f), 0.009),
                             0.12, 0.5f));
  const SynthTexture green =
      texture(SynthTexture::Kind::Smooth, rgb(0.10f, 0.42f, 0.10f), rgb(0.30f, 0.65f, 0.20f), 0.04);
  s.planes.push_back(
      strip(Vec3(0.0, -0.26, -1.012), Vec3(0.0, head.y - 0.02, -1.012), 0.007, green, 0.003));
  for (int side : {-1, 1}) {
    const Vec3 base(0.0, -0.17 + 0.025 * side, -1.008);
    s.planes.push_back(strip(base, base + Vec3(0.085 * side, 0.045, 0.0), 0.015, green, 0.01));
  }
  return s;
}

SynthScene synth_giraffe() {
  SynthScene s;
  // A patched coat: tan patches with brown between them.
  const SynthTexture coat = texture(SynthTexture::Kind::Checker, rgb(0.90f, 0.68f, 0.32f),
                                    rgb(0.42f, 0.22f, 0.07f), 0.022);
  const SynthTexture dark =
      texture(SynthTexture::Kind::Solid, rgb(0.30f, 0.17f, 0.06f), rgb(0.30f, 0.17f, 0.06f), 1.0);
  s.spheres.push_back(sphere(Vec3(-0.045, -0.02, -1.0), 0.066, coat, 0.08, 0.5f));
  s.spheres.push_back(sphere(Vec3(0.045, -0.012, -1.0), 0.062, coat, 0.08, 0.5f));
  s.planes.push_back(strip(Vec3(0.07, 0.0, -0.995), Vec3(0.128, 0.205, -0.995), 0.02, coat, 0.006));
  s.spheres.push_back(sphere(Vec3(0.14, 0.215, -0.99), 0.032, coat, 0.1, 0.45f));
  s.spheres.push_back(sphere(
      Vec3(0.172, 0.203, -0.985), 0.02,
      texture(SynthTexture::Kind::Solid, rgb(0.85f, 0.66f, 0.42f), rgb(0.85f, 0.66f, 0.42f), 1.0),
      0.15, 0.4f));
  for (double x : {0.128, 0.148}) {
    s.planes.push_back(
        strip(Vec3(x, 0.235, -0.99), Vec3(x - 0.004, 0.268, -0.99), 0.004, dark, 0.002));
  }
  const double leg_x[] = {-0.085, -0.045, 0.04, 0.078};
  for (int k = 0; k < 4; ++k) {
    const double z = k % 2 == 0 ? -0.99 : -1.01;
    s.planes.push_back(
        strip(Vec3(leg_x[k], -0.26, z), Vec3(leg_x[k], -0.05, z), 0.0085, coat, 0.003));
  }
  s.planes.push_back(
      strip(Vec3(-0.105, 0.0, -1.005), Vec3(-0.125, -0.11, -1.005), 0.004, dark, 0.002));
  return s;
}

SynthScene synth_table() {
  SynthScene s;
  SynthPlane top;
  // Horizontal, 0.27 m below the eye, from 0.55 m to 1.8 m away (where the wall stands).
  top.rect = Rect{Vec3(-1.2, -0.27, -0.55), Vec3(2.4, 0.0, 0.0), Vec3(0.0, 0.0, -1.25)};
  top.texture =
      texture(SynthTexture::Kind::Checker, rgb(0.86f, 0.80f, 0.66f), rgb(0.55f, 0.30f, 0.20f), 0.1);
  s.planes.push_back(top);
  return s;
}

SynthScene synth_wall() {
  SynthScene s;
  SynthPlane wall;
  wall.rect = Rect::from_center(Vec3(0.0, 0.3, -1.8), Vec3(3.0, 0.0, 0.0), Vec3(0.0, 2.5, 0.0));
  wall.texture = texture(SynthTexture::Kind::Checker, rgb(0.80f, 0.78f, 0.72f),
                         rgb(0.30f, 0.42f, 0.62f), 0.12);
  s.planes.push_back(wall);
  s.background = rgb(0.05f, 0.05f, 0.06f);
  return s;
}

SynthScene synth_room() {
  SynthScene s;
  // Behind the viewer (+z), up and to the left: the window the ball reflects.
  SynthPlane window;
  window.rect = Rect::from_center(Vec3(-1.6, 1.5, 2.0), Vec3(0.7, 0.0, 0.0), Vec3(0.0, 0.5, 0.0));
  window.texture =
      texture(SynthTexture::Kind::Solid, rgb(1.0f, 0.97f, 0.9f), rgb(1.0f, 0.97f, 0.9f), 1.0);
  window.soft_edge = 0.25;
  s.planes.push_back(window);
  s.background = rgb(0.025f, 0.025f, 0.03f);
  return s;
}

const std::vector<FigureScene>& figure_scenes() {
  static const std::vector<FigureScene> scenes = [] {
    std::vector<FigureScene> out;
    for (const FigureEntry& e : kFigures) {
      const std::string stem = e.stem;
      const auto it = std::find_if(std::begin(kEmbeddedScenes), std::end(kEmbeddedScenes),
                                   [&](const EmbeddedScene& s) { return stem == s.stem; });
      LF_CHECK(it != std::end(kEmbeddedScenes), "figure " + stem + " has no embedded scene");
      out.push_back({stem.substr(0, stem.find('_')), stem, e.title, it->text});
    }
    return out;
  }();
  return scenes;
}

const FigureScene& find_figure(const std::string& name) {
  std::string known;
  for (const FigureScene& f : figure_scenes()) {
    if (f.name == name || f.stem == name) return f;
    known += (known.empty() ? "" : ", ") + f.name;
  }
  throw Error("--figure: no figure '" + name + "'; the figures are " + known + " (or all)");
}

std::vector<std::string> datasets_of(const FigureScene& figure) {
  std::vector<std::string> out;
  const std::string& t = figure.text;
  for (size_t at = t.find("\"data/"); at != std::string::npos; at = t.find("\"data/", at + 1)) {
    // Skip mentions in comments: the quote must not follow a '#' on its line.
    const size_t line = t.rfind('\n', at);
    const size_t hash = t.find('#', line == std::string::npos ? 0 : line);
    if (hash != std::string::npos && hash < at) continue;
    const size_t end = t.find('"', at + 1);
    if (end == std::string::npos) break;
    const std::string name = t.substr(at + 6, end - at - 6);
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  return out;
}

void build_dataset(const std::filesystem::path& data_dir, const std::string& name,
                   const DataOptions& o) {
  std::filesystem::create_directories(data_dir);
  const std::filesystem::path out = data_dir / name;
  const int n = o.view_size;
  if (name == "flower.lf") {
    write_grid_capture(out, synth_flower(), object_capture(n, "synthetic:flower"));
  } else if (name == "giraffe.lf") {
    write_grid_capture(out, synth_giraffe(), object_capture(n, "synthetic:giraffe"));
  } else if (name == "table.lf") {
    // The table top lies in its ST plane, so every camera sees the same texel there: three by
    // three cameras 0.5 m apart are enough, and any eye near them reads it without ghosts.
    GridCapture g;
    g.rows = g.cols = 3;
    g.spacing = 0.5;
    g.st = synth_table().planes[0].rect;
    g.width = 2 * n;
    g.height = n;
    g.alpha = AlphaMode::Opaque;  // the ST rectangle is the table top: every texel is on it
    g.source = "synthetic:table";
    write_grid_capture(out, synth_table(), g);
  } else if (name == "background.lf") {
    // The wall in its ST plane; cameras 1.5 m apart (UV half extent 2.25 m) so that rays bent
    // by the glass ball, which cross z = 0 far from the viewer, still read it.
    GridCapture g;
    g.rows = g.cols = 3;
    g.spacing = 1.5;
    g.st = Rect::from_center(Vec3(0.0, 0.3, -1.8), Vec3(1.6, 0.0, 0.0), Vec3(0.0, 1.6, 0.0));
    g.width = g.height = 2 * n;
    g.alpha = AlphaMode::Opaque;
    g.source = "synthetic:wall";
    write_grid_capture(out, synth_wall(), g);
  } else if (name == "env.lf") {
    // The room behind the viewer: ST plane at z = +2 where the window is; reflected rays leave
    // the ball toward the viewer and cross z = 0 anywhere within 2.5 m (everything the room
    // shows lies in the ST plane, so three by three cameras see it whole). Its alpha is 1/64: it is
    // light added to the ball, not something in front of it, so apply(add, refracted,
    // reflected) keeps the ball's alpha near 1.
    GridCapture g;
    g.rows = g.cols = 3;
    g.spacing = 1.7;
    g.st = Rect::from_center(Vec3(0.0, 0.0, 2.0), Vec3(3.0, 0.0, 0.0), Vec3(0.0, 3.0, 0.0));
    g.width = g.height = n;
    g.color_space = ColorSpace::Linear;
    g.alpha = AlphaMode::Premultiplied;
    g.source = "synthetic:room";
    write_grid_capture(out, synth_room(), g, 1.0f / 64.0f);
  } else if (name == "ambient.lf") {
    // Uniform grey seen by every ray near the scene: 2x2 views of 4x4 texels spanning 100 m.
    SynthScene grey;
    grey.background = rgb(0.3f, 0.3f, 0.3f);
    GridCapture g;
    g.rows = g.cols = 2;
    g.spacing = 50.0;
    g.st = Rect::from_center(Vec3(0.0, 0.0, -1.0), Vec3(50.0, 0.0, 0.0), Vec3(0.0, 50.0, 0.0));
    g.width = g.height = 4;
    g.alpha = AlphaMode::Opaque;
    g.source = "synthetic:ambient";
    write_grid_capture(out, grey, g);
  } else if (name == "refr.lut" || name == "refl.lut") {
    build_ball_table(out, name == "refl.lut", o);
  } else {
    throw Error("figures: no data file '" + name +
                "' (known: flower.lf, giraffe.lf, table.lf, background.lf, env.lf, ambient.lf, "
                "refr.lut, refl.lut)");
  }
}

std::vector<FigureVariant> figure_variants(const FigureScene& figure) {
  if (figure.name == "fig8") return {{"_hard", {"light_radius=0"}}};
  return {};
}

std::vector<FigureResult> make_figures(const std::filesystem::path& figures_dir,
                                       const std::vector<std::string>& names,
                                       const FigureRunOptions& options,
                                       const std::function<void(const std::string&)>& say) {
  std::vector<const FigureScene*> chosen;
  auto choose = [&](const FigureScene* f) {
    if (std::find(chosen.begin(), chosen.end(), f) == chosen.end()) chosen.push_back(f);
  };
  for (const std::string& n : names) {
    if (n == "all") {
      for (const FigureScene& f : figure_scenes()) choose(&f);
    } else {
      choose(&find_figure(n));
    }
  }
  std::filesystem::create_directories(figures_dir);
  RenderOptions ro;
  ro.width = ro.height = options.size;
  ro.quiet = true;
  ro.backend = options.backend;
  std::set<std::string> built;
  std::vector<FigureResult> results;
  for (const FigureScene* f : chosen) {
    // The data this scene loads, each file once per run.
    for (const std::string& d : datasets_of(*f)) {
      if (built.count(d) != 0) continue;
      const auto t0 = std::chrono::steady_clock::now();
      build_dataset(figures_dir / "data", d, options.data);
      built.insert(d);
      say("figures: data/" + d + " (" + fixed(seconds_since(t0), 2) + " s)");
    }
    FigureResult r;
    r.figure = f;
    r.scene = figures_dir / (f->stem + ".lfs");
    write_file_atomic(r.scene, f->text);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<FigureVariant> renders = {{"", {}}};
    for (const FigureVariant& v : figure_variants(*f)) renders.push_back(v);
    for (const FigureVariant& v : renders) {
      const Image im = render_scene_file(r.scene, ro, v.assignments);
      r.pictures.push_back(figures_dir / (f->stem + v.suffix + ".png"));
      write_image(r.pictures.back(), im);
    }
    r.seconds = seconds_since(t0);
    std::string pictures;
    for (const auto& p : r.pictures) {
      pictures += (pictures.empty() ? "" : ", ") + p.filename().string();
    }
    say("figures: " + f->name + ": " + f->stem + ".lfs -> " + pictures + " (" +
        fixed(r.seconds, 2) + " s): " + f->title);
    results.push_back(std::move(r));
  }
  return results;
}

}  // namespace lf::figures
