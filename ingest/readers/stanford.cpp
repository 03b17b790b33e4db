// The Stanford (New) Light Field Archive reader: a folder of out_RR_CC_Y_X_.png views, already
// rectified, whose names carry the gantry's camera positions. The positions, not the CC index,
// place each view in its row, because some captures ran the gantry back and forth.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <set>

#include "capture.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"

namespace lf {

namespace fs = std::filesystem;

namespace {

struct StanfordView {
  int rr = 0;
  int cc = 0;
  double y = 0.0;  // gantry units, as in the name
  double x = 0.0;
  fs::path file;
};

std::string rc_name(int rr, int cc) {
  char name[64];
  std::snprintf(name, sizeof name, "out_%02d_%02d_*", rr, cc);
  return name;
}

// The views in the folder; other image files (names that are not out_RR_CC_Y_X_) go to `other`.
std::vector<StanfordView> list_views(const fs::path& dir, std::vector<std::string>* other) {
  // out_RR_CC_Y_X_.ext: the trailing underscore is optional, numbers may be negative.
  static const std::regex kName(
      R"(out_(\d+)_(\d+)_([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)_([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)_?\.(png|jpg|jpeg))",
      std::regex::icase);
  std::vector<StanfordView> views;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    std::error_code ec;
    if (!e.is_regular_file(ec)) {
      // A view's name on a link that leads nowhere is a view that cannot be read, not a hole.
      if (const std::string link = detail::broken_link(e.path());
          !link.empty() && std::regex_match(name, m, kName))
        throw Error(e.path().string() + ": " + link);
      continue;
    }
    if (!std::regex_match(name, m, kName)) {
      if (is_image_file(e.path())) other->push_back(name);
      continue;
    }
    views.push_back(
        StanfordView{std::stoi(m[1]), std::stoi(m[2]), std::stod(m[3]), std::stod(m[4]), e.path()});
  }
  std::sort(other->begin(), other->end());
  return views;
}

}  // namespace

LightFieldInfo ingest_stanford(const fs::path& dir, const fs::path& out,
                               const StanfordOptions& stanford, const IngestOptions& options) {
  detail::refuse_existing_output(out, options.force);
  const std::string where = dir.string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(where + ": not a folder (expected a Stanford archive light field)");
  if (!(stanford.metres_per_unit != 0.0) || !std::isfinite(stanford.metres_per_unit))
    throw Error("--units: must be a non-zero number of metres per unit");
  if (!(stanford.st_depth > 0.0)) throw Error("--st-depth: must be positive");
  if (!(stanford.st_half_width >= 0.0)) throw Error("--st-half-width: must be positive");

  std::vector<std::string> other;
  std::vector<StanfordView> found = list_views(dir, &other);
  if (found.empty()) throw Error(where + ": no out_RR_CC_Y_X_.png (or .jpg) views in the folder");
  if (!other.empty()) {
    const std::string what = std::to_string(other.size()) + " image file" +
                             (other.size() == 1 ? "" : "s") +
                             " not named out_RR_CC_Y_X_: " + detail::list_names(other);
    if (!options.allow_extra) throw Error(where + ": " + what + " (--allow-extra leaves them out)");
    detail::warn(options, where + ": " + what + ", left out");
  }

  // Rows by RR; within a row every CC at most once.
  std::map<int, std::map<int, StanfordView>> by_row;
  std::set<int> all_cc;
  for (const StanfordView& v : found) {
    auto [it, fresh] = by_row[v.rr].emplace(v.cc, v);
    if (!fresh) {
      throw Error(where + ": two files for view " + rc_name(v.rr, v.cc) + ": " +
                  it->second.file.filename().string() + " and " + v.file.filename().string());
    }
    all_cc.insert(v.cc);
  }
  const int rows = int(by_row.size()), cols = int(all_cc.size());
  std::vector<std::string> holes;
  for (const auto& [rr, row] : by_row) {
    for (int cc : all_cc) {
      if (!row.count(cc)) holes.push_back(rc_name(rr, cc));
    }
  }
  if (!holes.empty()) {
    throw Error(where + ": the " + std::to_string(rows) + "x" + std::to_string(cols) +
                " grid (every RR with every CC found) misses " + std::to_string(holes.size()) +
                " view" + (holes.size() == 1 ? "" : "s") + ": " + detail::list_names(holes));
  }

  // The first row fixes the orientation: there CC runs left to right in the images.
  const auto& first_row = by_row.begin()->second;
  const double x_sign = first_row.rbegin()->second.x >= first_row.begin()->second.x ? 1.0 : -1.0;
  const double y_sign =
      rows > 1 && by_row.rbegin()->second.begin()->second.y > first_row.begin()->second.y ? -1.0
                                                                                          : 1.0;
  std::vector<fs::path> files;
  detail::GridPositions xy;
  int reversed_rows = 0;
  for (const auto& [rr, row] : by_row) {
    std::vector<StanfordView> sorted;
    for (const auto& [cc, v] : row) sorted.push_back(v);
    std::stable_sort(
        sorted.begin(), sorted.end(),
        [&](const StanfordView& p, const StanfordView& q) { return x_sign * p.x < x_sign * q.x; });
    if (cols > 1 && sorted.front().cc > sorted.back().cc) ++reversed_rows;
    for (const StanfordView& v : sorted) {
      files.push_back(v.file);
      xy.push_back({x_sign * v.x * std::abs(stanford.metres_per_unit),
                    y_sign * v.y * std::abs(stanford.metres_per_unit)});
    }
  }
  if (reversed_rows > 0 && !options.quiet) {
    std::fprintf(stderr,
                 "%s: %d of %d rows are lawnmower-ordered (CC runs backwards); placed by X\n",
                 where.c_str(), reversed_rows, rows);
  }

  // The gantry's origin is arbitrary, and the archive's views are rectified to a region in front
  // of the grid's centre: centre the grid on the z axis, where the ST rectangle is.
  std::array<double, 2> mean{0.0, 0.0};
  for (const auto& p : xy) {
    mean[0] += p[0] / double(xy.size());
    mean[1] += p[1] / double(xy.size());
  }
  for (auto& p : xy) p = {p[0] - mean[0], p[1] - mean[1]};

  ReadOptions read;
  read.color_space = ColorSpace::Srgb;
  const Image first = read_image(files[0], read);
  detail::StPlane st;
  st.depth = stanford.st_depth;
  st.half_width = stanford.st_half_width > 0.0 ? stanford.st_half_width : 0.5 * stanford.st_depth;
  st.half_height = st.half_width * first.height / first.width;
  LightFieldInfo info = detail::grid_geometry(rows, cols, xy, 0.0, st, first.width, first.height,
                                              where + ": camera positions");
  info.color_space = ColorSpace::Srgb;
  // The archive's views are opaque photographs; alpha comes only from --alpha mattes.
  info.alpha = AlphaMode::Opaque;
  read.alpha = AlphaMode::Opaque;
  info.provenance.source = "stanford:" + detail::source_path(dir);
  info.provenance.tool = "lfedit ingest stanford";
  return detail::write_capture(out, info, files, read, options.alpha_dir, options.quiet);
}

}  // namespace lf
