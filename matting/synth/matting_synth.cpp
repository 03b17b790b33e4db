// Synthetic matting problems: ground-truth alpha × procedural foreground over photographs.
#include "matting_synth.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "lf/error.hpp"

namespace lf::matting {

namespace fs = std::filesystem;

namespace {

// One axis of a resampling: output sample i takes sum_k weight[k]·source[first + k].
struct Tap {
  int first = 0;
  std::vector<double> weight;
};

std::vector<Tap> axis_taps(int n, int out) {
  std::vector<Tap> taps(static_cast<size_t>(out));
  const double step = double(n) / double(out);
  for (int i = 0; i < out; ++i) {
    Tap& tap = taps[size_t(i)];
    if (n >= out) {
      // Shrinking (or equal): the source interval [i·step, (i+1)·step), fractional overlaps.
      const double a = i * step;
      const double b = (i + 1) * step;
      const int j0 = std::clamp(int(std::floor(a)), 0, n - 1);
      const int j1 = std::clamp(int(std::ceil(b)) - 1, j0, n - 1);
      tap.first = j0;
      double total = 0.0;
      for (int j = j0; j <= j1; ++j) {
        const double w = std::max(0.0, std::min(b, double(j + 1)) - std::max(a, double(j)));
        tap.weight.push_back(w);
        total += w;
      }
      for (double& w : tap.weight) w /= total;
    } else {
      // Growing: bilinear between the two nearest source centres.
      const double u = std::clamp((i + 0.5) * step - 0.5, 0.0, double(n - 1));
      const int j0 = std::min(int(std::floor(u)), std::max(n - 2, 0));
      const double t = n > 1 ? u - j0 : 0.0;
      tap.first = j0;
      tap.weight = n > 1 ? std::vector<double>{1.0 - t, t} : std::vector<double>{1.0};
    }
  }
  return taps;
}

}  // namespace

// The picture centre-cropped to the aspect ratio of w×h, then resampled to w×h (opaque).
Image fit_picture(const Image& picture, int w, int h, const char* what) {
  if (picture.width <= 0 || picture.height <= 0) {
    throw Error(std::string("make_composite: the ") + what + " picture is empty");
  }
  // The largest centred rectangle of aspect w:h.
  int cw = picture.width, ch = picture.height;
  if (double(cw) * h > double(ch) * w) {
    cw = std::clamp(int(std::lround(double(ch) * w / h)), 1, picture.width);
  } else {
    ch = std::clamp(int(std::lround(double(cw) * h / w)), 1, picture.height);
  }
  const int x0 = (picture.width - cw) / 2;
  const int y0 = (picture.height - ch) / 2;
  Image out(w, h, Rgba(0.0f, 0.0f, 0.0f, 1.0f));
  std::vector<float> plane(size_t(cw) * size_t(ch));
  for (int c = 0; c < 3; ++c) {
    for (int y = 0; y < ch; ++y) {
      for (int x = 0; x < cw; ++x) {
        plane[size_t(y) * size_t(cw) + size_t(x)] = picture.at(x0 + x, y0 + y)[c];
      }
    }
    const std::vector<float> resized = resize_plane(plane, cw, ch, w, h);
    for (size_t i = 0; i < resized.size(); ++i) {
      out.pixels[i][c] = std::clamp(resized[i], 0.0f, 1.0f);
    }
  }
  return out;
}

// A colourful, textured picture: per channel three plane waves of random direction, period
// (8 % to 40 % of the picture's larger side) and phase, plus a slow hue rotation, mapped into
// [0.04, 0.96] linear. Depends only on the seed and on positions relative to the size.
Image procedural_picture(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  struct Wave {
    double kx, ky, phase, amplitude;
  };
  const double side = std::max(w, h);
  std::vector<Wave> waves[3];
  for (auto& channel : waves) {
    for (int k = 0; k < 3; ++k) {
      const double angle = 2.0 * std::numbers::pi * unit(rng);
      const double period = side * (0.08 + 0.32 * unit(rng));
      const double freq = 2.0 * std::numbers::pi / period;
      channel.push_back({freq * std::cos(angle), freq * std::sin(angle),
                         2.0 * std::numbers::pi * unit(rng), 0.5 + 0.5 * unit(rng)});
    }
  }
  Image out(w, h, Rgba(0.0f, 0.0f, 0.0f, 1.0f));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        double s = 0.0, norm = 0.0;
        for (const Wave& wave : waves[c]) {
          s += wave.amplitude * std::sin(wave.kx * x + wave.ky * y + wave.phase);
          norm += wave.amplitude;
        }
        const double v = 0.5 + 0.5 * s / norm;  // [0, 1]
        out.at(x, y)[c] = float(0.04 + 0.92 * v);
      }
    }
  }
  return out;
}

