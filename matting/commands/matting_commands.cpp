// `lfedit matte IMAGES_DIR --plates PLATES_DIR -o MATTES_DIR`: pairing by name, checking sizes
// before any work, matting every image in parallel into a staging folder, and moving the mattes
// into place only when all of them succeeded.
#include "matting_commands.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "files.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"
#include "parallel.hpp"

namespace lf {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

using Clock = std::chrono::steady_clock;

// The images of a folder by file name without extension; two files of one name (a.png and
// a.jpg) are ambiguous, an empty folder an error.
std::map<std::string, fs::path> images_by_name(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir.string() + ": " + what + ": not a folder");
  std::map<std::string, fs::path> out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file() || !is_image_file(entry.path())) continue;
    const std::string stem = entry.path().stem().string();
    auto [it, fresh] = out.emplace(stem, entry.path());
    if (!fresh) {
      throw Error(dir.string() + ": two images named '" + stem + "' (" +
                  it->second.filename().string() + ", " + entry.path().filename().string() +
                  "): which one is meant?");
    }
  }
  if (ec) throw Error(dir.string() + ": cannot list: " + ec.message());
  if (out.empty()) throw Error(dir.string() + ": " + what + ": no images in the folder");
  return out;
}

struct Pair {
  std::string name;
  fs::path image, plate;
  fs::path image2, plate2;  // triangulation
  fs::path trimap;          // empty when automatic
  ImageHeader header;
};

std::string size_text(const ImageHeader& h) {
  return std::to_string(h.width) + "x" + std::to_string(h.height);
}

const char* method_name(MatteMethod m) {
  switch (m) {
    case MatteMethod::Bayes:
      return "bayes";
    case MatteMethod::Triangulation:
      return "triangulation";
    case MatteMethod::Difference:
      return "difference";
  }
  return "?";
}

