// bench_matte (bench_matte.hpp).
#include "bench_matte.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <sstream>

// alphamat.hpp uses core's macros without including it.
#include <opencv2/alphamat.hpp>

#include "args.hpp"
#include "lf/error.hpp"
#include "matting_capture.hpp"
#include "matting_synth.hpp"
#include "parallel.hpp"
#include "plot.hpp"

namespace lf::matting {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string number(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%.*f", decimals, v);
  return s;
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

struct Config {
  BenchMethod method;
  std::string name;
  BayesOptions bayes;
};

std::string bayes_name(const BayesOptions& o) {
  char s[64];
  std::snprintf(s, sizeof s, "w%d k%d it%d", o.window, o.max_clusters, o.iterations);
  return s;
}

std::vector<Config> configs(const BenchMatteOptions& options) {
  std::vector<Config> out;
  for (BenchMethod m : options.methods) {
    if (m != BenchMethod::Bayes) {
      out.push_back({m, "-", {}});
      continue;
    }
    const BayesOptions base;
    std::vector<BayesOptions> sweep{base};
    if (options.sweep) {
      // One knob at a time from the defaults, each over the values it does not have already.
      for (int w : {9, 15, 25, 41}) {
        if (w == base.window) continue;
        BayesOptions o = base;
        o.window = w;
        sweep.push_back(o);
      }
      for (int k : {1, 3, 5}) {
        if (k == base.max_clusters) continue;
        BayesOptions o = base;
        o.max_clusters = k;
        sweep.push_back(o);
      }
      for (int it : {5, 20}) {
        if (it == base.iterations) continue;
        BayesOptions o = base;
        o.iterations = it;
        sweep.push_back(o);
      }
    }
    for (const BayesOptions& o : sweep) out.push_back({m, bayes_name(o), o});
  }
  return out;
}

// Two panels, median SAD and median gradient error against median seconds per megapixel, one
// series per method, every point labelled by its configuration.
std::string plot_summary(const std::vector<BenchMatteRow>& medians, const fs::path& png) {
  std::vector<BenchMethod> methods;
  for (const BenchMatteRow& r : medians)
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end())
      methods.push_back(r.method);
  std::ostringstream data, sad, grad;
  int block = 0;
  for (BenchMethod m : methods) {
    bool any = false;
    for (const BenchMatteRow& r : medians) {
      if (r.method != m || !(r.seconds_per_mpix > 0.0) || !(r.errors.sad > 0.0) ||
          !(r.errors.gradient > 0.0))
        continue;
      data << r.seconds_per_mpix << " " << r.errors.sad << " " << r.errors.gradient << " \""
           << (r.config == "-" ? "" : r.config) << "\"\n";
      any = true;
    }
    if (!any) continue;
    data << "\n\n";
    const char* sep = block == 0 ? "plot " : ", ";
    for (auto* s : {&sad, &grad}) {
      const int column = s == &sad ? 2 : 3;
      *s << sep << "datafile index " << block << " using 1:" << column
         << " with points pt 7 ps 1.5 lc " << block + 1 << " title '" << bench_method_name(m)
         << "', '' index " << block << " using 1:" << column
         << ":4 with labels offset 0,1 font ',8' tc lt " << block + 1 << " notitle";
    }
    ++block;
  }
  if (block == 0) return "plot skipped: no finite rows";
  const std::string commands =
      "set multiplot layout 1,2 title 'lfedit bench matte: error against run time (medians)'\n"
      "set grid\nset logscale x\nset logscale y\nset key top right\n"
      "set xlabel 'seconds per megapixel'\nset ylabel 'SAD (thousands)'\n"
      "set title 'SAD'\n" +
      sad.str() + "\nset ylabel 'gradient error (thousands)'\nset title 'gradient error'\n" +
      grad.str() + "\nunset multiplot\n";
  return detail::gnuplot_png(png, data.str(), commands, 1200, 550);
}

std::vector<BenchMethod> parse_methods(const std::string& text) {
  std::vector<BenchMethod> out;
  std::string rest = text;
  while (!rest.empty()) {
    const size_t comma = rest.find(',');
    const std::string name = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    bool found = false;
    for (BenchMethod m : {BenchMethod::Difference, BenchMethod::Triangulation, BenchMethod::Bayes,
                          BenchMethod::InfoFlow}) {
      if (name == bench_method_name(m)) {
        if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
        found = true;
      }
    }
    if (!found) {
      throw Error("--methods: unknown method '" + name +
                  "'; expected difference, triangulation, bayes, infoflow");
    }
  }
  if (out.empty()) throw Error("--methods: no method given");
  return out;
}

constexpr const char* kBenchMatteUsage =
    "usage: lfedit bench matte [--suite standard|hard|array] [--data DIR] [--scale S]\n"
    "                          [--methods M,M,...] [--no-sweep] [--no-infoflow]\n"
    "                          [--trimap-dilate PX] [--seed N] [-o OUT_DIR] [-q]\n"
    "  --suite hard: the studio-like composites whose plates share the object's colours\n"
    "  (DIR default ../shared/data: its alphas and photographs; scale default 0.4): lfedit's\n"
    "  default matte, difference keying and infoFlow with the true trimap, per image SAD split\n"
    "  into foreground, background and mixed pixels, the composite's PSNR, time; -o writes\n"
    "  bench_matte_hard.txt.\n"
    "  --suite array: synthetic camera arrays (3x3 with DIR's photographs, 1x5 procedural) of a\n"
    "  flat object with a real hole and a plate-coloured patch before a wall, each view\n"
    "  matted alone and with the array's evidence (lfedit matte --array): SAD, PSNR, the\n"
    "  hole's and the patch's alpha, time; views 240 px times S (default 1); -o writes\n"
    "  bench_matte_array.txt. The rest is the standard suite:\n"
    "  matting methods on synthetic composites with a known answer: every GT*.png of DIR\n"
    "  (default ../shared/data/alphamatting_gt) as alpha, downscaled by S (default 0.5), times\n"
    "  a textured foreground over photographs from DIR/.. (every second plate made from the\n"
    "  foreground's colours), noise 0.01, 8-bit. Methods (default all): difference, triangulation\n"
    "  (two plates), bayes (known background; also swept over window 9/15/25/41, clusters 1/3/5,\n"
    "  iterations 5/20 unless --no-sweep), infoflow (OpenCV's cv::alphamat::infoFlow, given the\n"
    "  true trimap grown by PX pixels, default 3). Per image: SAD, MSE, gradient and\n"
    "  connectivity errors (Rhemann et al.), seconds per megapixel, PSNR of the matte over a new\n"
    "  background; then the medians. -o writes bench_matte.md, bench_matte.csv and, with\n"
    "  gnuplot, bench_matte.png (median errors against seconds per megapixel).\n";

}  // namespace