namespace {

// Every linear channel moved by half the range: |B1 − B2| = 0.5 per channel.
Image half_shifted(const Image& picture) {
  Image out = picture;
  for (Rgba& p : out.pixels) {
    for (int c = 0; c < 3; ++c) p[c] = p[c] < 0.5f ? p[c] + 0.5f : p[c] - 0.5f;
    p.a = 1.0f;
  }
  return out;
}

Image mirrored(const Image& picture) {
  Image out(picture.width, picture.height);
  for (int y = 0; y < picture.height; ++y) {
    for (int x = 0; x < picture.width; ++x) out.at(x, y) = picture.at(picture.width - 1 - x, y);
  }
  return out;
}

}  // namespace

// Noise of σ in linear light (or on the sRGB-encoded values), clipped to [0, 1], optionally
// through 8-bit sRGB.
void add_noise(Image& image, double sigma, bool quantize8, std::mt19937& rng, bool in_srgb) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (Rgba& p : image.pixels) {
    for (int c = 0; c < 3; ++c) {
      double v = p[c];
      if (sigma > 0.0 && in_srgb) {
        const double e = std::clamp(double(linear_to_srgb(p[c])) + sigma * gauss(rng), 0.0, 1.0);
        v = srgb_to_linear(float(e));
      } else if (sigma > 0.0) {
        v += sigma * gauss(rng);
      }
      float f = float(std::clamp(v, 0.0, 1.0));
      if (quantize8) f = srgb8_to_linear_table()[linear_to_srgb8(f)];
      p[c] = f;
    }
    p.a = 1.0f;
  }
}

namespace {

// The pictures of those files that exist, as opaque photographs, in the files' order.
std::vector<Image> read_present_pictures(const std::vector<fs::path>& files) {
  std::vector<Image> pictures;
  ReadOptions options;
  options.alpha = AlphaMode::Opaque;
  for (const fs::path& file : files) {
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) pictures.push_back(read_image(file, options));
  }
  return pictures;
}

// The photographs beside the alphamatting folder, in a fixed order (colour and grey alternate);
// absent files are skipped.
std::vector<Image> real_pictures(const fs::path& gt_dir) {
  const fs::path data = gt_dir / "..";
  const std::vector<fs::path> files = {
      data / "hci/cotton/input_Cam040.png", data / "chessboard_stereo/left01.jpg",
      data / "hci/cotton/input_Cam000.png", data / "chessboard_stereo/left05.jpg",
      data / "hci/cotton/input_Cam080.png", data / "chessboard_stereo/left09.jpg",
      data / "hci/cotton/input_Cam020.png", data / "chessboard_stereo/left12.jpg",
  };
  return read_present_pictures(files);
}

}  // namespace

std::vector<float> resize_plane(const std::vector<float>& plane, int w, int h, int new_w,
                                int new_h) {
  LF_CHECK(w > 0 && h > 0 && new_w > 0 && new_h > 0, "resize_plane: empty size");
  LF_CHECK(plane.size() == size_t(w) * size_t(h), "resize_plane: plane does not match its size");
  if (w == new_w && h == new_h) return plane;
  const std::vector<Tap> tx = axis_taps(w, new_w);
  const std::vector<Tap> ty = axis_taps(h, new_h);
  std::vector<double> rows(size_t(new_w) * size_t(h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < new_w; ++x) {
      const Tap& t = tx[size_t(x)];
      double s = 0.0;
      for (size_t k = 0; k < t.weight.size(); ++k) {
        s += t.weight[k] * plane[size_t(y) * size_t(w) + size_t(t.first) + k];
      }
      rows[size_t(y) * size_t(new_w) + size_t(x)] = s;
    }
  }
  std::vector<float> out(size_t(new_w) * size_t(new_h));
  for (int y = 0; y < new_h; ++y) {
    const Tap& t = ty[size_t(y)];
    for (int x = 0; x < new_w; ++x) {
      double s = 0.0;
      for (size_t k = 0; k < t.weight.size(); ++k) {
        s += t.weight[k] * rows[(size_t(t.first) + k) * size_t(new_w) + size_t(x)];
      }
      out[size_t(y) * size_t(new_w) + size_t(x)] = float(s);
    }
  }
  return out;
}

