#include "capture.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "files.hpp"
#include "json_errors.hpp"
#include "lf/error.hpp"

namespace lf::detail {

namespace fs = std::filesystem;

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

namespace {

// Half a cell beyond the outermost cameras along one axis: the mean spacing of `centres`.
double half_cell(const std::vector<double>& centres, double fallback) {
  if (centres.size() < 2) return 0.5 * fallback;
  return 0.5 * std::abs(centres.back() - centres.front()) / double(centres.size() - 1);
}

}  // namespace

LightFieldInfo grid_geometry(int rows, int cols, const GridPositions& positions,
                             double fallback_spacing, const StPlane& st, int width, int height,
                             const std::string& where) {
  LF_CHECK(rows >= 1 && cols >= 1 && positions.size() == size_t(rows) * cols,
           "grid_geometry: positions do not match the grid");
  if ((rows == 1 || cols == 1) && !(fallback_spacing > 0.0)) {
    throw Error(where + ": a grid with one row or column needs a camera spacing");
  }
  std::vector<double> col_x(size_t(cols), 0.0), row_y(size_t(rows), 0.0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      col_x[size_t(c)] += positions[size_t(r) * cols + c][0] / rows;
      row_y[size_t(r)] += positions[size_t(r) * cols + c][1] / cols;
    }
  }
  for (int c = 1; c < cols; ++c) {
    if (!(col_x[size_t(c)] > col_x[size_t(c) - 1])) {
      throw Error(where + ": camera x must increase with col, but col " + std::to_string(c) +
                  " is at x = " + number_text(col_x[size_t(c)]) + " and col " +
                  std::to_string(c - 1) + " at x = " + number_text(col_x[size_t(c) - 1]));
    }
  }
  for (int r = 1; r < rows; ++r) {
    if (!(row_y[size_t(r)] < row_y[size_t(r) - 1])) {
      throw Error(where + ": camera y must decrease with row (row 0 is the top), but row " +
                  std::to_string(r) + " is at y = " + number_text(row_y[size_t(r)]) + " and row " +
                  std::to_string(r - 1) + " at y = " + number_text(row_y[size_t(r) - 1]));
    }
  }
  const double hx = half_cell(col_x, fallback_spacing);
  const double hy = half_cell(row_y, fallback_spacing);
  // Gantry jitter is snapped to the column and row means; a camera far off its line is not
  // jitter but a mislabelled view.
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const auto& p = positions[size_t(r) * cols + c];
      if (std::abs(p[0] - col_x[size_t(c)]) > 0.5 * hx ||
          std::abs(p[1] - row_y[size_t(r)]) > 0.5 * hy) {
        throw Error(
            where + ": the camera of row " + std::to_string(r) + ", col " + std::to_string(c) +
            " at (" + number_text(p[0]) + ", " + number_text(p[1]) +
            ") is more than a quarter cell off its column (x = " + number_text(col_x[size_t(c)]) +
            ") or row (y = " + number_text(row_y[size_t(r)]) + ")");
      }
    }
  }

  LightFieldInfo info;
  info.rows = rows;
  info.cols = cols;
  info.width = width;
  info.height = height;
  const double x0 = col_x.front() - hx, x1 = col_x.back() + hx;
  const double y0 = row_y.back() - hy, y1 = row_y.front() + hy;
  info.uv = Rect{Vec3(x0, y0, 0.0), Vec3(x1 - x0, 0.0, 0.0), Vec3(0.0, y1 - y0, 0.0)};
  info.st = Rect::from_center(Vec3(0.0, 0.0, -st.depth), Vec3(st.half_width, 0.0, 0.0),
                              Vec3(0.0, st.half_height, 0.0));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      ViewInfo v;
      v.row = r;
      v.col = c;
      v.a = (col_x[size_t(c)] - x0) / (x1 - x0);
      v.b = (row_y[size_t(r)] - y0) / (y1 - y0);
      info.views.push_back(v);
    }
  }
  // Extents each finite on their own can still make a rectangle that is not (a half width of
  // 1e308 doubled) or degenerate (1e308 by 1e-308): said here, naming the capture, before any
  // view is read.
  info.validate(where);
  return info;
}

std::string broken_link(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(file, ec))) return "";
  (void)fs::status(file, ec);
  if (ec && ec.value() == ELOOP) return "a loop of symbolic links";
  if (!fs::exists(file, ec))
    return "a symbolic link to " + fs::read_symlink(file, ec).string() + ", which does not exist";
  return "";
}

Image read_view(const fs::path& file, const ReadOptions& read, const fs::path& matte_file) {
  if (matte_file.empty()) return read_image(file, read);
  ReadOptions colour = read;
  colour.alpha = AlphaMode::Opaque;
  Image view = read_image(file, colour);
  // Coverage is a fraction, not a colour: read linearly, never sRGB-decoded.
  ReadOptions coverage;
  coverage.color_space = ColorSpace::Linear;
  coverage.alpha = AlphaMode::Opaque;
  const Image matte = read_image(matte_file, coverage);
  if (matte.width != view.width || matte.height != view.height) {
    throw Error(matte_file.string() + ": the matte is " + std::to_string(matte.width) + "x" +
                std::to_string(matte.height) + " but its view " + file.string() + " is " +
                std::to_string(view.width) + "x" + std::to_string(view.height));
  }
  for (size_t p = 0; p < view.pixels.size(); ++p) {
    const float a = std::clamp(matte.pixels[p].r, 0.0f, 1.0f);
    view.pixels[p] = Rgba(glm::vec3(view.pixels[p]) * a, a);
  }
  return view;
}

