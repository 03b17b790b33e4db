// The generic grid reader: an already-rectified grid of views described by a hand-written
// capture manifest (schema in lf/readers.hpp). Reading the manifest is the work; the views are
// checked and copied into the NAME.lf format.
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numbers>

#include "capture.hpp"
#include "files.hpp"
#include "grid_names.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"

namespace lf {

namespace fs = std::filesystem;
using detail::JsonFields;
using json = JsonFields::json;

std::string expand_grid_pattern(const std::string& pattern, int row, int col, int cols,
                                const std::string& where) {
  std::string out;
  size_t i = 0;
  while (i < pattern.size()) {
    const char ch = pattern[i];
    if (ch == '}') throw Error(where + ": unmatched '}' in \"" + pattern + "\"");
    if (ch != '{') {
      out += ch;
      ++i;
      continue;
    }
    const size_t close = pattern.find('}', i);
    if (close == std::string::npos) throw Error(where + ": unmatched '{' in \"" + pattern + "\"");
    const std::string spec = pattern.substr(i + 1, close - i - 1);
    const size_t colon = spec.find(':');
    const std::string head = spec.substr(0, colon);
    // {row+1}, {col-1}: an offset added to the field's value.
    const size_t sign = head.find_first_of("+-");
    const std::string name = head.substr(0, sign);
    int offset = 0;
    if (sign != std::string::npos) {
      const std::string digits = head.substr(sign + 1);
      if (digits.empty() || digits.size() > 6 ||
          !std::all_of(digits.begin(), digits.end(),
                       [](unsigned char d) { return std::isdigit(d) != 0; })) {
        throw Error(where + ": field {" + spec + "}: expected an offset like {" + name +
                    "+1} (a whole number after the sign)");
      }
      offset = std::stoi(digits) * (head[sign] == '-' ? -1 : 1);
    }
    int width = 0;
    if (colon != std::string::npos) {
      const std::string pad = spec.substr(colon + 1);
      // "0N": zero padded to N digits, the only format a file name needs.
      if (pad.size() != 2 || pad[0] != '0' || !std::isdigit(static_cast<unsigned char>(pad[1])) ||
          pad[1] == '0') {
        throw Error(where + ": field {" + spec + "}: expected a padding like {" + name +
                    ":02} (zero and one digit 1-9)");
      }
      width = pad[1] - '0';
    }
    int value = 0;
    if (name == "row") {
      value = row;
    } else if (name == "col") {
      value = col;
    } else if (name == "index") {
      value = row * cols + col;
    } else {
      throw Error(where + ": unknown field {" + spec + "} (known: {row}, {col}, {index})");
    }
    value += offset;
    if (value < 0) {
      throw Error(where + ": field {" + spec + "} gives " + std::to_string(value) + " for row " +
                  std::to_string(row) + ", col " + std::to_string(col) + " (a negative number)");
    }
    char digits[32];
    std::snprintf(digits, sizeof digits, "%0*d", width, value);
    out += digits;
    i = close + 1;
  }
  return out;
}

namespace {

bool linear_extension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".exr" || ext == ".hdr";
}

// The ST plane of a manifest's "st" object; half_height may follow from the view aspect.
detail::StPlane read_st(const JsonFields& f, const json& root, int width, int height) {
  const json& st = f.object(root, "", "st");
  detail::StPlane plane;
  plane.depth = f.positive(f.field(st, "st", "depth"), "st.depth");
  const bool has_half = f.has(st, "half_width"), has_fov = f.has(st, "fov_deg");
  if (has_half == has_fov) f.fail("st", "expected one of \"half_width\" or \"fov_deg\"");
  if (has_half) {
    plane.half_width = f.positive(st["half_width"], "st.half_width");
  } else {
    const double fov = f.positive(st["fov_deg"], "st.fov_deg");
    if (!(fov < 180.0))
      f.fail("st.fov_deg", "must be below 180 degrees, got " + f.found(st["fov_deg"]));
    plane.half_width = plane.depth * std::tan(0.5 * fov * std::numbers::pi / 180.0);
  }
  plane.half_height = f.has(st, "half_height") ? f.positive(st["half_height"], "st.half_height")
                                               : plane.half_width * height / width;
  return plane;
}

// "units" (metres per unit) and "axes" (which way the numbers of a position grow).
struct Axes {
  bool right = true, up = true;
  double units = 1.0;
  std::string describe() const {
    return std::string("x ") + (right ? "right" : "left") + ", y " + (up ? "up" : "down") + ", " +
           detail::number_text(units) + " m per unit";
  }
  std::array<double, 2> metres(double x, double y) const {
    return {x * units * (right ? 1.0 : -1.0), y * units * (up ? 1.0 : -1.0)};
  }
};

Axes read_axes(const JsonFields& f, const json& root) {
  Axes a;
  if (f.has(root, "units")) a.units = f.positive(root["units"], "units");
  if (f.has(root, "axes")) {
    const json& ax = f.object(root, "", "axes");
    if (f.has(ax, "x")) {
      const std::string v = f.string(ax["x"], "axes.x");
      if (v != "right" && v != "left")
        f.fail("axes.x", "expected \"right\" or \"left\", got \"" + v + "\"");
      a.right = v == "right";
    }
    if (f.has(ax, "y")) {
      const std::string v = f.string(ax["y"], "axes.y");
      if (v != "up" && v != "down")
        f.fail("axes.y", "expected \"up\" or \"down\", got \"" + v + "\"");
      a.up = v == "up";
    }
  }
  return a;
}

// "spacing": metres between neighbouring cameras, one number or [x, y].
std::array<double, 2> read_spacing(const JsonFields& f, const json& s) {
  if (s.is_array()) {
    const auto v = f.numbers(s, "spacing", 2);
    if (!(v[0] > 0.0) || !(v[1] > 0.0)) f.fail("spacing", "must be positive, got " + s.dump());
    return {v[0], v[1]};
  }
  const double v = f.positive(s, "spacing");
  return {v, v};
}

detail::GridPositions read_positions(const JsonFields& f, const json& root, int rows, int cols,
                                     const Axes& axes, double* spacing) {
  const bool has_spacing = f.has(root, "spacing"), has_positions = f.has(root, "positions");
  if (has_spacing == has_positions)
    f.fail("", "expected one of the fields \"spacing\" or \"positions\"");
  detail::GridPositions xy;
  if (has_spacing) {
    const auto [sx, sy] = read_spacing(f, root["spacing"]);
    *spacing = std::min(sx, sy);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        xy.push_back({(c - 0.5 * (cols - 1)) * sx, (0.5 * (rows - 1) - r) * sy});
    return xy;
  }
  const json& p = f.array(root, "", "positions");
  if (p.size() != size_t(rows) * cols) {
    f.fail("positions", "expected " + std::to_string(rows * cols) + " positions (grid " +
                            std::to_string(rows) + "x" + std::to_string(cols) + "), got " +
                            std::to_string(p.size()));
  }
  for (size_t i = 0; i < p.size(); ++i) {
    const auto v = f.numbers(p[i], "positions[" + std::to_string(i) + "]", 2);
    xy.push_back(axes.metres(v[0], v[1]));
  }
  *spacing = 0.0;
  return xy;
}

// The whole text as a number, or an lf::Error naming the file, the group and the manifest.
long long whole_number(const std::string& text, const fs::path& file, const char* group,
                       const std::string& where) {
  long long v = 0;
  const char* end = text.data() + text.size();
  const char* begin = text.data() + (!text.empty() && text[0] == '+' ? 1 : 0);
  const auto r = std::from_chars(begin, end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end) {
    throw Error(file.string() + ": the group (?<" + group + ">...) matched \"" + text +
                "\", not a whole number (" + where + ")");
  }
  return v;
}

double real_number(const std::string& text, const fs::path& file, const char* group,
                   const std::string& where) {
  char* end = nullptr;
  const double v = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
    throw Error(file.string() + ": the group (?<" + group + ">...) matched \"" + text +
                "\", not a finite number (" + where + ")");
  }
  return v;
}