const char* bench_method_name(BenchMethod m) {
  switch (m) {
    case BenchMethod::Difference:
      return "difference";
    case BenchMethod::Triangulation:
      return "triangulation";
    case BenchMethod::Bayes:
      return "bayes";
    case BenchMethod::InfoFlow:
      return "infoflow";
  }
  return "?";
}

Trimap trimap_from_truth(const std::vector<float>& truth, int width, int height, int dilate) {
  LF_CHECK(width > 0 && height > 0 && truth.size() == size_t(width) * size_t(height),
           "trimap_from_truth: the truth does not match its size");
  LF_CHECK(dilate >= 0, "trimap_from_truth: negative dilation");
  Trimap t(width, height);
  for (size_t i = 0; i < truth.size(); ++i) {
    t.label[i] = truth[i] <= 0.0f   ? Trimap::kBackground
                 : truth[i] >= 1.0f ? Trimap::kForeground
                                    : Trimap::kUnknown;
  }
  if (dilate == 0) return t;
  // Every pixel within Euclidean distance `dilate` of an unknown pixel becomes unknown.
  const Trimap band = t;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (!band.unknown(size_t(y) * size_t(width) + size_t(x))) continue;
      for (int dy = -dilate; dy <= dilate; ++dy) {
        for (int dx = -dilate; dx <= dilate; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= width || v >= height || dx * dx + dy * dy > dilate * dilate)
            continue;
          t.label[size_t(v) * size_t(width) + size_t(u)] = Trimap::kUnknown;
        }
      }
    }
  }
  return t;
}