namespace {

// A view's texels must be what the light field stores: linear views go to half-float EXR (0 to
// 65504), sRGB views to 8 bits (0 to 1), alpha is a coverage (0 to 1). Wider files (16-bit, float)
// within that are converted; a value outside it (a float view holding negative light, or more
// than its storage holds) is refused by its file and pixel rather than clipped.
void check_view_range(const fs::path& file, const Image& view, ColorSpace space) {
  const float colour_top = space == ColorSpace::Srgb ? 1.0f : 65504.0f;
  const size_t width = size_t(std::max(view.width, 1));
  for (size_t i = 0; i < view.pixels.size(); ++i) {
    for (int c = 0; c < 4; ++c) {
      const float v = view.pixels[i][c];
      const float top = c == 3 ? 1.0f : colour_top;
      if (v >= 0.0f && v <= top * (1.0f + 1e-5f)) continue;
      char value[32];
      std::snprintf(value, sizeof value, "%g", double(v));
      const std::string range = c == 3 ? "alpha is a coverage from 0 to 1"
                                : space == ColorSpace::Srgb
                                    ? "an sRGB light field holds colours from 0 to 1 (8-bit "
                                      "views); a linear one (color_space linear) keeps more"
                                    : "a linear light field holds colours from 0 to 65504 "
                                      "(half-float views)";
      throw Error(file.string() + ": pixel (" + std::to_string(i % width) + ", " +
                  std::to_string(i / width) + ") channel " + "RGBA"[c] + " is " + value +
                  ", outside what the view can be: " + range);
    }
  }
}

}  // namespace

LightFieldInfo write_capture(const fs::path& out, LightFieldInfo info,
                             const std::vector<fs::path>& files, const ReadOptions& read,
                             const fs::path& alpha_dir, bool quiet) {
  LF_CHECK(files.size() == info.views.size(), "write_capture: one file per view");
  std::error_code ec;
  std::vector<fs::path> mattes;
  for (size_t i = 0; i < files.size(); ++i) {
    if (!fs::is_regular_file(files[i], ec)) {
      const std::string link = broken_link(files[i]);
      throw Error(files[i].string() + ": missing view (row " + std::to_string(info.views[i].row) +
                  ", col " + std::to_string(info.views[i].col) + ")" +
                  (link.empty() ? "" : ": " + link));
    }
    if (!alpha_dir.empty()) {
      mattes.push_back(alpha_dir / files[i].filename());
      if (!fs::is_regular_file(mattes.back(), ec))
        throw Error(mattes.back().string() + ": missing matte of " + files[i].string());
    }
  }
  auto load = [&](size_t i) {
    Image view = read_view(files[i], read, alpha_dir.empty() ? fs::path() : mattes[i]);
    check_view_range(files[i], view, info.color_space);
    return view;
  };
  // The first view is decoded twice (here for its size, later by a worker): a small price for
  // keeping only a few views in memory.
  const Image first = load(0);
  info.width = first.width;
  info.height = first.height;
  if (!alpha_dir.empty() && info.alpha == AlphaMode::Opaque) info.alpha = AlphaMode::Straight;
  write_lightfield(
      out, info,
      [&](int i) {
        Image view = load(size_t(i));
        if (view.width != info.width || view.height != info.height) {
          throw Error(files[size_t(i)].string() + ": the view is " + std::to_string(view.width) +
                      "x" + std::to_string(view.height) + " but " + files[0].string() +
                      " (the first view) is " + std::to_string(info.width) + "x" +
                      std::to_string(info.height) + "; all views must be the same size");
        }
        return view;
      },
      quiet);
  return read_manifest(out / "lightfield.json");
}

std::string matting_provenance(const fs::path& folder) {
  std::error_code ec;
  const fs::path file = folder / "matte.json";
  if (!fs::is_regular_file(file, ec)) return "";
  const JsonFields f(file);
  const auto root = f.parse();
  if (root.value("format", "") != "lfedit-matte") return "";
  nlohmann::ordered_json out;
  for (const char* key : {"method", "parameters", "bits"}) {
    if (root.contains(key)) out[key] = root[key];
  }
  if (auto images = root.find("images"); images != root.end() && images->is_array()) {
    uint64_t unknown = 0, ill = 0;
    for (const auto& image : *images) {
      if (!image.is_object()) continue;
      if (image.contains("unknown") && image["unknown"].is_number_unsigned())
        unknown += image["unknown"].get<uint64_t>();
      if (image.contains("ill_conditioned") && image["ill_conditioned"].is_number_unsigned())
        ill += image["ill_conditioned"].get<uint64_t>();
    }
    out["views"] = images->size();
    out["unknown_pixels"] = unknown;
    out["ill_conditioned_pixels"] = ill;
  }
  return out.dump();
}