bool same_folder(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

std::vector<Pair> pair_inputs(const MatteJob& job, int* max_bits) {
  const bool tri = job.method == MatteMethod::Triangulation;
  const size_t sets = tri ? 2 : 1;
  if (job.image_dirs.size() != sets || job.plate_dirs.size() != sets) {
    throw Error(tri ? "triangulation needs two image folders and two plate folders "
                      "(IMAGES1,IMAGES2 --plates PLATES1,PLATES2)"
                    : std::string(method_name(job.method)) +
                          " needs one image folder and one plate folder");
  }
  std::vector<std::map<std::string, fs::path>> images, plates;
  for (size_t k = 0; k < sets; ++k) {
    images.push_back(images_by_name(job.image_dirs[k], "images"));
    plates.push_back(images_by_name(job.plate_dirs[k], "plates"));
  }
  std::map<std::string, fs::path> trimaps;
  if (job.trimap_dir) trimaps = images_by_name(*job.trimap_dir, "trimaps");

  *max_bits = 8;
  std::vector<Pair> pairs;
  for (const auto& entry : images[0]) {
    // Plain names, not a structured binding: the lambda below uses them (clang before 16 cannot
    // capture a binding).
    const std::string& name = entry.first;
    const fs::path& file = entry.second;
    Pair p;
    p.name = name;
    p.image = file;
    auto find_in = [&](const std::map<std::string, fs::path>& m, const fs::path& dir,
                       const char* what) {
      auto it = m.find(name);
      if (it == m.end()) {
        throw Error(file.string() + ": no " + what + " named '" + name + ".*' in " + dir.string());
      }
      return it->second;
    };
    p.plate = find_in(plates[0], job.plate_dirs[0], "plate");
    if (tri) {
      p.image2 = find_in(images[1], job.image_dirs[1], "second image");
      p.plate2 = find_in(plates[1], job.plate_dirs[1], "second plate");
    }
    if (job.trimap_dir) p.trimap = find_in(trimaps, *job.trimap_dir, "trimap");
    p.header = read_image_header(p.image);
    *max_bits = std::max(*max_bits, p.header.bits);
    for (const fs::path* other : {&p.plate, &p.image2, &p.plate2, &p.trimap}) {
      if (other->empty()) continue;
      const ImageHeader h = read_image_header(*other);
      if (h.width != p.header.width || h.height != p.header.height) {
        throw Error(p.image.string() + " is " + size_text(p.header) + " but " + other->string() +
                    " is " + size_text(h) + ": an image and its plate must be the same size");
      }
      if (other != &p.trimap) *max_bits = std::max(*max_bits, h.bits);
    }
    pairs.push_back(std::move(p));
  }
  return pairs;
}

Image read_photo(const fs::path& file) {
  ReadOptions options;
  options.alpha = AlphaMode::Opaque;  // a photograph: any alpha channel in it is not coverage
  return read_image(file, options);
}

void check_size(const Image& image, const Pair& p, const fs::path& file) {
  if (image.width != p.header.width || image.height != p.header.height) {
    throw Error(file.string() + ": decoded as " + std::to_string(image.width) + "x" +
                std::to_string(image.height) + ", its header said " + size_text(p.header));
  }
}

// The images and plates of an array, all in memory (the evidence compares every view with
// others), and each image's view.
struct ArrayInputs {
  LightFieldInfo layout;
  std::vector<size_t> pair_of_view;  // row-major views -> pairs
  std::vector<size_t> view_of_pair;
  std::vector<Image> images, plates;         // by pair, as read
  std::unique_ptr<RigRectifier> rig;         // a rig's cameras: rectified for the evidence
  matting::ArrayEvidence evidence;           // by view
  std::vector<std::vector<uint8_t>> labels;  // by pair, on the image's own pixels
};

// Matches the manifest's views to the images by file name without extension: every view needs
// an image and every image must be a view. Errors name the manifest, the view and the file.
void match_array_views(const fs::path& manifest, const std::vector<Pair>& pairs, ArrayInputs& in) {
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec))
    throw Error(manifest.string() + ": --array: no such file");
  bool rig = false;
  {
    std::ifstream file(manifest, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(file)),
                           std::istreambuf_iterator<char>());
    const json root = json::parse(text, nullptr, false);
    rig = root.is_object() && root.contains("format") && root["format"] == "lfedit-rig";
  }
  std::vector<fs::path> files;
  if (rig) {
    // Unrectified cameras: RIG.json's images are named relative to the images' folder.
    in.rig = std::make_unique<RigRectifier>(manifest, pairs[0].image.parent_path());
    in.layout = in.rig->info();
    for (int v = 0; v < in.layout.rows * in.layout.cols; ++v) files.push_back(in.rig->image(v));
  } else {
    const ImageHeader& first = pairs[0].header;
    for (const Pair& p : pairs) {
      if (p.header.width != first.width || p.header.height != first.height) {
        throw Error(p.image.string() + " is " + size_text(p.header) + " but " +
                    pairs[0].image.string() + " is " + size_text(first) +
                    ": the views of a rectified array (--array with a grid manifest) must all be "
                    "one size");
      }
    }
    GridLayout grid = read_grid_layout(manifest, first.width, first.height);
    in.layout = grid.info;
    files = std::move(grid.files);
  }
  std::map<std::string, size_t> by_name;
  for (size_t i = 0; i < pairs.size(); ++i) by_name[pairs[i].name] = i;
  in.view_of_pair.assign(pairs.size(), SIZE_MAX);
  for (size_t v = 0; v < files.size(); ++v) {
    const std::string stem = files[v].stem().string();
    const auto it = by_name.find(stem);
    const int cols = in.layout.cols;
    if (it == by_name.end()) {
      throw Error(manifest.string() + ": view (row " + std::to_string(int(v) / cols) + ", col " +
                  std::to_string(int(v) % cols) + ") is '" + files[v].filename().string() +
                  "' but there is no image named '" + stem + ".*' among the images (" +
                  pairs[0].image.parent_path().string() + ")");
    }
    if (in.view_of_pair[it->second] != SIZE_MAX) {
      throw Error(manifest.string() + ": two views are named '" + stem + "'");
    }
    in.view_of_pair[it->second] = v;
    in.pair_of_view.push_back(it->second);
  }
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (in.view_of_pair[i] == SIZE_MAX) {
      throw Error(pairs[i].image.string() + ": not a view of the array " + manifest.string() +
                  " (its views are named like '" + files[0].filename().string() + "')");
    }
  }
}