std::vector<float> infoflow_alpha(const Image& image, const Trimap& trimap) {
  if (image.width != trimap.width || image.height != trimap.height) {
    throw Error("infoflow: the image is " + std::to_string(image.width) + "x" +
                std::to_string(image.height) + " but the trimap is " +
                std::to_string(trimap.width) + "x" + std::to_string(trimap.height));
  }
  // Linear light, 8 bits: the space where the compositing equation (which infoFlow's colour
  // mixture model assumes) holds. (Its step, 1/255, is well below the composites' noise.)
  const auto code = [](float v) {
    return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
  };
  cv::Mat bgr(image.height, image.width, CV_8UC3), tmap(image.height, image.width, CV_8UC1);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const Rgba& p = image.at(x, y);
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(code(p.b), code(p.g), code(p.r));
      const uint8_t l = trimap.label[size_t(y) * size_t(image.width) + size_t(x)];
      tmap.at<uint8_t>(y, x) = l == Trimap::kBackground ? 0 : l == Trimap::kForeground ? 255 : 128;
    }
  }
  cv::Mat result;
  cv::alphamat::infoFlow(bgr, tmap, result);
  LF_CHECK(result.rows == image.height && result.cols == image.width,
           "infoFlow returned a matte of another size");
  cv::Mat alpha8;
  if (result.depth() == CV_8U) {
    alpha8 = result;
  } else {
    result.convertTo(alpha8, CV_8U, result.depth() == CV_32F || result.depth() == CV_64F ? 255 : 1);
  }
  std::vector<float> alpha(size_t(image.width) * size_t(image.height));
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      // The trimap's known pixels keep their labels (infoFlow leaves some a code off).
      const size_t i = size_t(y) * size_t(image.width) + size_t(x);
      alpha[i] = trimap.label[i] == Trimap::kBackground   ? 0.0f
                 : trimap.label[i] == Trimap::kForeground ? 1.0f
                                                          : alpha8.at<uint8_t>(y, x) / 255.0f;
    }
  }
  return alpha;
}

std::vector<BenchMatteRow> bench_matte_rows(const BenchMatteOptions& options) {
  CompositeOptions co;
  co.seed = options.seed;
  const std::vector<Composite> composites = standard_composites(options.data, options.scale, co);
  const std::vector<Config> cfgs = configs(options);
  Progress progress("bench matte", cfgs.size() * composites.size(), options.quiet);
  std::vector<BenchMatteRow> rows;
  for (const Config& cfg : cfgs) {
    for (const Composite& c : composites) {
      const int w = c.image.width, h = c.image.height;
      BenchMatteRow row;
      row.method = cfg.method;
      row.config = cfg.name;
      row.image = c.name;
      row.hard = c.hard;
      Matte matte;
      MatteStats stats;
      const auto t0 = std::chrono::steady_clock::now();
      switch (cfg.method) {
        case BenchMethod::Difference:
          matte = matte_difference(c.image, c.plate, DifferenceOptions{}, &stats);
          break;
        case BenchMethod::Triangulation:
          matte = matte_triangulation(c.image, c.plate, c.image2, c.plate2, &stats);
          break;
        case BenchMethod::Bayes:
          matte = matte_bayes(c.image, c.plate, cfg.bayes, nullptr, &stats);
          break;
        case BenchMethod::InfoFlow: {
          const Trimap t = trimap_from_truth(c.alpha, w, h, options.trimap_dilate);
          const auto t1 = std::chrono::steady_clock::now();  // the solve alone
          matte = Matte(w, h);
          matte.alpha = infoflow_alpha(c.image, t);
          row.seconds = seconds_since(t1);
          break;
        }
      }
      if (cfg.method != BenchMethod::InfoFlow) row.seconds = seconds_since(t0);
      row.seconds_per_mpix = row.seconds / (double(w) * double(h) * 1e-6);
      row.errors = matte_errors(matte.alpha, c.alpha, w, h);
      const Trimap band = trimap_from_truth(c.alpha, w, h, options.trimap_dilate);
      row.band_sad = matte_errors(matte.alpha, c.alpha, w, h, &band).sad;
      row.ill_conditioned = stats.ill_conditioned;
      // infoFlow gives no foreground colour: no composite to compare.
      row.psnr_db = cfg.method == BenchMethod::InfoFlow
                        ? kNaN
                        : psnr_srgb(composite_over(matte, c.new_background), c.truth_over_new);
      rows.push_back(std::move(row));
      progress.advance();
    }
  }
  progress.finish();
  return rows;
}

Matte difference_key_srgb(const Image& image, const Image& plate, double full) {
  LF_CHECK(image.width == plate.width && image.height == plate.height,
           "difference_key_srgb: sizes differ");
  Matte m(image.width, image.height);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    double d2 = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double d =
          double(linear_to_srgb(image.pixels[i][c])) - linear_to_srgb(plate.pixels[i][c]);
      d2 += d * d;
    }
    const float a = float(std::clamp(std::sqrt(d2) / full, 0.0, 1.0));
    m.alpha[i] = a;
    m.foreground[i] =
        a > 0.0f ? glm::clamp(glm::vec3(image.pixels[i]), 0.0f, 1.0f) : glm::vec3(0.0f);
    m.state[i] = a <= 0.0f   ? PixelState::Background
                 : a >= 1.0f ? PixelState::Foreground
                             : PixelState::Solved;
  }
  return m;
}