// Image files of the views' folders the manifest does not name, and named files not there.
void check_named_files(const JsonFields& f, const char* field, const std::vector<fs::path>& files,
                       int rows, int cols, bool allow_extra, GridReport* report) {
  const detail::FolderCheck check = detail::check_folders(files);
  const std::string views = std::to_string(files.size()) + " views (" + std::to_string(rows) + "x" +
                            std::to_string(cols) + ")";
  const std::string extra = check.extra.empty()
                                ? ""
                                : std::to_string(check.extra.size()) +
                                      " image files in the views' folder that it does not name: " +
                                      detail::list_file_names(check.extra);
  if (!check.missing.empty()) {
    std::string list;
    for (size_t i = 0; i < check.missing.size() && i < 20; ++i) {
      const size_t k =
          size_t(std::find(files.begin(), files.end(), check.missing[i]) - files.begin());
      const std::string link = detail::broken_link(check.missing[i]);
      list += (i ? ", " : "") + check.missing[i].filename().string() + " (row " +
              std::to_string(k / size_t(cols)) + ", col " + std::to_string(k % size_t(cols)) +
              (link.empty() ? "" : ": " + link) + ")";
    }
    if (check.missing.size() > 20)
      list += " and " + std::to_string(check.missing.size() - 20) + " more";
    f.fail(field, std::to_string(check.missing.size()) + " of the " + views +
                      " it names are missing: " + list + (extra.empty() ? "" : "; there are ") +
                      extra);
  }
  if (check.extra.empty()) return;
  if (!allow_extra) {
    f.fail(field, "it names " + views + " but there are " + extra +
                      " (--allow-extra ingests the named views and leaves the others)");
  }
  report->warnings.push_back(f.file().string() + ": " + field + ": ingesting the " + views +
                             " it names and leaving " + extra + " (--allow-extra)");
  report->extra = check.extra;
}

}  // namespace