Composite make_composite(const std::vector<float>& alpha, int w, int h,
                         const Image& foreground_picture, const Image& background_picture,
                         const Image& background2_picture, const Image& new_background_picture,
                         const CompositeOptions& options) {
  if (w <= 0 || h <= 0 || alpha.size() != size_t(w) * size_t(h)) {
    throw Error("make_composite: " + std::to_string(alpha.size()) + " alpha values for a " +
                std::to_string(w) + "x" + std::to_string(h) + " composite");
  }
  if (!(options.noise >= 0.0) || !std::isfinite(options.noise)) {
    throw Error("make_composite: noise must be a finite σ ≥ 0");
  }
  const Image f = fit_picture(foreground_picture, w, h, "foreground");
  Composite out;
  out.plate = fit_picture(background_picture, w, h, "background");
  out.plate2 = fit_picture(background2_picture, w, h, "second background");
  out.new_background = fit_picture(new_background_picture, w, h, "new background");
  out.alpha.resize(alpha.size());
  out.foreground.resize(alpha.size());
  out.image = Image(w, h, Rgba(0.0f, 0.0f, 0.0f, 1.0f));
  out.image2 = out.image;
  out.truth_over_new = out.image;
  for (size_t i = 0; i < alpha.size(); ++i) {
    const float a = std::isfinite(alpha[i]) ? std::clamp(alpha[i], 0.0f, 1.0f) : 0.0f;
    const glm::vec3 fg(f.pixels[i]);
    out.alpha[i] = a;
    out.foreground[i] = fg;
    const auto over = [&](const Image& back) {
      const glm::dvec3 b(glm::vec3(back.pixels[i]));
      return Rgba(glm::vec3(double(a) * glm::dvec3(fg) + (1.0 - double(a)) * b), 1.0f);
    };
    out.image.pixels[i] = over(out.plate);
    out.image2.pixels[i] = over(out.plate2);
    out.truth_over_new.pixels[i] = over(out.new_background);
  }
  out.plate_match = plate_match_share(out.alpha, out.foreground, out.plate);  // noise-free
  std::mt19937 rng(options.seed);
  const bool s = options.noise_in_srgb;
  add_noise(out.image, options.noise, options.quantize8, rng, s);
  add_noise(out.plate, options.noise, options.quantize8, rng, s);
  add_noise(out.image2, options.noise, options.quantize8, rng, s);
  add_noise(out.plate2, options.noise, options.quantize8, rng, s);
  return out;
}

std::vector<float> read_alpha_truth(const fs::path& file, int* w, int* h) {
  ReadOptions options;
  options.alpha = AlphaMode::Opaque;
  options.color_space = ColorSpace::Linear;  // the codes as they are
  Image image;
  try {
    image = read_image(file, options);
  } catch (const Error& e) {
    throw Error("ground-truth alpha " + file.string() + ": " + e.what());
  }
  std::vector<float> alpha(image.pixels.size());
  for (size_t i = 0; i < alpha.size(); ++i) {
    const float code = std::round(std::clamp(image.pixels[i].g, 0.0f, 1.0f) * 255.0f);
    alpha[i] = code / 255.0f;
  }
  if (w) *w = image.width;
  if (h) *h = image.height;
  return alpha;
}