Matte matte_from_alpha(const std::vector<float>& alpha, const Image& image, const Image& plate) {
  LF_CHECK(alpha.size() == image.pixels.size() && image.pixels.size() == plate.pixels.size(),
           "matte_from_alpha: sizes differ");
  Matte m(image.width, image.height);
  for (size_t i = 0; i < alpha.size(); ++i) {
    const float a = std::clamp(std::isfinite(alpha[i]) ? alpha[i] : 0.0f, 0.0f, 1.0f);
    m.alpha[i] = a;
    if (a > 0.0f) {
      const glm::vec3 c(image.pixels[i]), b(plate.pixels[i]);
      m.foreground[i] = glm::clamp((c - (1.0f - a) * b) / a, 0.0f, 1.0f);
    }
    m.state[i] = PixelState::Solved;
  }
  return m;
}

std::vector<HardMatteRow> bench_matte_hard_rows(const HardMatteOptions& options) {
  CompositeOptions co;
  co.seed = options.seed;
  const std::vector<Composite> composites = hard_composites(options.data, options.scale, co);
  std::vector<std::string> methods{"lfedit"};
  if (options.propagate) methods.push_back("propagate");
  methods.push_back("difference");
  if (options.infoflow) methods.push_back("infoflow");
  Progress progress("bench matte hard", methods.size() * composites.size(), options.quiet);
  std::vector<HardMatteRow> rows;
  for (const Composite& c : composites) {
    const int w = c.image.width, h = c.image.height;
    for (const std::string& m : methods) {
      HardMatteRow row;
      row.method = m;
      row.image = c.name;
      row.kind = c.kind;
      row.plate_match = c.plate_match;
      Matte matte;
      auto t0 = std::chrono::steady_clock::now();
      if (m == "lfedit") {
        matte = matte_bayes(c.image, c.plate, BayesOptions{});
      } else if (m == "propagate") {
        BayesOptions o;
        o.propagation_weight = 10.0;
        matte = matte_bayes(c.image, c.plate, o);
      } else if (m == "difference") {
        matte = difference_key_srgb(c.image, c.plate);
      } else {
        const Trimap t = trimap_from_truth(c.alpha, w, h, options.trimap_dilate);
        t0 = std::chrono::steady_clock::now();  // the solve alone
        const std::vector<float> a = infoflow_alpha(c.image, t);
        row.seconds = seconds_since(t0);
        matte = matte_from_alpha(a, c.image, c.plate);
      }
      if (m != "infoflow") row.seconds = seconds_since(t0);
      row.seconds_per_mpix = row.seconds / (double(w) * double(h) * 1e-6);
      double fg = 0.0, bg = 0.0, mixed = 0.0;
      for (size_t i = 0; i < c.alpha.size(); ++i) {
        const double e = std::abs(double(matte.alpha[i]) - double(c.alpha[i]));
        (c.alpha[i] >= 1.0f ? fg : c.alpha[i] <= 0.0f ? bg : mixed) += e;
      }
      row.sad_foreground = fg * 1e-3;
      row.sad_background = bg * 1e-3;
      row.sad_mixed = mixed * 1e-3;
      row.sad = row.sad_foreground + row.sad_background + row.sad_mixed;
      row.psnr_db = psnr_srgb(composite_over(matte, c.new_background), c.truth_over_new);
      rows.push_back(std::move(row));
      progress.advance();
    }
  }
  progress.finish();
  return rows;
}

