// The hard set's camera array: a flat object with a real hole and a plate-coloured patch, 0.3 m
// in front of a textured wall, rendered by ray casting two textured planes.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "lf/error.hpp"
#include "matting_capture.hpp"
#include "matting_synth.hpp"

namespace lf::matting {

namespace {

double smooth(double e0, double e1, double v) {
  const double t = std::clamp((v - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Bilinear sample of an opaque picture at continuous pixel coordinates (centres at +0.5),
// clamped at the borders.
glm::dvec3 bilinear(const Image& picture, double x, double y) {
  x = std::clamp(x - 0.5, 0.0, double(picture.width - 1));
  y = std::clamp(y - 0.5, 0.0, double(picture.height - 1));
  const int x0 = std::min(int(x), picture.width - 1), y0 = std::min(int(y), picture.height - 1);
  const int x1 = std::min(x0 + 1, picture.width - 1), y1 = std::min(y0 + 1, picture.height - 1);
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int xx, int yy) { return glm::dvec3(glm::vec3(picture.at(xx, yy))); };
  return (at(x0, y0) * (1.0 - fx) + at(x1, y0) * fx) * (1.0 - fy) +
         (at(x0, y1) * (1.0 - fx) + at(x1, y1) * fx) * fy;
}

}  // namespace

ArrayMattingCapture array_matting_capture(const std::filesystem::path& data,
                                          const ArrayCaptureOptions& o) {
  if (o.rows < 1 || o.cols < 1 || o.rows * o.cols < 2 || o.size < 32 || !(o.spacing > 0.0) ||
      !(o.object_depth > 0.0) || !(o.wall_gap > 0.0) || !(o.st_depth > 0.0) ||
      !(o.st_half_width > 0.0) || !(o.noise >= 0.0) || o.noise > 0.5) {
    throw Error(
        "array_matting_capture: bad options (at least 2 cameras, 32 px views, positive "
        "distances, noise in [0, 0.5])");
  }
  const int n = o.size;
  const double zo = o.object_depth, zw = o.object_depth + o.wall_gap, d = o.st_depth;
  // The object's picture covers what the centre camera sees of the object plane, one texel per
  // view pixel; the wall's picture a third more than the centre camera sees of the wall.
  const double oh = o.st_half_width * zo / d;
  const double wh = 1.35 * o.st_half_width * zw / d;
  const int nw = int(std::lround(1.35 * n));

  const std::vector<Image> photos = hard_set_pictures(data);
  Image object_picture =
      photos.empty() ? procedural_picture(n, n, 9101u) : fit_picture(photos[0], n, n, "object");
  Image wall_picture = photos.size() < 2 ? procedural_picture(nw, nw, 9102u)
                                         : fit_picture(photos[1], nw, nw, "wall");
  const auto flatten = [](Image& picture) {
    glm::dvec3 mean(0.0);
    for (const Rgba& p : picture.pixels) mean += glm::dvec3(glm::vec3(p));
    mean /= double(picture.pixels.size());
    for (Rgba& p : picture.pixels) p = Rgba(glm::vec3(mean), 1.0f);
  };
  if (o.flat_wall) flatten(wall_picture);
  if (o.flat_object) flatten(object_picture);

  CaptureOptions co;
  co.rows = o.rows;
  co.cols = o.cols;
  co.spacing = o.spacing;
  co.st_depth = d;
  co.st_half_width = co.st_half_height = o.st_half_width;
  co.width = co.height = n;
  co.source = "synthetic: matting array";
  ArrayMattingCapture out;
  MattingCapture& cap = out.capture;
  cap.truth = render_capture(SynthScene{}, co);  // the layout; the pixels follow
  cap.truth.info.alpha = AlphaMode::Straight;
  cap.images = cap.truth;
  cap.plates = cap.truth;
  cap.images.info.alpha = cap.plates.info.alpha = AlphaMode::Opaque;
  const LightFieldInfo& info = cap.truth.info;
  const size_t views = cap.truth.views.size();
  out.hole.assign(views, std::vector<uint8_t>(size_t(n) * size_t(n), 0));
  out.patch = out.hole;

  // The shape in the object picture's pixels: signed distances (negative inside).
  const double cx = 0.5 * n, cy = 0.5 * n, r = 0.085 * n;
  const double hole_x = cx - 0.17 * n, patch_x = cx + 0.17 * n;
  const auto wall_at = [&](double x, double y) {  // wall point (metres) -> linear colour
    return bilinear(wall_picture, (x + wh) / (2.0 * wh) * nw, (wh - y) / (2.0 * wh) * nw);
  };

  // One ray from camera `cam` through ST point s: the truth, the image's and the plate's
  // colours, and whether it meets the object well inside the hole or the patch.
  struct Shade {
    Rgba truth, image, plate;
    bool hole, patch;
  };
  const auto shade = [&](const Vec3& cam, const Vec3& s) {
    const Vec3 on_object = cam + (s - cam) * (zo / d);
    const Vec3 on_wall = cam + (s - cam) * (zw / d);
    const glm::dvec3 wall = wall_at(on_wall.x, on_wall.y);
    const double px = (on_object.x + oh) / (2.0 * oh) * n;
    const double py = (oh - on_object.y) / (2.0 * oh) * n;
    const double outer = std::max(std::abs(px - cx) - 0.38 * n, std::abs(py - cy) - 0.3 * n);
    const double hole = std::hypot(px - hole_x, py - cy) - r;
    const double patch = std::hypot(px - patch_x, py - cy) - r;
    const double alpha = 1.0 - smooth(-1.5, 1.5, std::max(outer, -hole));
    // The patch: the wall as the centre camera (at the origin) sees it behind the point.
    const glm::dvec3 behind = wall_at(on_object.x * zw / zo, on_object.y * zw / zo);
    const double in_patch = 1.0 - smooth(-0.75, 0.75, patch);
    const glm::dvec3 f = glm::mix(bilinear(object_picture, px, py), behind, in_patch);
    return Shade{Rgba(glm::vec3(f * alpha), float(alpha)),
                 Rgba(glm::vec3(f * alpha + wall * (1.0 - alpha)), 1.0f),
                 Rgba(glm::vec3(wall), 1.0f), hole < -2.0, patch < -2.0 && outer < -2.0};
  };

  std::mt19937 rng(o.seed);
  for (size_t i = 0; i < views; ++i) {
    const Vec3 cam = info.camera_position(int(i));
    Image& truth = cap.truth.views[i];
    Image& image = cap.images.views[i];
    Image& plate = cap.plates.views[i];
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const Shade sh = shade(cam, info.st.at((x + 0.5) / n, 1.0 - (y + 0.5) / n));
        const size_t k = size_t(y) * size_t(n) + size_t(x);
        truth.pixels[k] = sh.truth;
        image.pixels[k] = sh.image;
        plate.pixels[k] = sh.plate;
        out.hole[i][k] = sh.hole ? 1 : 0;
        out.patch[i][k] = sh.patch ? 1 : 0;
      }
    }
    add_noise(image, o.noise, true, rng, true);
    add_noise(plate, o.noise, true, rng, true);
  }
  if (!o.rig) return out;

