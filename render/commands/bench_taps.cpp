// What a render benchmark row would cost elsewhere: the OpenCV shift-and-sum a user would write
// instead of lfedit (the homography of each lens sample's eye, from the light field's geometry),
// and the tap limit, a GL program on the same device that does only the texture taps the row
// needs, so that the renderer's distance from the device's physical limit shows.
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "bench.hpp"
#include "field_program.hpp"
#include "glsl_gen.hpp"
#include "gpu_context.hpp"
#include "gpu_direct.hpp"
#include "gpu_texture.hpp"
#include "ir.hpp"
#include "lf/error.hpp"
#include "lf/scene.hpp"
#include "parallel.hpp"

namespace lf {

namespace {

using Clock = std::chrono::steady_clock;

// Row-major 3x3 product a * b.
Homography multiply(const Homography& a, const Homography& b) {
  Homography c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        c[size_t(3 * i + j)] += a[size_t(3 * i + k)] * b[size_t(3 * k + j)];
  return c;
}

}  // namespace

Homography view_homography(const Vec3& eye, const Rect& screen, int width, int height,
                           const Rect& st, int view_width, int view_height) {
  // The ray of screen point (a, b) is eye + t D with D = (screen.origin - eye) + a right + b up,
  // linear in (a, b, 1). It meets the ST plane (normal n, origin S) at t = c / (n.D), c = n.(S -
  // eye), so Q - S = e + c D / (n.D) with e = eye - S, and (n.D)(Q - S) = (n.D) e + c D is
  // linear in (a, b, 1) too: the ST coordinates are its dot products with the duals of st's
  // right and up (the rows of the inverse Gram matrix), divided by n.D.
  const Vec3 n = st.normal();
  LF_CHECK(glm::dot(n, n) > 0.0, "view_homography: a degenerate ST plane");
  const DualBasis dual = dual_basis(st);
  const Vec3& dual_right = dual.right;
  const Vec3& dual_up = dual.up;
  const Vec3 columns[3] = {screen.right, screen.up, screen.origin - eye};
  const double c = glm::dot(n, st.origin - eye);
  const Vec3 e = eye - st.origin;
  Homography to_st{};  // (a, b, 1) -> (sa w, sb w, w)
  for (int j = 0; j < 3; ++j) {
    const double nd = glm::dot(n, columns[j]);
    const Vec3 q = nd * e + c * columns[j];
    to_st[size_t(j)] = glm::dot(dual_right, q);
    to_st[size_t(3 + j)] = glm::dot(dual_up, q);
    to_st[size_t(6 + j)] = nd;
  }
  // Output pixel -> screen (a, b): a = (x + 0.5) / width, b = 1 - (y + 0.5) / height.
  const Homography from_pixel = {1.0 / width,        0.0, 0.5 / width, 0.0, -1.0 / height,
                                 1.0 - 0.5 / height, 0.0, 0.0,         1.0};
  // ST (a, b) -> view pixel: a * view_width - 0.5, (1 - b) * view_height - 0.5.
  const Homography to_pixel = {double(view_width), 0.0, -0.5, 0.0, -double(view_height),
                               view_height - 0.5,  0.0, 0.0,  1.0};
  Homography h = multiply(to_pixel, multiply(to_st, from_pixel));
  if (h[8] != 0.0) {
    const double s = 1.0 / h[8];
    for (double& v : h) v *= s;
  }
  return h;
}

std::array<double, 2> apply_homography(const Homography& h, double x, double y) {
  const double w = h[6] * x + h[7] * y + h[8];
  if (w == 0.0) return {NAN, NAN};
  return {(h[0] * x + h[1] * y + h[2]) / w, (h[3] * x + h[4] * y + h[5]) / w};
}

bool is_affine(const Homography& h, int width, int height) {
  return h[8] != 0.0 && std::abs(h[6]) * width + std::abs(h[7]) * height <= 1e-12 * std::abs(h[8]);
}

ShiftSumPlan plan_shift_and_sum(const std::string& scene_text, const LightFieldMap& lfs, int width,
                                int height) {
  Scene scene = parse_scene_text(scene_text, "/lfedit-bench/shift-and-sum.lfs");
  RenderOptions ro;
  ro.width = width;
  ro.height = height;
  ro.quiet = true;
  ro.backend = Backend::Cpu;  // the OpenCV peer reads the needed views from memory: decode them
  SceneNeeds needs = analyze_scene(scene, ro, &lfs);
  load_needed_views(needs, true);
  detail::EvalContext cx{&scene, &needs, true};

  const ir::Node& root = *scene.render;
  std::vector<detail::LensSample> samples;
  const ir::Node* project = &root;
  if (root.op == ir::Op::Sum) {
    samples = detail::eval_lens(cx, root.lens(), detail::Env{});
    project = &root.body();
  } else {
    samples.push_back({Vec3(0.0), 1.0});
  }
  if (project->op != ir::Op::Project || project->field().op != ir::Op::Load)
    throw Error(
        "bench: the shift-and-sum takes `sum(i in LENS) project(i, SCREEN, L)` or "
        "`project(EYE, SCREEN, L)` with L a loaded light field");
  const int index = project->field().lightfield_index();
  ShiftSumPlan plan;
  plan.lf = needs.lightfields[size_t(index)].lf;
  plan.views = needs.lightfields[size_t(index)].views;
  plan.width = width;
  plan.height = height;
  plan.lens_samples = int(samples.size());
  const LightFieldInfo& info = plan.lf->info();
  const Rect& uv = info.uv;
  const Vec3 normal = glm::normalize(uv.normal());
  const int depth = root.op == ir::Op::Sum ? root.depth() : 0;
  detail::Env env;
  env.lens.assign(size_t(depth) + 1, Vec3(0.0));
  for (const auto& sample : samples) {
    env.lens[size_t(depth)] = sample.point;
    const Vec3 eye = detail::eval_vec(cx, project->eye(), env);
    const Rect screen = detail::eval_plane(cx, project->screen(), env);
    const double extent =
        std::max({glm::length(uv.right), glm::length(uv.up), glm::length(eye - uv.origin), 1.0});
    if (std::abs(glm::dot(eye - uv.origin, normal)) > 1e-9 * extent)
      throw Error("bench: the shift-and-sum needs every eye on the light field's UV plane");
    const auto hit = intersect_plane(Ray{eye, normal}, uv);
    int views[4];
    float weights[4];
    const int n = hit ? plan.lf->uv_taps(hit->a, hit->b, views, weights) : 0;
    const Homography h =
        view_homography(eye, screen, width, height, info.st, info.width, info.height);
    for (int k = 0; k < n; ++k)
      if (weights[k] > 0.0f)
        plan.taps.push_back(
            {views[k], sample.weight * weights[k], h, int(&sample - samples.data())});
  }
  return plan;
}

// ---------------------------------------------------------------------------------------------
// The OpenCV shift-and-sum

struct ShiftAndSum::Impl {
  std::shared_ptr<LightField> lf;
  std::vector<cv::Mat> views;  // CV_32FC4, linear premultiplied; empty until needed