namespace {

// The ground-truth alphas GT*.png of a folder, sorted by name; none when it is not a folder.
std::vector<fs::path> gt_alpha_files(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (fs::is_directory(dir, ec)) {
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file() && name.rfind("GT", 0) == 0 &&
          entry.path().extension() == ".png") {
        files.push_back(entry.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A ground-truth alpha read and downscaled by `scale` (area average); its size in *w, *h.
std::vector<float> scaled_alpha_truth(const fs::path& file, double scale, int* w, int* h) {
  int w0 = 0, h0 = 0;
  const std::vector<float> full = read_alpha_truth(file, &w0, &h0);
  *w = std::max(1, int(std::lround(w0 * scale)));
  *h = std::max(1, int(std::lround(h0 * scale)));
  return resize_plane(full, w0, h0, *w, *h);
}

}  // namespace

std::vector<Composite> standard_composites(const fs::path& gt_dir, double scale,
                                           const CompositeOptions& options) {
  if (!(scale > 0.0 && scale <= 1.0)) {
    throw Error("standard_composites: scale " + std::to_string(scale) + " is outside (0, 1]");
  }
  const std::vector<fs::path> files = gt_alpha_files(gt_dir);
  if (files.empty()) throw Error("no ground-truth mattes GT*.png in " + gt_dir.string());

  const std::vector<Image> photos = real_pictures(gt_dir);
  std::vector<Composite> out;
  for (size_t k = 0; k < files.size(); ++k) {
    int w = 0, h = 0;
    const std::vector<float> alpha = scaled_alpha_truth(files[k], scale, &w, &h);

    const Image foreground = procedural_picture(w, h, 1000u + uint32_t(k));
    const auto picture = [&](size_t index, uint32_t fallback_seed) {
      return photos.empty() ? procedural_picture(w, h, fallback_seed)
                            : fit_picture(photos[index % photos.size()], w, h, "photo");
    };
    const bool hard = k % 2 == 1;
    const Image plate = hard ? mirrored(foreground) : picture(k, 2000u + uint32_t(k));
    const Image plate2 = half_shifted(plate);
    const Image fresh = picture(k + 3, 3000u + uint32_t(k));

    CompositeOptions o = options;
    o.seed = options.seed + uint32_t(k);
    Composite c = make_composite(alpha, w, h, foreground, plate, plate2, fresh, o);
    c.name = files[k].stem().string();
    c.hard = hard;
    out.push_back(std::move(c));
  }
  return out;
}

double plate_match_share(const std::vector<float>& alpha, const std::vector<glm::vec3>& foreground,
                         const Image& plate, double tolerance) {
  LF_CHECK(alpha.size() == foreground.size() && alpha.size() == plate.pixels.size(),
           "plate_match_share: sizes differ");
  size_t object = 0, matched = 0;
  for (size_t i = 0; i < alpha.size(); ++i) {
    if (!(alpha[i] >= 0.5f)) continue;
    ++object;
    if (glm::length(foreground[i] - glm::vec3(plate.pixels[i])) <= float(tolerance)) ++matched;
  }
  return object > 0 ? double(matched) / double(object) : 0.0;
}

// The photographs of the hard set, in a fixed order; absent files are skipped.
std::vector<Image> hard_set_pictures(const fs::path& data) {
  std::vector<fs::path> files = {
      data / "hci/cotton/input_Cam040.png",   data / "hci/dino/input_Cam040.png",
      data / "chessboard_stereo/left03.jpg",  data / "lytro_checker_7x7/view_4_4.png",
      data / "hci/dino/input_Cam000.png",     data / "hci/cotton/input_Cam080.png",
      data / "chessboard_stereo/right07.jpg", data / "hci/dino/input_Cam080.png",
  };
  // Debian's opencv-doc: its sample photographs, where installed (nothing requires it).
  const fs::path samples = "/usr/share/doc/opencv-doc/examples/data";
  for (const char* name : {"fruits.jpg", "baboon.jpg", "building.jpg", "lena.jpg", "pic1.png",
                           "home.jpg", "starry_night.jpg", "aero1.jpg"}) {
    files.push_back(samples / name);
  }
  return read_present_pictures(files);
}

namespace {

// Separable box blur of radius r per colour channel (edges clamped).
Image box_blurred(const Image& in, int r) {
  Image out = in;
  const int w = in.width, h = in.height;
  for (int pass = 0; pass < 2; ++pass) {
    const Image src = out;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        glm::vec3 sum(0.0f);
        for (int k = -r; k <= r; ++k) {
          const int xx = pass == 0 ? std::clamp(x + k, 0, w - 1) : x;
          const int yy = pass == 1 ? std::clamp(y + k, 0, h - 1) : y;
          sum += glm::vec3(src.at(xx, yy));
        }
        out.at(x, y) = Rgba(sum / float(2 * r + 1), 1.0f);
      }
    }
  }
  return out;
}

// Every channel scaled into [0, top] linear.
Image darkened(const Image& in, float top) {
  Image out = in;
  for (Rgba& p : out.pixels) p = Rgba(glm::vec3(p) * top, 1.0f);
  return out;
}

// The picture darkened into [0, top] linear over a band across it (a smooth ramp of `band`
// of the height, centred at `centre` of the height, along an oblique line).
Image darkened_band(const Image& in, float top, double centre, double band) {
  Image out = in;
  const double h = in.height, w = in.width;
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) {
      const double t = (y + 0.35 * (x - 0.5 * w)) / h;  // oblique
      const double d = std::abs(t - centre) / (0.5 * band);
      const double m = d < 0.8 ? 1.0 : d < 1.2 ? (1.2 - d) / 0.4 : 0.0;  // 1 inside, 0 out
      Rgba& p = out.at(x, y);
      const float k = float(1.0 - m + m * top);
      p = Rgba(glm::vec3(p) * k, 1.0f);
    }
  }
  return out;
}