  // The raw cameras: raw pixel q (corner convention) -> ST texel c + 1.15·R(θ)(q − c) + shift.
  const double centre_view = 0.5 * double(views - 1);
  for (size_t i = 0; i < views; ++i) {
    const double turn = o.rig_turn_deg * (double(i) - centre_view) * std::numbers::pi / 180.0;
    const double zoom = 1.15, ct = zoom * std::cos(turn), si = zoom * std::sin(turn);
    const double c0 = 0.5 * n, shift = double(i);
    // s = ct·(x − c0) − si·(y − c0) + c0 + shift,  t = si·(x − c0) + ct·(y − c0) + c0
    out.homography.push_back({ct, -si, c0 - ct * c0 + si * c0 + shift,  //
                              si, ct, c0 - si * c0 - ct * c0,           //
                              0.0, 0.0, 1.0});
    const std::array<double, 9>& hm = out.homography.back();
    const Vec3 cam = info.camera_position(int(i));
    Image truth(n, n), image(n, n), plate(n, n);
    std::vector<uint8_t> hole(size_t(n) * size_t(n)), patch(hole.size());
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const double qx = x + 0.5, qy = y + 0.5;
        const double st_s = hm[0] * qx + hm[1] * qy + hm[2], st_t = hm[3] * qx + hm[4] * qy + hm[5];
        const Shade sh = shade(cam, info.st.at(st_s / n, 1.0 - st_t / n));
        const size_t p = size_t(y) * size_t(n) + size_t(x);
        truth.pixels[p] = sh.truth;
        image.pixels[p] = sh.image;
        plate.pixels[p] = sh.plate;
        hole[p] = sh.hole ? 1 : 0;
        patch[p] = sh.patch ? 1 : 0;
      }
    }
    add_noise(image, o.noise, true, rng, true);
    add_noise(plate, o.noise, true, rng, true);
    out.raw_truth.push_back(std::move(truth));
    out.raw_images.push_back(std::move(image));
    out.raw_plates.push_back(std::move(plate));
    out.raw_hole.push_back(std::move(hole));
    out.raw_patch.push_back(std::move(patch));
  }
  return out;
}

void write_rig_capture(const ArrayMattingCapture& capture, const std::filesystem::path& dir) {
  const LightFieldInfo& info = capture.capture.images.info;
  if (capture.raw_images.size() != size_t(info.rows) * size_t(info.cols))
    throw Error("write_rig_capture: the capture has no raw cameras (ArrayCaptureOptions::rig)");
  std::error_code ec;
  for (const char* sub : {"images", "plates"}) {
    std::filesystem::create_directories(dir / sub, ec);
    if (ec) throw Error((dir / sub).string() + ": cannot create: " + ec.message());
  }
  nlohmann::ordered_json cams = nlohmann::ordered_json::array();
  for (int r = 0; r < info.rows; ++r) {
    for (int c = 0; c < info.cols; ++c) {
      const size_t i = size_t(info.view_index(r, c));
      const std::string name = matting_view_file(r, c);
      write_image(dir / "images" / name, capture.raw_images[i]);
      write_image(dir / "plates" / name, capture.raw_plates[i]);
      const std::array<double, 9>& h = capture.homography[i];
      const Vec3 p = info.camera_position(int(i));
      cams.push_back(
          {{"image", name},
           {"row", r},
           {"col", c},
           {"position", {p.x, p.y}},
           {"homography", {{h[0], h[1], h[2]}, {h[3], h[4], h[5]}, {h[6], h[7], h[8]}}}});
    }
  }
  nlohmann::ordered_json j;
  j["format"] = "lfedit-rig";
  j["grid"] = {{"rows", info.rows}, {"cols", info.cols}};
  j["st"] = {{"depth", -info.st.origin.z},
             {"half_width", glm::length(info.st.right) / 2.0},
             {"half_height", glm::length(info.st.up) / 2.0}};
  j["view_size"] = {{"width", info.width}, {"height", info.height}};
  j["alpha"] = "straight";
  j["cameras"] = cams;
  write_file_atomic(dir / "rig.json", j.dump(2) + "\n");
}

}  // namespace lf::matting