matting::Matte matte_one(const MatteJob& job, const Pair& p, matting::MatteStats* stats,
                         const ArrayInputs* array = nullptr, size_t index = 0) {
  if (array) {
    return matting::matte_bayes(array->images[index], array->plates[index], job.bayes, nullptr,
                                stats, &array->labels[index]);
  }
  const Image image = read_photo(p.image);
  const Image plate = read_photo(p.plate);
  check_size(image, p, p.image);
  check_size(plate, p, p.plate);
  switch (job.method) {
    case MatteMethod::Bayes: {
      if (p.trimap.empty()) return matting::matte_bayes(image, plate, job.bayes, nullptr, stats);
      const matting::Trimap trimap = matting::read_trimap(p.trimap);
      return matting::matte_bayes(image, plate, job.bayes, &trimap, stats);
    }
    case MatteMethod::Difference:
      return matting::matte_difference(image, plate, job.difference, stats);
    case MatteMethod::Triangulation: {
      const Image image2 = read_photo(p.image2);
      const Image plate2 = read_photo(p.plate2);
      check_size(image2, p, p.image2);
      check_size(plate2, p, p.plate2);
      return matting::matte_triangulation(image, plate, image2, plate2, stats);
    }
  }
  LF_CHECK(false, "unknown matting method");
}

json parameters_json(const MatteJob& job) {
  json j = json::object();
  if (job.method == MatteMethod::Bayes) {
    const matting::BayesOptions& o = job.bayes;
    if (o.noise) j["noise"] = *o.noise;
    j["background_sigmas"] = o.background_sigmas;
    j["foreground_sigmas"] = o.foreground_sigmas;
    j["window"] = o.window;
    j["gaussian_sigma"] = o.gaussian_sigma;
    j["min_samples"] = o.min_samples;
    j["max_clusters"] = o.max_clusters;
    j["iterations"] = o.iterations;
    j["ill_conditioned_sigmas"] = o.ill_conditioned_sigmas;
    j["propagation_weight"] = o.propagation_weight;
    j["trimap"] = job.trimap_dir ? "given" : "automatic";
    if (job.array) j["array"] = job.array->string();
  } else if (job.method == MatteMethod::Difference) {
    if (job.difference.noise) j["noise"] = *job.difference.noise;
    j["low_sigmas"] = job.difference.low_sigmas;
    j["high_sigmas"] = job.difference.high_sigmas;
  }
  return j;
}

// A finite number for JSON (an estimate that failed is reported as 0, never NaN).
double finite_or_zero(double v) { return std::isfinite(v) ? v : 0.0; }

std::string report_json(const MatteJob& job, const MatteJobReport& report) {
  json j;
  j["format"] = "lfedit-matte";
  j["method"] = method_name(job.method);
  j["parameters"] = parameters_json(job);
  j["bits"] = report.bits;
  j["alpha"] = "straight";
  j["color_space"] = "srgb";
  j["seconds"] = finite_or_zero(report.seconds);
  if (report.array) {
    j["array"] = {{"near_m", finite_or_zero(report.array_near)},
                  {"far_m", finite_or_zero(report.array_far)},
                  {"depth_estimated", report.array_estimated},
                  {"seconds", finite_or_zero(report.array_seconds)}};
  }
  json list = json::array();
  for (const MatteJobImage& m : report.images) {
    const matting::MatteStats& s = m.stats;
    json e;
    e["file"] = m.name;
    e["width"] = m.width;
    e["height"] = m.height;
    e["unknown"] = s.unknown;
    e["ill_conditioned"] = s.ill_conditioned;
    e["saturated"] = s.saturated;
    e["noise_sigma"] = {finite_or_zero(s.noise.sigma.r), finite_or_zero(s.noise.sigma.g),
                        finite_or_zero(s.noise.sigma.b)};
    e["noise_gain"] = {finite_or_zero(s.noise.gain.r), finite_or_zero(s.noise.gain.g),
                       finite_or_zero(s.noise.gain.b)};
    e["noise_measured"] = s.noise.measured;
    e["seconds"] = finite_or_zero(s.seconds);
    if (report.array) {
      e["array_candidates"] = m.array.candidates;
      e["array_object"] = m.array.object;
      e["array_hole"] = m.array.hole;
    }
    list.push_back(e);
  }
  j["images"] = list;
  return j.dump(2) + "\n";
}

}  // namespace