namespace {

// What a grid manifest says before any view is read: the views' files and the cameras' places.
struct ParsedGrid {
  json root;
  int rows = 0, cols = 0;
  std::vector<fs::path> files;  // row-major
  detail::GridPositions xy;
  double spacing = 0.0;
  bool match = false;  // the views found by "match"
  ReadOptions read;
  GridReport report;
};

// Reads the manifest's fields; with `check_files`, the files it names must exist (and no other
// image files lie beside them unless allow_extra). "match" always lists the folder.
ParsedGrid parse_grid(const JsonFields& f, const fs::path& manifest, const IngestOptions& options,
                      bool check_files) {
  ParsedGrid g;
  GridReport& report = g.report;
  g.root = f.parse();
  const json& root = g.root;
  if (f.has(root, "format") && f.string(root["format"], "format") != "lfedit-grid")
    f.fail("format", "expected \"lfedit-grid\", got " + f.found(root["format"]));
  const int modes =
      int(f.has(root, "images")) + int(f.has(root, "files")) + int(f.has(root, "match"));
  if (modes != 1)
    f.fail("", "expected exactly one of the fields \"images\", \"files\" or \"match\"");
  const bool match = f.has(root, "match");
  std::error_code ec;
  fs::path base = manifest.parent_path();
  if (f.has(root, "folder")) {
    base /= f.string(root["folder"], "folder");
    if (!fs::is_directory(base, ec)) f.fail("folder", "not a folder: " + base.string());
  }
  int rows = 0, cols = 0;
  if (!match || f.has(root, "grid")) {
    const json& grid = f.object(root, "", "grid");
    rows = f.integer(f.field(grid, "grid", "rows"), "grid.rows", 1);
    cols = f.integer(f.field(grid, "grid", "cols"), "grid.cols", 1);
    if (int64_t(rows) * cols > 1 << 20)
      f.fail("grid", std::to_string(rows) + "x" + std::to_string(cols) + " is " +
                         std::to_string(int64_t(rows) * cols) +
                         " views, more than the 2^20 (1048576) lfedit takes");
  }
  const Axes axes = read_axes(f, root);

  std::vector<fs::path> files;
  detail::GridPositions name_xy;
  bool reordered = false;
  if (f.has(root, "images")) {
    const std::string pattern = f.string(root["images"], "images");
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const std::string name =
            expand_grid_pattern(pattern, r, c, cols, manifest.string() + ": images");
        if (name.empty()) f.fail("images", "the pattern gives an empty file name");
        files.push_back(base / name);
      }
    }
    if (rows * cols > 1 && files[0] == files[1])
      f.fail("images", "\"" + pattern + "\" names every view the same file (no {row} or {col})");
    if (check_files)
      check_named_files(f, "images", files, rows, cols, options.allow_extra, &report);
  } else if (f.has(root, "files")) {
    const json& list = f.array(root, "", "files");
    if (list.size() != size_t(rows) * cols) {
      f.fail("files", "expected " + std::to_string(rows * cols) + " file names (grid " +
                          std::to_string(rows) + "x" + std::to_string(cols) + ", row-major), got " +
                          std::to_string(list.size()));
    }
    std::map<fs::path, size_t> seen;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string at = "files[" + std::to_string(i) + "]";
      const std::string name = f.string(list[i], at);
      if (name.empty()) f.fail(at, "an empty file name");
      files.push_back(base / name);
      const auto [it, fresh] = seen.emplace(files.back().lexically_normal(), i);
      if (!fresh) {
        f.fail(at, "\"" + name + "\" is also files[" + std::to_string(it->second) +
                       "]; every view needs its own file");
      }
    }
    if (check_files) check_named_files(f, "files", files, rows, cols, options.allow_extra, &report);
  } else {
    const std::string where = manifest.string() + ": match";
    const std::string pattern = f.string(root["match"], "match");
    const detail::NamePattern np = detail::compile_name_pattern(pattern, where);
    if (!fs::is_directory(base, ec)) throw Error(where + ": no folder " + base.string());
    std::vector<fs::path> entries;
    // lfedit's own temporaries (".NAME.tmp-PID-N.png" of a killed run) are never views, nor
    // worth a note.
    for (const auto& e : fs::directory_iterator(base, ec))
      if (e.is_regular_file(ec) && !detail::is_lfedit_temporary(e.path()))
        entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    std::vector<detail::NamedView> views;
    for (const fs::path& file : entries) {
      const std::string name = file.filename().string();
      std::smatch m;
      if (!std::regex_match(name, m, np.regex)) {
        if (!fs::equivalent(file, manifest, ec)) report.ignored.push_back(file);
        continue;
      }
      detail::NamedView v;
      v.file = file;
      v.row = whole_number(m[size_t(np.row)].str(), file, "row", where);
      v.col = whole_number(m[size_t(np.col)].str(), file, "col", where);
      if (np.x) {
        v.has_position = true;
        const auto xy = axes.metres(real_number(m[size_t(np.x)].str(), file, "x", where),
                                    real_number(m[size_t(np.y)].str(), file, "y", where));
        v.x = xy[0];
        v.y = xy[1];
      }
      views.push_back(std::move(v));
    }
    if (views.empty()) {
      throw Error(where + ": no file in " + base.string() + " matches \"" + pattern + "\" (" +
                  std::to_string(report.ignored.size()) + " files there)");
    }
    detail::NamedGrid grid = detail::place_named_views(views, rows, cols, where);
    rows = grid.rows;
    cols = grid.cols;
    files = std::move(grid.files);
    name_xy = std::move(grid.positions);
    reordered = grid.reordered;
    for (std::string& note : grid.notes) report.warnings.push_back(std::move(note));
  }

  ReadOptions& read = g.read;
  read.color_space = f.has(root, "color_space")
                         ? f.color_space(root["color_space"], "color_space")
                         : (linear_extension(files[0]) ? ColorSpace::Linear : ColorSpace::Srgb);
  read.alpha = f.has(root, "alpha") ? f.alpha(root["alpha"], "alpha") : AlphaMode::Opaque;

  double& spacing = g.spacing;
  detail::GridPositions& xy = g.xy;
  if (!name_xy.empty()) {
    // The names decide; "spacing" only fills in the missing axis of a one-row/column grid.
    xy = std::move(name_xy);
    if (f.has(root, "positions")) {
      report.warnings.push_back(manifest.string() +
                                ": positions: ignored, the positions in the file names decide");
    }
    if (f.has(root, "spacing")) {
      const auto s = read_spacing(f, root["spacing"]);
      spacing = std::min(s[0], s[1]);
    } else if (cols > 1) {
      spacing = std::abs(xy[size_t(cols) - 1][0] - xy[0][0]) / (cols - 1);
    } else if (rows > 1) {
      spacing = std::abs(xy[0][1] - xy[size_t(rows - 1) * cols][1]) / (rows - 1);
    }
    report.axes = "x right, y up (from the names: " + axes.describe() + ")";
    if (reordered) report.axes += "; placed by position, not by the row/col numbers";
  } else {
    xy = read_positions(f, root, rows, cols, axes, &spacing);
    report.axes = f.has(root, "positions")
                      ? "x right, y up (from \"positions\": " + axes.describe() + ")"
                      : "x right, y up (from the grid order: col 0 left, row 0 top)";
  }
  report.files = files;
  g.rows = rows;
  g.cols = cols;
  g.files = std::move(files);
  g.match = match;
  return g;
}