  void make_views(const ShiftSumPlan& plan) {
    views.resize(size_t(lf->info().view_count()));
    std::set<int> wanted;
    for (const auto& t : plan.taps)
      if (views[size_t(t.view)].empty()) wanted.insert(t.view);
    const std::vector<int> list(wanted.begin(), wanted.end());
    parallel_for(0, list.size(), [&](size_t k) {
      const Image im = lf->view_image(list[k]);
      cv::Mat m(im.height, im.width, CV_32FC4);
      std::memcpy(m.data, im.pixels.data(), im.pixels.size() * sizeof(Rgba));
      views[size_t(list[k])] = m;
    });
  }

  Image render(const ShiftSumPlan& plan) {
    cv::setNumThreads(worker_count());
    const cv::Size size(plan.width, plan.height);
    cv::Mat acc(size, CV_32FC4, cv::Scalar::all(0.0)), warped;
    for (const auto& t : plan.taps) {
      const cv::Mat& src = views[size_t(t.view)];
      const Homography& h = t.to_view;
      const int flags = cv::INTER_LINEAR | cv::WARP_INVERSE_MAP;
      if (is_affine(h, plan.width, plan.height)) {
        const cv::Matx23d m(h[0], h[1], h[2], h[3], h[4], h[5]);
        cv::warpAffine(src, warped, m, size, flags, cv::BORDER_CONSTANT, cv::Scalar::all(0.0));
      } else {
        const cv::Matx33d m(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]);
        cv::warpPerspective(src, warped, m, size, flags, cv::BORDER_CONSTANT, cv::Scalar::all(0.0));
      }
      cv::scaleAdd(warped, t.weight, acc, acc);
    }
    Image out(plan.width, plan.height);
    std::memcpy(out.pixels.data(), acc.data, out.pixels.size() * sizeof(Rgba));
    return out;
  }
};