MatteJobReport run_matte_job(const MatteJob& job) {
  const auto start = Clock::now();
  if (job.bits != 0 && job.bits != 8 && job.bits != 16)
    throw Error("--bits: expected 8 or 16, got " + std::to_string(job.bits));
  if (job.trimap_dir && job.method != MatteMethod::Bayes)
    throw Error("--trimap: only for --method bayes");
  if (job.array && job.method != MatteMethod::Bayes)
    throw Error("--array: only for --method bayes");
  if (job.array && job.trimap_dir)
    throw Error("--array: not with --trimap (a given trimap decides every pixel itself)");
  int max_bits = 8;
  const std::vector<Pair> pairs = pair_inputs(job, &max_bits);

  const fs::path out = detail::without_trailing_slash(job.out_dir);
  for (const auto* dirs : {&job.image_dirs, &job.plate_dirs}) {
    for (const fs::path& d : *dirs) {
      if (same_folder(d, out))
        throw Error(out.string() +
                    ": the output folder is an input folder; its files would be "
                    "overwritten");
    }
  }
  if (job.trimap_dir && same_folder(*job.trimap_dir, out))
    throw Error(out.string() + ": the output folder is the trimap folder");

  ArrayInputs array;
  if (job.array) match_array_views(*job.array, pairs, array);

  MatteJobReport report;
  report.bits = job.bits != 0 ? job.bits : (max_bits > 8 ? 16 : 8);
  report.images.resize(pairs.size());

  // The mattes are written into a folder beside MATTES_DIR (".MATTES_DIR.tmp-PID-N") that takes
  // its place once whole (replace_folder: one swap where the filesystem can), so that a kill at
  // any moment leaves the old mattes or the new, never a mix, and nothing inside either.
  std::error_code ec;
  detail::remove_stale_temporaries(out);
  if (fs::exists(fs::symlink_status(out, ec))) {
    if (!fs::is_directory(out, ec)) throw Error(out.string() + ": exists and is not a folder");
    if (!fs::is_empty(out, ec)) {
      if (!job.force) throw Error(out.string() + " exists; --force replaces it");
      // Replacing a folder means deleting it; only ever delete what lfedit matte wrote.
      if (!fs::exists(out / "matte.json", ec))
        throw Error(out.string() +
                    ": exists and is not a matte folder (no matte.json); refusing to replace it");
    }
  }
  if (out.has_parent_path()) {
    fs::create_directories(out.parent_path(), ec);
    if (ec)
      throw Error(out.string() + ": cannot create the folder " + out.parent_path().string() + ": " +
                  ec.message());
  }
  const fs::path staging = detail::temp_sibling(out, /*keep_extension=*/false);
  fs::create_directory(staging, ec);
  if (ec) throw Error(staging.string() + ": cannot create the staging folder: " + ec.message());
  auto clean_up = [&] {
    std::error_code ignore;
    fs::remove_all(staging, ignore);
  };

  try {
    if (job.array) {
      // Every view in memory, then the evidence of all of them together.
      array.images.resize(pairs.size());
      array.plates.resize(pairs.size());
      parallel_for(0, pairs.size(), [&](size_t i) {
        try {
          array.images[i] = read_photo(pairs[i].image);
          check_size(array.images[i], pairs[i], pairs[i].image);
          array.plates[i] = read_photo(pairs[i].plate);
          check_size(array.plates[i], pairs[i], pairs[i].plate);
        } catch (const Error& e) {
          const std::string what = e.what();
          if (what.find(pairs[i].image.string()) != std::string::npos ||
              what.find(pairs[i].plate.string()) != std::string::npos)
            throw;
          throw Error(pairs[i].image.string() + ": " + what);
        }
      });
      // A rig's cameras are rectified for the evidence, and its labels carried back to each
      // camera's own pixels.
      std::vector<Image> rectified_images, rectified_plates;
      if (array.rig) {
        rectified_images.resize(pairs.size());
        rectified_plates.resize(pairs.size());
        parallel_for(0, pairs.size(), [&](size_t i) {
          const int v = int(array.view_of_pair[i]);
          rectified_images[i] = array.rig->rectify(v, array.images[i]);
          rectified_plates[i] = array.rig->rectify(v, array.plates[i]);
        });
      }
      std::vector<const Image*> images, plates;
      for (size_t p : array.pair_of_view) {
        images.push_back(array.rig ? &rectified_images[p] : &array.images[p]);
        plates.push_back(array.rig ? &rectified_plates[p] : &array.plates[p]);
      }
      try {
        array.evidence =
            matting::array_evidence(images, plates, array.layout, job.bayes, job.array_options);
      } catch (const Error& e) {
        throw Error(job.array->string() + ": " + e.what());
      }
      array.labels.resize(pairs.size());
      parallel_for(0, pairs.size(), [&](size_t i) {
        const size_t v = array.view_of_pair[i];
        if (!array.rig) {
          array.labels[i] = array.evidence.labels[v];
          return;
        }
        const Image& raw = array.images[i];
        const size_t vw = size_t(array.layout.width), vh = size_t(array.layout.height);
        std::vector<uint8_t>& labels = array.labels[i];
        labels.assign(raw.pixels.size(), uint8_t(matting::ArrayLabel::None));
        for (int y = 0; y < raw.height; ++y) {
          for (int x = 0; x < raw.width; ++x) {
            const std::optional<Vec2> st = array.rig->to_view(int(v), Vec2(x + 0.5, y + 0.5));
            if (!st) continue;
            // The texel's label, else a neighbour's: the rectified texels that matched their
            // plate are not exactly the camera's pixels that do (resampling smooths the noise).
            const long tx = long(st->x), ty = long(st->y);
            uint8_t label = uint8_t(matting::ArrayLabel::None);
            for (int k = 0; k < 9 && label == uint8_t(matting::ArrayLabel::None); ++k) {
              const long nx = tx + (k == 0 ? 0 : (k - 1) % 3 - 1);
              const long ny = ty + (k == 0 ? 0 : (k - 1) / 3 - 1);
              if (nx < 0 || ny < 0 || nx >= long(vw) || ny >= long(vh)) continue;
              label = array.evidence.labels[v][size_t(ny) * vw + size_t(nx)];
            }
            labels[size_t(y) * size_t(raw.width) + size_t(x)] = label;
          }
        }
      });
      report.array = true;
      report.array_near = array.evidence.near;
      report.array_far = array.evidence.far;
      report.array_estimated = array.evidence.estimated;
      report.array_seconds = array.evidence.seconds;
      for (size_t i = 0; i < pairs.size(); ++i)
        report.images[i].array = array.evidence.counts[array.view_of_pair[i]];
    }
    Progress progress("mattes", pairs.size(), job.quiet);
    WriteOptions write;
    write.png_bits = report.bits;
    auto work = [&](size_t i) {
      const Pair& p = pairs[i];
      MatteJobImage& r = report.images[i];
      r.name = p.name + ".png";
      r.width = p.header.width;
      r.height = p.header.height;
      const auto t0 = Clock::now();
      try {
        const matting::Matte matte = matte_one(job, p, &r.stats, job.array ? &array : nullptr, i);
        write_image(staging / r.name, matting::matte_to_image(matte), write);
      } catch (const Error& e) {
        // Name the image whatever the inner message named.
        const std::string what = e.what();
        if (what.find(p.image.string()) != std::string::npos) throw;
        throw Error(p.image.string() + ": " + what);
      }
      r.stats.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      progress.advance();
    };
    // Whole images on separate cores when there are enough of them; otherwise one image at a
    // time, each solve using every core itself.
    if (pairs.size() >= size_t(worker_count())) {
      parallel_for(0, pairs.size(), work);
    } else {
      for (size_t i = 0; i < pairs.size(); ++i) work(i);
    }
    progress.finish();
    report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    write_file_atomic(staging / "matte.json", report_json(job, report));
    // Every matte exists: the new folder takes the old one's place in one step.
    detail::replace_folder(staging, out);
  } catch (const fs::filesystem_error& e) {
    clean_up();
    throw Error(out.string() + ": cannot write the mattes: " + e.code().message());
  } catch (...) {
    clean_up();
    throw;
  }
  return report;
}