std::string bench_matte_hard(const std::vector<HardMatteRow>& rows) {
  std::ostringstream t;
  char line[256];
  t << "hard composites: plates sharing the object's colours; noise 0.01 on sRGB values, 8-bit;\n"
       "SAD in thousands (fg: where the truth is 1, bg: 0, mixed: between); PSNR of the matte\n"
       "over a flat new background (linear 0.18, 0.45, 0.8) against the truth's, sRGB;\n"
       "lfedit: lfedit matte's default; propagate: the same with the matting Laplacian's\n"
       "propagation (BayesOptions::propagation_weight 10); infoflow: OpenCV's, given the true\n"
       "trimap grown by 7 px, F from the plate\n";
  std::snprintf(line, sizeof line, "%-18s %-10s %6s %8s %8s %8s %8s %8s %9s\n", "image", "method",
                "match%", "SAD", "SAD fg", "SAD bg", "SAD mix", "PSNR dB", "s/Mpix");
  t << line;
  for (const HardMatteRow& r : rows) {
    std::snprintf(line, sizeof line, "%-18s %-10s %6.1f %8.3f %8.3f %8.3f %8.3f %8.2f %9.3f\n",
                  r.image.c_str(), r.method.c_str(), 100.0 * r.plate_match, r.sad, r.sad_foreground,
                  r.sad_background, r.sad_mixed, r.psnr_db, r.seconds_per_mpix);
    t << line;
  }
  std::vector<std::string> methods;
  for (const HardMatteRow& r : rows)
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end())
      methods.push_back(r.method);
  t << "\nmedians:\n";
  std::snprintf(line, sizeof line, "%-10s %8s %8s %8s %8s %8s %8s %9s\n", "method", "SAD", "SAD fg",
                "SAD bg", "SAD mix", "PSNR dB", "worst dB", "s/Mpix");
  t << line;
  struct Medians {
    double sad, fg, bg, mixed, psnr, worst_psnr, seconds_per_mpix;
  };
  auto medians = [&](const std::string& m) {
    std::vector<double> sad, fg, bg, mix, psnr, spm;
    for (const HardMatteRow& r : rows) {
      if (r.method != m) continue;
      sad.push_back(r.sad);
      fg.push_back(r.sad_foreground);
      bg.push_back(r.sad_background);
      mix.push_back(r.sad_mixed);
      psnr.push_back(r.psnr_db);
      spm.push_back(r.seconds_per_mpix);
    }
    const double worst = psnr.empty() ? kNaN : *std::min_element(psnr.begin(), psnr.end());
    return Medians{median(sad),  median(fg), median(bg), median(mix),
                   median(psnr), worst,      median(spm)};
  };
  for (const std::string& m : methods) {
    const Medians v = medians(m);
    std::snprintf(line, sizeof line, "%-10s %8.3f %8.3f %8.3f %8.3f %8.2f %8.2f %9.3f\n", m.c_str(),
                  v.sad, v.fg, v.bg, v.mixed, v.psnr, v.worst_psnr, v.seconds_per_mpix);
    t << line;
  }
  // The targets.
  const Medians lf = medians("lfedit");
  size_t better = 0, images = 0;
  for (const HardMatteRow& r : rows) {
    if (r.method != "lfedit") continue;
    ++images;
    for (const HardMatteRow& d : rows)
      if (d.method == "difference" && d.image == r.image && r.sad < d.sad) ++better;
  }
  t << "\ntargets: composite median " << number(lf.psnr, 2)
    << " dB (>= 32); better than difference "
    << "keying (SAD) on " << better << " of " << images << " (all)";
  if (std::find(methods.begin(), methods.end(), "infoflow") != methods.end()) {
    const Medians inf = medians("infoflow");
    t << "; SAD median " << number(lf.sad, 3) << " vs infoFlow's " << number(inf.sad, 3)
      << " (at most); time per Mpix " << number(lf.seconds_per_mpix, 3) << " vs infoFlow's "
      << number(inf.seconds_per_mpix, 3) << " (at most half)";
  }
  t << "\n";
  return t.str();
}