// A mosaic of the picture's own tiles (side `tile`), shuffled, then blurred: its palette.
Image shuffled_tiles(const Image& in, int tile, uint32_t seed) {
  const int tx = std::max(1, in.width / tile), ty = std::max(1, in.height / tile);
  std::vector<int> order(size_t(tx) * size_t(ty));
  for (size_t i = 0; i < order.size(); ++i) order[i] = int(i);
  std::mt19937 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  Image out(in.width, in.height, Rgba(0.0f, 0.0f, 0.0f, 1.0f));
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) {
      const int cx = std::min(x / tile, tx - 1), cy = std::min(y / tile, ty - 1);
      const int from = order[size_t(cy) * size_t(tx) + size_t(cx)];
      const int sx = (from % tx) * tile + (x - cx * tile),
                sy = (from / tx) * tile + (y - cy * tile);
      out.at(x, y) = in.at(std::clamp(sx, 0, in.width - 1), std::clamp(sy, 0, in.height - 1));
    }
  }
  return box_blurred(out, 2);
}

double smoothstep01(double e0, double e1, double v) {
  const double t = std::clamp((v - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

std::vector<float> synthetic_alpha(const std::string& name, int w, int h, uint32_t seed) {
  LF_CHECK(w > 0 && h > 0, "synthetic_alpha: empty size");
  std::vector<float> a(size_t(w) * size_t(h), 0.0f);
  const double cx = 0.5 * w, cy = 0.55 * h, r = 0.3 * std::min(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (name == "strands") {
    // A core with hair: thin curved strands, each of partial coverage (a strand narrower than
    // a pixel), radiating out and waving.
    struct Strand {
      double angle, wave, phase, width, opacity, length;
    };
    std::vector<Strand> strands;
    for (int k = 0; k < 90; ++k) {
      strands.push_back({2.0 * std::numbers::pi * unit(rng), 2.0 + 4.0 * unit(rng),
                         2.0 * std::numbers::pi * unit(rng), 0.3 + 0.9 * unit(rng),
                         0.35 + 0.6 * unit(rng), r * (0.5 + 0.9 * unit(rng))});
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
        const double rho = std::hypot(dx, dy), theta = std::atan2(dy, dx);
        double cover = 1.0 - smoothstep01(r * 0.75 - 1.5, r * 0.75 + 1.5, rho);
        double clear = 1.0 - cover;
        for (const Strand& st : strands) {
          if (rho < r * 0.7 || rho > r * 0.75 + st.length) continue;
          const double along = (rho - r * 0.75) / st.length;
          const double bend = 0.12 * std::sin(st.wave * along + st.phase);
          double dtheta = std::remainder(theta - st.angle - bend, 2.0 * std::numbers::pi);
          const double across = std::abs(dtheta) * rho;  // pixels from the strand's centre
          const double half = 0.5 * st.width * (1.0 - 0.6 * along);
          const double c = std::clamp(half + 0.5 - across, 0.0, 1.0) * st.opacity *
                           (1.0 - smoothstep01(0.7, 1.0, along));
          clear *= 1.0 - c;
        }
        a[size_t(y) * size_t(w) + size_t(x)] = float(std::clamp(1.0 - clear, 0.0, 1.0));
      }
    }
  } else if (name == "soft") {
    // A blob whose edge fades over a wide band (motion or defocus blur): α falls from 1 to 0
    // over some 14 px. Left of centre, so that a mirrored plate does not mirror it.
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double dx = x + 0.5 - 0.8 * cx, dy = y + 0.5 - cy;
        const double theta = std::atan2(dy, dx);
        const double edge = r * (1.0 + 0.18 * std::sin(3.0 * theta) + 0.08 * std::cos(5.0 * theta));
        const double v = 1.0 - smoothstep01(edge - 7.0, edge + 7.0, std::hypot(dx, dy));
        a[size_t(y) * size_t(w) + size_t(x)] = float(v);
      }
    }
  } else if (name == "holes") {
    // An opaque rounded shape with two real holes (one round, one a slot), edges 1.5 px soft.
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double outer = std::max(std::abs(px - cx) - 1.2 * r, std::abs(py - cy) - 0.8 * r);
        const double hole1 = std::hypot(px - (cx - 0.55 * r), py - cy) - 0.28 * r;
        const double hole2 =
            std::max(std::abs(px - (cx + 0.5 * r)) - 0.12 * r, std::abs(py - cy) - 0.45 * r);
        const double d = std::max(outer, std::max(-hole1, -hole2));  // signed distance, <0 inside
        a[size_t(y) * size_t(w) + size_t(x)] = float(1.0 - smoothstep01(-1.5, 1.5, d));
      }
    }
  } else {
    throw Error("synthetic_alpha: unknown shape '" + name + "' (strands, soft, holes)");
  }
  return a;
}