std::string matte_report_table(const MatteJobReport& report) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line, "%-24s %11s %9s %7s %7s %7s %9s %8s\n", "matte", "size",
                "unknown", "%", "ill", "clipped", "noise", "seconds");
  s << line;
  for (const MatteJobImage& m : report.images) {
    const matting::MatteStats& st = m.stats;
    const double pixels = double(m.width) * double(m.height);
    const double sigma = (st.noise.sigma.r + st.noise.sigma.g + st.noise.sigma.b) / 3.0;
    const std::string size = std::to_string(m.width) + "x" + std::to_string(m.height);
    std::snprintf(line, sizeof line, "%-24s %11s %9zu %6.2f%% %7zu %7zu %9.5f %8.2f\n",
                  m.name.c_str(), size.c_str(), st.unknown,
                  pixels > 0 ? 100.0 * double(st.unknown) / pixels : 0.0, st.ill_conditioned,
                  st.saturated, sigma, st.seconds);
    s << line;
  }
  std::snprintf(line, sizeof line,
                "%zu mattes, %d-bit PNG, %.2f s (unknown: pixels solved; ill: of those, alpha "
                "from the neighbourhood where foreground and plate agree; noise: sigma, linear)\n",
                report.images.size(), report.bits, report.seconds);
  s << line;
  if (report.array) {
    size_t candidates = 0, object = 0, hole = 0;
    for (const MatteJobImage& m : report.images) {
      candidates += m.array.candidates;
      object += m.array.object;
      hole += m.array.hole;
    }
    std::snprintf(line, sizeof line,
                  "array: depth %.3f to %.3f m (%s), %.2f s; of %zu pixels matching their plate "
                  "inside the object, %zu object of the plate's colour, %zu holes, %zu left to "
                  "each image\n",
                  report.array_near, report.array_far,
                  report.array_estimated ? "estimated" : "given", report.array_seconds, candidates,
                  object, hole, candidates - object - hole);
    s << line;
  }
  return s.str();
}