std::vector<ArrayMatteRow> bench_matte_array_rows(const ArraySuiteOptions& options) {
  struct Setup {
    std::string name;
    ArrayCaptureOptions capture;
    bool photographs;
  };
  std::vector<Setup> setups;
  {
    Setup a{"3x3 photographs", {}, true};
    a.capture.size = options.size;
    setups.push_back(a);
    Setup b{"1x5 procedural", {}, false};
    b.capture.rows = 1;
    b.capture.cols = 5;
    b.capture.spacing = 0.07;
    b.capture.object_depth = b.capture.st_depth = 1.5;
    b.capture.st_half_width = 0.45;
    b.capture.size = options.size * 5 / 6;
    b.capture.noise = 0.02;
    b.capture.seed = 5;
    setups.push_back(b);
  }
  const Image flat(4, 4, Rgba(0.18f, 0.45f, 0.8f, 1.0f));
  std::vector<ArrayMatteRow> rows;
  Progress progress("bench matte array", setups.size(), options.quiet);
  for (const Setup& setup : setups) {
    const ArrayMattingCapture a = array_matting_capture(
        setup.photographs ? options.data : fs::path("/nonexistent"), setup.capture);
    const MattingCapture& cap = a.capture;
    const size_t nv = cap.images.views.size();
    std::vector<const Image*> images, plates;
    for (size_t v = 0; v < nv; ++v) {
      images.push_back(&cap.images.views[v]);
      plates.push_back(&cap.plates.views[v]);
    }
    const BayesOptions bayes;
    const ArrayEvidence evidence = array_evidence(images, plates, cap.images.info, bayes, {});
    for (size_t v = 0; v < nv; ++v) {
      const Image& truth = cap.truth.views[v];
      const int w = truth.width, h = truth.height;
      Image background(w, h);
      for (Rgba& p : background.pixels) p = flat.pixels[0];
      Image truth_over(w, h);
      for (size_t i = 0; i < truth.pixels.size(); ++i) {
        const Rgba& t = truth.pixels[i];
        truth_over.pixels[i] =
            Rgba(glm::vec3(t) + (1.0f - t.a) * glm::vec3(background.pixels[i]), 1.0f);
      }
      for (const char* method : {"single", "array"}) {
        const bool with_array = std::string(method) == "array";
        const auto t0 = std::chrono::steady_clock::now();
        const Matte m = matte_bayes(*images[v], *plates[v], bayes, nullptr, nullptr,
                                    with_array ? &evidence.labels[v] : nullptr);
        ArrayMatteRow r;
        r.capture = setup.name;
        r.method = method;
        r.view = int(v);
        r.seconds = seconds_since(t0) + (with_array ? evidence.seconds / double(nv) : 0.0);
        double fg = 0.0, bg = 0.0, mixed = 0.0, hole = 0.0, patch = 0.0;
        size_t nh = 0, np = 0;
        for (size_t i = 0; i < truth.pixels.size(); ++i) {
          const float t = truth.pixels[i].a;
          const double e = std::abs(double(m.alpha[i]) - double(t));
          (t >= 1.0f ? fg : t <= 0.0f ? bg : mixed) += e;
          if (a.hole[v][i]) hole += m.alpha[i], ++nh;
          if (a.patch[v][i]) patch += m.alpha[i], ++np;
        }
        r.sad_foreground = fg * 1e-3;
        r.sad_background = bg * 1e-3;
        r.sad_mixed = mixed * 1e-3;
        r.sad = r.sad_foreground + r.sad_background + r.sad_mixed;
        r.hole_alpha = nh ? hole / double(nh) : kNaN;
        r.patch_alpha = np ? patch / double(np) : kNaN;
        r.psnr_db = psnr_srgb(composite_over(m, background), truth_over);
        rows.push_back(r);
      }
    }
    progress.advance();
  }
  progress.finish();
  return rows;
}

std::string bench_matte_array(const std::vector<ArrayMatteRow>& rows) {
  std::ostringstream t;
  char line[256];
  t << "array captures: a flat object 0.3 m before a wall, one real hole and one patch of the\n"
       "wall's colours (as the centre camera sees it); every view matted alone (single) and with\n"
       "the other views' evidence (array); SAD in thousands; PSNR over a flat new background;\n"
       "hole/patch: mean alpha 2 px inside them (truth 0 and 1); seconds per view (array: its\n"
       "share of the evidence included)\n";
  std::snprintf(line, sizeof line, "%-16s %-7s %4s %7s %7s %7s %7s %8s %6s %6s %8s\n", "capture",
                "method", "view", "SAD", "SAD fg", "SAD bg", "SAD mix", "PSNR dB", "hole", "patch",
                "seconds");
  t << line;
  for (const ArrayMatteRow& r : rows) {
    std::snprintf(line, sizeof line,
                  "%-16s %-7s %4d %7.3f %7.3f %7.3f %7.3f %8.2f %6.3f %6.3f %8.3f\n",
                  r.capture.c_str(), r.method.c_str(), r.view, r.sad, r.sad_foreground,
                  r.sad_background, r.sad_mixed, r.psnr_db, r.hole_alpha, r.patch_alpha, r.seconds);
    t << line;
  }
  t << "\nper capture and method: median SAD and PSNR, worst hole (max) and patch (min) alpha\n";
  std::vector<std::pair<std::string, std::string>> groups;
  for (const ArrayMatteRow& r : rows)
    if (std::find(groups.begin(), groups.end(), std::pair{r.capture, r.method}) == groups.end())
      groups.push_back({r.capture, r.method});
  for (const auto& [capture, method] : groups) {
    std::vector<double> sad, psnr, secs;
    double worst_hole = 0.0, worst_patch = 1.0;
    for (const ArrayMatteRow& r : rows) {
      if (r.capture != capture || r.method != method) continue;
      sad.push_back(r.sad);
      psnr.push_back(r.psnr_db);
      secs.push_back(r.seconds);
      worst_hole = std::max(worst_hole, r.hole_alpha);
      worst_patch = std::min(worst_patch, r.patch_alpha);
    }
    std::snprintf(line, sizeof line,
                  "%-16s %-7s SAD %7.3f  PSNR %6.2f dB  hole <= %5.3f  patch >= %5.3f  %6.3f s\n",
                  capture.c_str(), method.c_str(), median(sad), median(psnr), worst_hole,
                  worst_patch, median(secs));
    t << line;
  }
  t << "targets (array): hole <= 0.05 and patch >= 0.95 in every view\n";
  return t.str();
}