// The light field geometry of the parsed grid for views of width x height.
LightFieldInfo parsed_geometry(const JsonFields& f, const ParsedGrid& g, const fs::path& manifest,
                               int width, int height) {
  const detail::StPlane st = read_st(f, g.root, width, height);
  LightFieldInfo info =
      detail::grid_geometry(g.rows, g.cols, g.xy, g.spacing, st, width, height,
                            manifest.string() + (g.match ? ": match" : ": positions"));
  info.color_space = *g.read.color_space;
  info.alpha = *g.read.alpha;
  return info;
}

}  // namespace

GridLayout read_grid_layout(const fs::path& manifest, int width, int height) {
  if (width < 1 || height < 1) throw Error(manifest.string() + ": the views have no pixels");
  const JsonFields f(manifest);
  ParsedGrid g = parse_grid(f, manifest, IngestOptions{true, {}}, /*check_files=*/false);
  GridLayout layout;
  layout.info = parsed_geometry(f, g, manifest, width, height);
  layout.files = std::move(g.files);
  return layout;
}

LightFieldInfo ingest_grid(const fs::path& manifest, const fs::path& out,
                           const IngestOptions& options, GridReport* report_out) {
  detail::refuse_existing_output(out, options.force);
  const JsonFields f(manifest);
  ParsedGrid g = parse_grid(f, manifest, options, /*check_files=*/true);
  GridReport& report = g.report;
  const std::vector<fs::path>& files = g.files;
  const ReadOptions& read = g.read;
  for (const std::string& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!report.ignored.empty()) {
    std::fprintf(stderr, "note: %s: match: %zu files do not match and are ignored: %s\n",
                 manifest.string().c_str(), report.ignored.size(),
                 detail::list_file_names(report.ignored).c_str());
  }
  std::error_code ec;

  // The ST extent may follow from the view aspect, so the first view is looked at first.
  if (!fs::is_regular_file(files[0], ec))
    throw Error(files[0].string() + ": missing view (row 0, col 0) named by " + manifest.string());
  const Image first = read_image(files[0], read);
  LightFieldInfo info = parsed_geometry(f, g, manifest, first.width, first.height);
  info.provenance.source = "grid:" + detail::source_path(manifest);
  info.provenance.tool = "lfedit ingest grid";
  info.provenance.axes = report.axes;
  info.provenance.matting_json = detail::matting_provenance(
      options.alpha_dir.empty() ? files[0].parent_path() : options.alpha_dir);
  LightFieldInfo written =
      detail::write_capture(out, info, files, read, options.alpha_dir, options.quiet);
  if (report_out) *report_out = std::move(report);
  return written;
}

}  // namespace lf