namespace {

constexpr const char* kMatteUsage =
    "usage: lfedit matte IMAGES_DIR --plates PLATES_DIR -o MATTES_DIR\n"
    "                    [--method bayes|triangulation|difference] [--trimap DIR]\n"
    "                    [--noise SIGMA] [--window N] [--clusters N] [--iterations N]\n"
    "                    [--propagation W] [--array MANIFEST [--depth NEAR:FAR]]\n"
    "                    [--bits 8|16] [--force] [--quiet]\n"
    "       lfedit matte IMAGES1,IMAGES2 --plates PLATES1,PLATES2 -o MATTES_DIR\n"
    "  pulls a matte from each camera image against its clean plate (the same camera\n"
    "  without the object). Images, plates and trimaps are paired by file name without\n"
    "  extension (any format the image reader knows); each image needs a plate of its size.\n"
    "  Writes MATTES_DIR/NAME.png for every image: RGBA, straight alpha, the colour the\n"
    "  recovered foreground (sRGB), ready as views for 'lfedit ingest grid' or 'ingest rig'\n"
    "  with \"alpha\": \"straight\"; and MATTES_DIR/matte.json (method, parameters, summary).\n"
    "  Nothing is written unless every image succeeds; the new MATTES_DIR takes the old one's\n"
    "  place in one step, once whole.\n"
    "  --method      bayes (default with one plate folder): known-background Bayesian\n"
    "                matting; triangulation (default with two): the object over two\n"
    "                different plates, exact per pixel; difference: keying on the plate\n"
    "                difference\n"
    "  --trimap DIR  bayes: trimaps by name (black background, white foreground, grey\n"
    "                unknown); default: from the plate difference in units of the noise\n"
    "  --noise SIGMA camera noise, linear light (default: measured where image and plate\n"
    "                agree)\n"
    "  --window N    bayes: neighbourhood side in pixels, odd (default 15)\n"
    "  --clusters N  bayes: foreground colour clusters at most (default 3)\n"
    "  --iterations N bayes: alternating F/alpha solves per pixel at most (default 20)\n"
    "  --propagation W bayes: after the per-pixel solves, the unknown pixels together under\n"
    "                the matting Laplacian, the per-pixel alpha a data term of weight up to W\n"
    "                (10 is what bench matte --suite hard measures; default 0: off)\n"
    "  --array MANIFEST bayes: the images are the views of a camera array, each with its own\n"
    "                plate; MANIFEST is its grid manifest (rectified views, lfedit ingest\n"
    "                grid's format; the files it names need not exist yet, e.g. the mattes\n"
    "                about to be written) or its RIG.json (cameras rectified in memory as\n"
    "                ingest rig does); views matched to images by file name without\n"
    "                extension. Where one image matches its plate inside the object, the\n"
    "                other views decide: object of the plate's colour (it moves with the\n"
    "                object) or a real hole (it shows the plate, moving with the plate).\n"
    "                All views are held in memory\n"
    "  --depth NEAR:FAR with --array: the object's depth range in metres from the cameras\n"
    "                (default: estimated from its clearly foreground, textured pixels)\n"
    "  --bits        PNG depth (default: 16 when an input has more than 8 bits, else 8)\n"
    "  --force       replace a MATTES_DIR that holds files (an earlier matte's, perhaps\n"
    "                touched up by hand: refused without it)\n";

std::vector<fs::path> folder_list(const std::string& text, const std::string& what) {
  std::vector<fs::path> out;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string part =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (part.empty()) throw Error(what + ": an empty folder name in '" + text + "'");
    out.emplace_back(part);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (out.size() > 2) throw Error(what + ": at most two folders, got '" + text + "'");
  return out;
}

int run_matte(const std::vector<std::string>& argv) {
  const Args args(argv,
                  {"-o", "--output", "--plates", "--method", "--trimap", "--noise", "--window",
                   "--clusters", "--iterations", "--propagation", "--array", "--depth", "--bits"},
                  {"--force"});
  MatteJob job;
  job.quiet = args.flag("--quiet");
  job.array_options.quiet = job.quiet;
  job.image_dirs =
      folder_list(args.need(0, "the images folder (lfedit matte IMAGES_DIR ...)"), "IMAGES_DIR");
  if (args.positional().size() > 1)
    throw Error("unexpected argument '" + args.positional()[1] + "'");
  job.plate_dirs = folder_list(args.need_value("--plates"), "--plates");
  auto out = args.value("-o");
  if (!out) out = args.value("--output");
  if (!out) throw Error("missing option -o MATTES_DIR (where to write the mattes)");
  job.out_dir = *out;
  job.force = args.flag("--force");

  if (auto m = args.value("--method")) {
    if (*m == "bayes")
      job.method = MatteMethod::Bayes;
    else if (*m == "triangulation")
      job.method = MatteMethod::Triangulation;
    else if (*m == "difference")
      job.method = MatteMethod::Difference;
    else
      throw Error("--method: expected bayes, triangulation or difference, got '" + *m + "'");
  } else {
    job.method = job.plate_dirs.size() == 2 ? MatteMethod::Triangulation : MatteMethod::Bayes;
  }
  const bool tri = job.method == MatteMethod::Triangulation;
  if (tri != (job.plate_dirs.size() == 2))
    throw Error(tri ? "--method triangulation: needs two plate folders (--plates P1,P2)"
                    : "--plates: two folders are for --method triangulation");
  if (job.image_dirs.size() != job.plate_dirs.size())
    throw Error("IMAGES_DIR: " + std::to_string(job.plate_dirs.size()) +
                " plate folders need as many image folders (IMAGES1,IMAGES2)");

  if (auto v = args.value("--trimap")) job.trimap_dir = fs::path(*v);
  if (auto v = args.value("--noise")) {
    const double sigma = parse_number(*v, "--noise");
    if (!(sigma > 0.0) || sigma > 0.5)
      throw Error("--noise: expected a standard deviation in (0, 0.5] (linear light), got " + *v);
    if (tri) throw Error("--noise: not for --method triangulation");
    job.bayes.noise = sigma;
    job.difference.noise = sigma;
  }
  auto bayes_only = [&](const char* option) {
    if (job.method != MatteMethod::Bayes)
      throw Error(std::string(option) + ": only for --method bayes");
  };
  if (auto v = args.value("--window")) {
    bayes_only("--window");
    job.bayes.window = parse_positive_int(*v, "--window");
    if (job.bayes.window < 3 || job.bayes.window % 2 == 0)
      throw Error("--window: expected an odd number of pixels, 3 or more, got " + *v);
  }
  if (auto v = args.value("--clusters")) {
    bayes_only("--clusters");
    job.bayes.max_clusters = parse_positive_int(*v, "--clusters");
  }
  if (auto v = args.value("--iterations")) {
    bayes_only("--iterations");
    job.bayes.iterations = parse_positive_int(*v, "--iterations");
  }
  if (auto v = args.value("--propagation")) {
    bayes_only("--propagation");
    job.bayes.propagation_weight = parse_number(*v, "--propagation");
    if (!(job.bayes.propagation_weight >= 0.0) || job.bayes.propagation_weight > 1e6)
      throw Error("--propagation: expected a weight from 0 to 1e6, got " + *v);
  }
  if (auto v = args.value("--array")) {
    bayes_only("--array");
    job.array = fs::path(*v);
  }
  if (auto v = args.value("--depth")) {
    if (!job.array) throw Error("--depth: only with --array");
    const size_t colon = v->find(':');
    if (colon == std::string::npos)
      throw Error("--depth: expected NEAR:FAR in metres (e.g. 0.6:1.2), got '" + *v + "'");
    const double near = parse_number(v->substr(0, colon), "--depth NEAR");
    const double far = parse_number(v->substr(colon + 1), "--depth FAR");
    if (!(near > 0.0) || !(far > near) || !std::isfinite(far))
      throw Error("--depth: expected 0 < NEAR < FAR (metres), got '" + *v + "'");
    job.array_options.near = near;
    job.array_options.far = far;
  }
  if (auto v = args.value("--bits")) {
    job.bits = parse_positive_int(*v, "--bits");
    if (job.bits != 8 && job.bits != 16) throw Error("--bits: expected 8 or 16, got " + *v);
  }

  const MatteJobReport report = run_matte_job(job);
  if (!job.quiet) std::cout << matte_report_table(report);
  return 0;
}

}  // namespace

std::vector<Command> matting_commands() {
  return {{"matte", run_matte, "pull mattes from camera images against clean plates", kMatteUsage}};
}

}  // namespace lf