std::string bench_matte(const BenchMatteOptions& options) {
  const std::vector<BenchMatteRow> rows = bench_matte_rows(options);

  // Medians per configuration, in the rows' order.
  std::vector<BenchMatteRow> medians;
  std::vector<size_t> counts;
  for (const BenchMatteRow& r : rows) {
    const bool seen = std::any_of(medians.begin(), medians.end(), [&](const BenchMatteRow& m) {
      return m.method == r.method && m.config == r.config;
    });
    if (seen) continue;
    std::vector<double> sad, band, mse, grad, conn, spm, psnr;
    for (const BenchMatteRow& s : rows) {
      if (s.method != r.method || s.config != r.config) continue;
      sad.push_back(s.errors.sad);
      band.push_back(s.band_sad);
      mse.push_back(s.errors.mse);
      grad.push_back(s.errors.gradient);
      conn.push_back(s.errors.connectivity);
      spm.push_back(s.seconds_per_mpix);
      psnr.push_back(s.psnr_db);
    }
    BenchMatteRow m;
    m.method = r.method;
    m.config = r.config;
    m.image = "median";
    m.errors.sad = median(sad);
    m.band_sad = median(band);
    m.errors.mse = median(mse);
    m.errors.gradient = median(grad);
    m.errors.connectivity = median(conn);
    m.seconds_per_mpix = median(spm);
    m.psnr_db = median(psnr);
    medians.push_back(m);
    counts.push_back(sad.size());
  }

  const auto line = [](const BenchMatteRow& r, bool markdown) {
    const std::string cells[] = {bench_method_name(r.method),
                                 r.config,
                                 r.image + (r.hard ? " (hard)" : ""),
                                 number(r.errors.sad, 3),
                                 number(r.band_sad, 3),
                                 number(r.errors.mse * 1e3, 4),
                                 number(r.errors.gradient, 3),
                                 number(r.errors.connectivity, 3),
                                 number(r.seconds_per_mpix, 3),
                                 number(r.psnr_db, 2)};
    char s[256];
    if (markdown) {
      std::string out = "|";
      for (const std::string& c : cells) out += " " + c + " |";
      return out + "\n";
    }
    std::snprintf(s, sizeof s, "%-13s %-13s %-12s %9s %9s %9s %9s %9s %9s %8s\n", cells[0].c_str(),
                  cells[1].c_str(), cells[2].c_str(), cells[3].c_str(), cells[4].c_str(),
                  cells[5].c_str(), cells[6].c_str(), cells[7].c_str(), cells[8].c_str(),
                  cells[9].c_str());
    return std::string(s);
  };
  const char* head_cells[] = {"method",  "config",   "image",    "SAD",    "SAD band",
                              "MSE e-3", "gradient", "connect.", "s/Mpix", "PSNR dB"};
  char head[256];
  std::snprintf(head, sizeof head, "%-13s %-13s %-12s %9s %9s %9s %9s %9s %9s %8s\n", head_cells[0],
                head_cells[1], head_cells[2], head_cells[3], head_cells[4], head_cells[5],
                head_cells[6], head_cells[7], head_cells[8], head_cells[9]);
  std::string md_head = "|", md_rule = "|";
  for (const char* c : head_cells) {
    md_head += std::string(" ") + c + " |";
    md_rule += "---|";
  }
  md_head += "\n" + md_rule + "\n";

  std::ostringstream table, md, csv;
  const int threads = worker_count();
  const std::string about =
      "errors over all pixels (SAD, gradient and connectivity in thousands, MSE ×1000); SAD "
      "band: SAD over the true trimap's unknown band (infoFlow's, the benchmark's region); "
      "s/Mpix wall-clock on " +
      std::to_string(threads) +
      " thread(s) (infoFlow runs on one); PSNR: the matte over a new background against the "
      "true composite (sRGB)\n";
  table << "composites: scale " << number(options.scale, 3) << ", noise 0.01, 8-bit; " << about;
  table << head;
  md << "# lfedit bench matte\n\nComposites at scale " << number(options.scale, 3)
     << ", noise σ = 0.01, 8-bit; " << about << "\n## Per image\n\n"
     << md_head;
  csv << "method,config,image,hard,sad,sad_band,mse,gradient,connectivity,seconds,seconds_per_mpix,"
         "psnr_db,ill_conditioned\n";
  for (const BenchMatteRow& r : rows) {
    table << line(r, false);
    md << line(r, true);
    csv << bench_method_name(r.method) << "," << r.config << "," << r.image << ","
        << (r.hard ? 1 : 0) << "," << csv_number(r.errors.sad) << "," << csv_number(r.band_sad)
        << "," << csv_number(r.errors.mse) << "," << csv_number(r.errors.gradient) << ","
        << csv_number(r.errors.connectivity) << "," << csv_number(r.seconds) << ","
        << csv_number(r.seconds_per_mpix) << "," << csv_number(r.psnr_db) << ","
        << r.ill_conditioned << "\n";
  }
  table << "\nmedians over " << (counts.empty() ? 0 : counts[0]) << " images:\n" << head;
  md << "\n## Medians\n\n" << md_head;
  for (const BenchMatteRow& m : medians) {
    table << line(m, false);
    md << line(m, true);
  }
  if (!options.out.empty()) {
    fs::create_directories(options.out);
    const fs::path png = options.out / "bench_matte.png";
    const std::string plot = plot_summary(medians, png);
    md << "\n" << plot << "\n";
    if (plot.rfind("plot: ", 0) == 0) md << "\n![errors against run time](bench_matte.png)\n";
    write_file_atomic(options.out / "bench_matte.md", md.str());
    write_file_atomic(options.out / "bench_matte.csv", csv.str());
    table << "markdown: " << (options.out / "bench_matte.md").string() << "\n";
    table << "csv: " << (options.out / "bench_matte.csv").string() << "\n";
    table << plot << "\n";
  }
  return table.str();
}