ShiftAndSum::ShiftAndSum(std::shared_ptr<LightField> lf) : impl_(std::make_unique<Impl>()) {
  impl_->lf = std::move(lf);
}

ShiftAndSum::~ShiftAndSum() = default;

Image ShiftAndSum::render(const ShiftSumPlan& plan) {
  LF_CHECK(plan.lf == impl_->lf, "ShiftAndSum::render of another light field's plan");
  impl_->make_views(plan);
  return impl_->render(plan);
}

double ShiftAndSum::time(const ShiftSumPlan& plan, int repeats, Image* image) {
  Image frame = render(plan);  // warm-up (and the float views, once)
  std::vector<double> ms;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = Clock::now();
    frame = impl_->render(plan);
    ms.push_back(seconds_since(t0) * 1000.0);
  }
  if (image) *image = std::move(frame);
  return median(ms);
}

// ---------------------------------------------------------------------------------------------
// The tap limit

namespace {

// One lens sample of the tap-limit program: its taps (1, 2 or 4: bilinear over the cameras),
// each a layer and a weight at the sample's coordinate (plus the view's corner in its layer where
// views share layers).
struct TapSample {
  float offset[2] = {0, 0};  // added to the coordinate of gl_FragCoord
  float layer[4] = {0, 0, 0, 0};
  float weight[4] = {0, 0, 0, 0};
  float corner[8] = {0, 0, 0, 0, 0, 0, 0, 0};  // per tap, in texture coordinates
  int taps = 0;
};

// The fragment shader of one draw: samples [begin, end), every number a constant (the form the
// renderer's direct path takes, gpu_direct.hpp: on llvmpipe a loop over a uniform block costs
// more than the taps it reads), so nothing but the taps and their sum is left to time.
std::string tap_shader(const std::vector<TapSample>& samples, size_t begin, size_t end,
                       bool corners, const float ds[2], const float dt[2]) {
  auto vec2_of = [](float x, float y) {
    return "vec2(" + gpu::glsl_float(x) + ", " + gpu::glsl_float(y) + ")";
  };
  std::ostringstream s;
  s << "#version 450 core\n"
    << "layout(binding = 0) uniform sampler2DArray u_views;\n"
    << "layout(location = 0) out vec4 o_color;\n"
    << "void main() {\n"
    << "  vec2 p = gl_FragCoord.xy;\n"
    << "  vec2 st = vec2(dot(" << vec2_of(ds[0], ds[1]) << ", p), dot(" << vec2_of(dt[0], dt[1])
    << ", p));\n"
    << "  vec4 sum = vec4(0.0);\n";
  for (size_t k = begin; k < end; ++k) {
    const TapSample& t = samples[k];
    s << "  {\n    vec2 xy = st + " << vec2_of(t.offset[0], t.offset[1]) << ";\n";
    for (int j = 0; j < t.taps; ++j) {
      s << "    sum += " << gpu::glsl_float(t.weight[j]) << " * textureLod(u_views, vec3(xy";
      if (corners) s << " + " << vec2_of(t.corner[2 * j], t.corner[2 * j + 1]);
      s << ", " << gpu::glsl_float(t.layer[j]) << "), 0.0);\n";
    }
    s << "  }\n";
  }
  s << "  o_color = sum;\n}\n";
  return s.str();
}

}  // namespace