std::vector<Composite> hard_composites(const fs::path& data, double scale,
                                       const CompositeOptions& options) {
  if (!(scale > 0.0 && scale <= 1.0)) {
    throw Error("hard_composites: scale " + std::to_string(scale) + " is outside (0, 1]");
  }
  struct AlphaSource {
    std::string name;
    std::vector<float> alpha;
    int w, h;
  };
  std::vector<AlphaSource> alphas;
  for (const fs::path& f : gt_alpha_files(data / "alphamatting_gt")) {
    AlphaSource a{f.stem().string(), {}, 0, 0};
    a.alpha = scaled_alpha_truth(f, scale, &a.w, &a.h);
    alphas.push_back(std::move(a));
  }
  const int sw = std::max(16, int(std::lround(800 * scale)));
  const int sh = std::max(16, int(std::lround(540 * scale)));
  uint32_t shape_seed = 77;
  for (const char* name : {"strands", "soft", "holes"}) {
    alphas.push_back({name, synthetic_alpha(name, sw, sh, shape_seed++), sw, sh});
  }

  const std::vector<Image> photos = hard_set_pictures(data);
  Image flat(4, 4, Rgba(0.18f, 0.45f, 0.8f, 1.0f));
  std::vector<Composite> out;
  size_t index = 0;
  for (size_t k = 0; k < alphas.size(); ++k) {
    const AlphaSource& src = alphas[k];
    const int w = src.w, h = src.h;
    const auto picture = [&](size_t i, uint32_t fallback_seed) {
      return photos.empty() ? procedural_picture(w, h, fallback_seed)
                            : fit_picture(photos[i % photos.size()], w, h, "photo");
    };
    for (const char* kind : {"dark", "flipped", "palette"}) {
      Image foreground = picture(index, 5000u + uint32_t(index));
      Image plate;
      const std::string kind_name = kind;
      if (kind_name == "dark") {
        foreground = darkened_band(foreground, 0.06f, 0.55, 0.3);
        plate = darkened(box_blurred(picture(index + 3, 6000u + uint32_t(index)), 1), 0.06f);
      } else if (kind_name == "flipped") {
        plate = mirrored(foreground);
      } else {
        plate = shuffled_tiles(foreground, std::max(8, w / 10), 7000u + uint32_t(index));
      }
      CompositeOptions o = options;
      o.seed = options.seed + uint32_t(index);
      o.noise_in_srgb = true;
      Composite c =
          make_composite(src.alpha, w, h, foreground, plate, half_shifted(plate), flat, o);
      c.name = src.name + "-" + kind_name;
      c.kind = kind_name;
      c.hard = true;
      out.push_back(std::move(c));
      ++index;
    }
  }
  return out;
}

}  // namespace lf::matting