int run_bench_matte(const std::vector<std::string>& argv) {
  const Args args(
      argv,
      {"--data", "--scale", "--methods", "--trimap-dilate", "--seed", "-o", "--out", "--suite"},
      {"--no-sweep", "--no-infoflow"});
  if (!args.positional().empty()) throw Error("unexpected argument '" + args.positional()[0] + "'");
  const std::string suite = args.value("--suite").value_or("standard");
  if (suite != "standard" && suite != "hard" && suite != "array")
    throw Error("--suite: expected standard, hard or array, got '" + suite + "'");
  // --scale, in (0, 1], or `fallback`.
  const auto scale_or = [&](double fallback) {
    const std::optional<std::string> v = args.value("--scale");
    if (!v) return fallback;
    const double scale = parse_number(*v, "--scale");
    if (!(scale > 0.0 && scale <= 1.0))
      throw Error("--scale: expected a number in (0, 1], got " + *v);
    return scale;
  };
  if (suite == "array") {
    ArraySuiteOptions a;
    a.data = args.value("--data").value_or("../shared/data");
    a.quiet = args.flag("--quiet");
    if (args.value("--scale")) a.size = std::max(32, int(std::lround(240 * scale_or(1.0))));
    const std::string table = bench_matte_array(bench_matte_array_rows(a));
    std::cout << table;
    const std::optional<std::string> out =
        args.value("-o") ? args.value("-o") : args.value("--out");
    if (out) {
      fs::create_directories(*out);
      write_file_atomic(fs::path(*out) / "bench_matte_array.txt", table);
    }
    return 0;
  }
  if (suite == "hard") {
    HardMatteOptions h;
    h.data = args.value("--data").value_or("../shared/data");
    h.scale = scale_or(h.scale);
    if (auto v = args.value("--seed")) h.seed = uint32_t(parse_positive_int(*v, "--seed"));
    h.infoflow = !args.flag("--no-infoflow");
    h.quiet = args.flag("--quiet");
    const std::string table = bench_matte_hard(bench_matte_hard_rows(h));
    std::cout << table;
    const std::optional<std::string> out =
        args.value("-o") ? args.value("-o") : args.value("--out");
    if (out) {
      fs::create_directories(*out);
      write_file_atomic(fs::path(*out) / "bench_matte_hard.txt", table);
    }
    return 0;
  }
  BenchMatteOptions options;
  options.data = args.value("--data").value_or("../shared/data/alphamatting_gt");
  options.scale = scale_or(options.scale);
  if (auto v = args.value("--methods")) options.methods = parse_methods(*v);
  if (auto v = args.value("--trimap-dilate")) {
    options.trimap_dilate = parse_int(*v, "--trimap-dilate");
    if (options.trimap_dilate < 0 || options.trimap_dilate > 100)
      throw Error("--trimap-dilate: expected 0..100 pixels, got " + *v);
  }
  if (auto v = args.value("--seed")) options.seed = uint32_t(parse_positive_int(*v, "--seed"));
  if (auto v = args.value("-o")) options.out = *v;
  if (auto v = args.value("--out")) options.out = *v;
  options.sweep = !args.flag("--no-sweep");
  options.quiet = args.flag("--quiet");
  std::cout << bench_matte(options);
  return 0;
}

const char* const kBenchMatteUsageText = kBenchMatteUsage;

}  // namespace lf::matting