double tap_limit_ms(const ShiftSumPlan& plan, int max_layers, int repeats, Image* image) {
  LF_CHECK(!plan.taps.empty() && !plan.views.empty(), "tap_limit_ms of a plan without taps");
  auto context = gpu::Context::create();
  const LightField& lf = *plan.lf;
  const std::string name = "bench";
  const gpu::DeviceInfo& device = context->info();
  const TextureLayout layout = gpu::plan_layout_for(name, lf, plan.views, device, max_layers);
  gpu::ArrayTexture texture = gpu::ArrayTexture::upload(name, lf, layout, device);
  const int w = plan.width, h = plan.height;
  gpu::RenderTarget target(w, h);

  // The taps in texture coordinates: view pixel (px, py) of a view whose texels start at (x0, y0)
  // of its layer is s = (x0 + px + 0.5) / layer_width, t = (y0 + py + 0.5) / layer_height, and
  // image pixel (x, y) is gl_FragCoord (x + 0.5, h - y - 0.5). The shared slope is the first
  // tap's at the image centre; each tap's offset puts its centre where its homography does.
  const double xc = 0.5 * (w - 1), yc = 0.5 * (h - 1), eps = 0.5;
  auto jacobian = [&](const Homography& hm) {
    const auto p0 = apply_homography(hm, xc - eps, yc), p1 = apply_homography(hm, xc + eps, yc);
    const auto q0 = apply_homography(hm, xc, yc - eps), q1 = apply_homography(hm, xc, yc + eps);
    return std::array<double, 4>{(p1[0] - p0[0]) / (2 * eps), (q1[0] - q0[0]) / (2 * eps),
                                 (p1[1] - p0[1]) / (2 * eps), (q1[1] - q0[1]) / (2 * eps)};
  };
  const auto j = jacobian(plan.taps[0].to_view);
  const double lw = layout.layer_width, lh = layout.layer_height;
  const float ds[2] = {float(j[0] / lw), float(-j[1] / lw)};
  const float dt[2] = {float(j[2] / lh), float(-j[3] / lh)};
  const double fxc = xc + 0.5, fyc = h - yc - 0.5;
  // Whether views share layers (or sit at different corners): then each tap adds its corner.
  bool corners = false;
  for (int v : plan.views) {
    const TextureAddress a = address_of_view(layout, v);
    corners |= a.view.x != 0 || a.view.y != 0;
  }
  std::vector<TapSample> samples;
  for (size_t k = 0; k < plan.taps.size(); ++k) {
    const ShiftSumTap& t = plan.taps[k];
    if (k == 0 || t.sample != plan.taps[k - 1].sample) {
      TapSample sample;
      const auto pc = apply_homography(t.to_view, xc, yc);
      sample.offset[0] = float((pc[0] + 0.5) / lw - (ds[0] * fxc + ds[1] * fyc));
      sample.offset[1] = float((pc[1] + 0.5) / lh - (dt[0] * fxc + dt[1] * fyc));
      samples.push_back(sample);
    }
    TapSample& sample = samples.back();
    LF_CHECK(sample.taps < 4, "tap_limit_ms: more than four taps in a lens sample");
    const TextureAddress a = address_of_view(layout, t.view);
    sample.layer[sample.taps] = float(a.layer);
    sample.weight[sample.taps] = float(t.weight);
    sample.corner[2 * sample.taps] = float(a.view.x / lw);
    sample.corner[2 * sample.taps + 1] = float(a.view.y / lh);
    ++sample.taps;
  }
  // At most gpu::kDirectMaxTaps taps a program, as the renderer's direct path draws them; more go
  // in further draws, added by blending.
  std::vector<unsigned> programs;
  for (size_t first = 0; first < samples.size();) {
    size_t last = first;
    int taps = 0;
    while (last < samples.size() &&
           (last == first || taps + samples[last].taps <= gpu::kDirectMaxTaps))
      taps += samples[last++].taps;
    std::string log;
    programs.push_back(gpu::compile_program(
        gpu::fullscreen_vertex_shader(), tap_shader(samples, first, last, corners, ds, dt), &log));
    if (!programs.back())
      internal_error(__FILE__, __LINE__, "the tap-limit program does not compile:\n" + log);
    first = last;
  }
  gpu::check_gl("setting up the tap-limit program");

  auto frame = [&] {
    const auto t0 = Clock::now();
    target.bind();
    target.clear();
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D_ARRAY, texture.id());
    if (programs.size() > 1) {
      glEnable(GL_BLEND);
      glBlendEquation(GL_FUNC_ADD);
      glBlendFunc(GL_ONE, GL_ONE);
    }
    for (unsigned program : programs) {
      glUseProgram(program);
      gpu::draw_fullscreen();
    }
    glDisable(GL_BLEND);
    gpu::check_gl("drawing the tap-limit program");
    Image out = target.read();
    const double ms = seconds_since(t0) * 1000.0;
    if (image) *image = std::move(out);
    return ms;
  };
  frame();  // warm-up
  std::vector<double> ms;
  for (int k = 0; k < repeats; ++k) ms.push_back(frame());
  for (unsigned program : programs) glDeleteProgram(program);
  return median(ms);
}

}  // namespace lf