JsonFields::json JsonFields::parse() const {
  std::ifstream in(file_, std::ios::binary);
  if (!in) throw Error(file_.string() + ": cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  try {
    json root = json::parse(text.str());
    if (!root.is_object()) fail("", "expected a JSON object, got " + found(root));
    return root;
  } catch (const json::parse_error& e) {
    throw Error(file_.string() + ": invalid JSON " + json_error_text(text.str(), e.what(), e.byte));
  } catch (const json::out_of_range& e) {  // a number beyond a double: 1e999
    throw Error(file_.string() + ": invalid JSON " + json_error_text(text.str(), e.what(), 0));
  }
}

void JsonFields::fail(const std::string& path, const std::string& what) const {
  throw Error(file_.string() + ": " + (path.empty() ? "" : path + ": ") + what);
}

std::string JsonFields::join(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string JsonFields::found(const json& j) {
  if (j.is_string()) return "the string " + j.dump();
  if (j.is_number() || j.is_boolean() || j.is_null()) return j.dump();
  return std::string(j.is_array() || j.is_object() ? "an " : "a ") + j.type_name();
}

const JsonFields::json& JsonFields::field(const json& obj, const std::string& parent,
                                          const char* key) const {
  auto it = obj.find(key);
  if (it == obj.end()) fail(join(parent, key), "missing field");
  return *it;
}

const JsonFields::json& JsonFields::object(const json& obj, const std::string& parent,
                                           const char* key) const {
  const json& j = field(obj, parent, key);
  if (!j.is_object()) fail(join(parent, key), "expected an object, got " + found(j));
  return j;
}

const JsonFields::json& JsonFields::array(const json& obj, const std::string& parent,
                                          const char* key) const {
  const json& j = field(obj, parent, key);
  if (!j.is_array()) fail(join(parent, key), "expected an array, got " + found(j));
  return j;
}

int JsonFields::integer(const json& j, const std::string& path, int min_value) const {
  if (j.is_number_integer() || j.is_number_unsigned()) {
    const auto v = j.get<long long>();
    if (v >= min_value && v < (1LL << 31)) return int(v);
    fail(path,
         "expected an integer of at least " + std::to_string(min_value) + ", got " + found(j));
  }
  fail(path, "expected an integer, got " + found(j));
}

double JsonFields::number(const json& j, const std::string& path) const {
  if (!j.is_number() || !std::isfinite(j.get<double>()))
    fail(path, "expected a number, got " + found(j));
  return j.get<double>();
}

double JsonFields::positive(const json& j, const std::string& path) const {
  const double v = number(j, path);
  if (!(v > 0.0)) fail(path, "must be positive, got " + found(j));
  return v;
}

std::string JsonFields::string(const json& j, const std::string& path) const {
  if (!j.is_string()) fail(path, "expected a string, got " + found(j));
  return j.get<std::string>();
}

std::vector<double> JsonFields::numbers(const json& j, const std::string& path, size_t n) const {
  const std::string expected = "expected an array of " + std::to_string(n) + " numbers";
  if (!j.is_array()) fail(path, expected + ", got " + found(j));
  if (j.size() != n) fail(path, expected + ", got " + std::to_string(j.size()) + " elements");
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) out.push_back(number(j[i], path + "[" + std::to_string(i) + "]"));
  return out;
}

ColorSpace JsonFields::color_space(const json& j, const std::string& path) const {
  const std::string v = string(j, path);
  if (v == "srgb") return ColorSpace::Srgb;
  if (v == "linear") return ColorSpace::Linear;
  fail(path, "expected \"srgb\" or \"linear\", got \"" + v + "\"");
}

AlphaMode JsonFields::alpha(const json& j, const std::string& path) const {
  const std::string v = string(j, path);
  if (v == "opaque") return AlphaMode::Opaque;
  if (v == "straight") return AlphaMode::Straight;
  if (v == "premultiplied") return AlphaMode::Premultiplied;
  fail(path, "expected \"opaque\", \"straight\" or \"premultiplied\", got \"" + v + "\"");
}

void refuse_existing_output(const fs::path& out, bool force) {
  std::error_code ec;
  const fs::path target = without_trailing_slash(out);
  remove_stale_temporaries(target);  // and an interrupted swap's old light field put back
  if (force || !fs::exists(fs::symlink_status(target, ec))) return;
  throw Error(target.string() + " exists; --force replaces it");
}

void warn(const IngestOptions& options, const std::string& text) {
  if (options.warnings) {
    options.warnings->push_back(text);
  } else {
    std::fprintf(stderr, "warning: %s\n", text.c_str());
  }
}

std::string source_path(const fs::path& path) {
  const fs::path normal = without_trailing_slash(path.lexically_normal());
  return normal.empty() ? std::string(".") : normal.string();
}

std::string list_names(const std::vector<std::string>& names, size_t max) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < max; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > max) s += ", ... and " + std::to_string(names.size() - max) + " more";
  return s;
}

}  // namespace lf::detail
