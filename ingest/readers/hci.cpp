// The HCI 4D light field benchmark reader: parameters.cfg, the geometry it implies, and the
// ingest of its input_CamNNN.png views. HCI views are already rectified to the focal plane
// (the sensors are shifted so that every view covers the same rectangle there), so ingest is a
// check and a copy into the NAME.lf format.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <stdexcept>
#include <vector>

#include "capture.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"

namespace lf {

namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

struct CfgValue {
  std::string text;
  int line = 0;
};

}  // namespace

namespace {

// The keys of parameters.cfg this reader uses, in the order errors list them.
constexpr const char* kKeys[] = {
    "focal_length_mm", "sensor_size_mm", "image_resolution_x_px", "image_resolution_y_px",
    "num_cams_x",      "num_cams_y",     "baseline_mm",           "focus_distance_m"};

// A parsed parameters.cfg: every key it has, checked as it is read; absent keys stay unset.
struct HciConfig {
  std::optional<double> focal_length_mm, sensor_size_mm, baseline_mm, focus_distance_m;
  std::optional<int> width, height, cams_x, cams_y;
  std::vector<std::string> missing;  // of kKeys, in that order
};

HciConfig parse_hci_config(const fs::path& cfg) {
  const std::string name = cfg.string();
  std::ifstream in(cfg);
  if (!in) throw Error(name + ": cannot open the HCI parameters file");

  // INI: [sections], "key = value", comments after # or ;. HCI keys are unique across sections.
  std::map<std::string, CfgValue> values;
  std::string raw;
  for (int line = 1; std::getline(in, raw); ++line) {
    std::string text = raw.substr(0, raw.find_first_of("#;"));
    text = trim(text);
    if (text.empty() || (text.front() == '[' && text.back() == ']')) continue;
    const size_t eq = text.find('=');
    if (eq == std::string::npos || trim(text.substr(0, eq)).empty()) {
      throw Error(name + ":" + std::to_string(line) + ": expected 'key = value', got '" + text +
                  "'");
    }
    values[trim(text.substr(0, eq))] = CfgValue{trim(text.substr(eq + 1)), line};
  }

  auto positive = [&](const char* key) -> std::optional<std::pair<double, std::string>> {
    auto it = values.find(key);
    if (it == values.end()) return std::nullopt;
    const CfgValue& v = it->second;
    const std::string where = name + ":" + std::to_string(v.line) + ": " + key;
    size_t used = 0;
    double d = 0.0;
    try {
      d = std::stod(v.text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v.text.size() || !std::isfinite(d)) {
      throw Error(where + ": expected a number, got '" + v.text + "'");
    }
    if (!(d > 0.0)) throw Error(where + ": must be positive, got " + v.text);
    return std::pair<double, std::string>(d, where);
  };
  auto real = [&](const char* key) -> std::optional<double> {
    if (auto v = positive(key)) return v->first;
    return std::nullopt;
  };
  auto count = [&](const char* key) -> std::optional<int> {
    const auto v = positive(key);
    if (!v) return std::nullopt;
    if (v->first != std::floor(v->first))
      throw Error(v->second + ": expected a whole number, got " + values[key].text);
    if (v->first > 1e6)
      throw Error(v->second + ": expected at most 1000000, got " + values[key].text);
    return int(v->first);
  };

  HciConfig c;
  c.focal_length_mm = real("focal_length_mm");
  c.sensor_size_mm = real("sensor_size_mm");
  c.width = count("image_resolution_x_px");
  c.height = count("image_resolution_y_px");
  c.cams_x = count("num_cams_x");
  c.cams_y = count("num_cams_y");
  c.baseline_mm = real("baseline_mm");
  c.focus_distance_m = real("focus_distance_m");
  for (const char* key : kKeys) {
    if (!values.count(key)) c.missing.push_back(key);
  }
  return c;
}

std::string quoted_list(const std::vector<std::string>& keys) {
  std::string s;
  for (size_t i = 0; i < keys.size(); ++i) s += (i ? ", '" : "'") + keys[i] + "'";
  return s;
}

}  // namespace

HciParameters read_hci_parameters(const fs::path& cfg) {
  const HciConfig c = parse_hci_config(cfg);
  if (!c.missing.empty()) {
    throw Error(cfg.string() + ": missing key" + (c.missing.size() > 1 ? "s " : " ") +
                quoted_list(c.missing));
  }
  HciParameters p;
  p.focal_length_mm = *c.focal_length_mm;
  p.sensor_size_mm = *c.sensor_size_mm;
  p.width = *c.width;
  p.height = *c.height;
  p.cams_x = *c.cams_x;
  p.cams_y = *c.cams_y;
  // As for the other readers: a grid of more cameras than 2^20 is refused before its geometry
  // (a view list of that many) is built.
  if (int64_t(p.cams_x) * p.cams_y > 1 << 20)
    throw Error(cfg.string() + ": num_cams_x x num_cams_y = " + std::to_string(p.cams_x) + " x " +
                std::to_string(p.cams_y) + " = " + std::to_string(int64_t(p.cams_x) * p.cams_y) +
                " cameras, more than the 2^20 (1048576) lfedit takes");
  p.baseline_mm = *c.baseline_mm;
  p.focus_distance_m = *c.focus_distance_m;
  return p;
}

LightFieldInfo hci_geometry(const HciParameters& p) {
  const double baseline = p.baseline_mm / 1000.0;
  const int nx = p.cams_x, ny = p.cams_y;
  LightFieldInfo info;
  info.rows = ny;
  info.cols = nx;
  info.width = p.width;
  info.height = p.height;
  // Every camera owns one baseline-sized cell of the UV rectangle.
  info.uv = Rect{Vec3(-0.5 * nx * baseline, -0.5 * ny * baseline, 0.0), Vec3(nx * baseline, 0, 0),
                 Vec3(0, ny * baseline, 0)};
  // The sensor size is that of the larger image side; the other side scales with the aspect.
  const double half = p.focus_distance_m * 0.5 * p.sensor_size_mm / p.focal_length_mm;
  const int larger = std::max(p.width, p.height);
  const double half_x = half * p.width / larger;
  const double half_y = half * p.height / larger;
  info.st = Rect::from_center(Vec3(0.0, 0.0, -p.focus_distance_m), Vec3(half_x, 0, 0),
                              Vec3(0, half_y, 0));
  info.color_space = ColorSpace::Srgb;
  info.alpha = AlphaMode::Opaque;
  info.views.reserve(size_t(nx) * size_t(ny));
  for (int row = 0; row < ny; ++row) {
    for (int col = 0; col < nx; ++col) {
      ViewInfo v;
      v.row = row;
      v.col = col;
      v.a = (col + 0.5) / nx;
      v.b = 1.0 - (row + 0.5) / ny;
      v.file = view_file_name(row, col, info.color_space);
      info.views.push_back(v);
    }
  }
  return info;
}

namespace {

std::string hci_view_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "input_Cam%03d.png", index);
  return name;
}

fs::path hci_view_file(const fs::path& dir, int index) { return dir / hci_view_name(index); }

// The NNN of every input_CamNNN.png in the folder (any number of digits), in order.
std::vector<int> list_hci_views(const fs::path& dir) {
  static const std::regex kName(R"(input_Cam(\d{1,7})\.png)");
  std::vector<int> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!std::regex_match(name, m, kName)) continue;
    // A name that does not round-trip (input_Cam7.png, input_Cam0063.png) is not a view name.
    const int index = std::stoi(m[1]);
    if (hci_view_name(index) == name) found.push_back(index);
  }
  std::sort(found.begin(), found.end());
  return found;
}

// "input_Cam063.png … input_Cam080.png, input_Cam090.png": consecutive runs shortened.
std::string view_ranges(const std::vector<int>& indices) {
  std::vector<std::string> runs;
  for (size_t i = 0; i < indices.size();) {
    size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    runs.push_back(j == i ? hci_view_name(indices[i])
                   : j == i + 1
                       ? hci_view_name(indices[i]) + ", " + hci_view_name(indices[j])
                       : hci_view_name(indices[i]) + " \u2026 " + hci_view_name(indices[j]));
    i = j + 1;
  }
  return detail::list_names(runs, 8);
}

std::string grid_text(int rows, int cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

}  // namespace

LightFieldInfo ingest_hci(const fs::path& dir, const fs::path& out, const IngestOptions& options,
                          const HciOverrides& overrides) {
  detail::refuse_existing_output(out, options.force);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(dir.string() + ": not a folder (expected an HCI scene)");
  const fs::path cfg_file = dir / "parameters.cfg";
  const bool has_cfg = fs::exists(cfg_file, ec);
  HciConfig cfg = has_cfg ? parse_hci_config(cfg_file) : HciConfig{};

  // The optics come from the command line or the file, nowhere else; all that are missing are
  // named at once, with the flags that give them.
  struct Need {
    std::optional<double>* value;
    const std::optional<double>& flag;
    const char* key;
    const char* option;
  };
  const Need needs[] = {
      {&cfg.focal_length_mm, overrides.focal_length_mm, "focal_length_mm", "--focal-mm MM"},
      {&cfg.sensor_size_mm, overrides.sensor_size_mm, "sensor_size_mm", "--sensor-mm MM"},
      {&cfg.baseline_mm, overrides.baseline_mm, "baseline_mm", "--baseline-mm MM"},
      {&cfg.focus_distance_m, overrides.focus_distance_m, "focus_distance_m", "--focus-m M"},
  };
  std::vector<std::string> missing_keys, missing_flags;
  for (const Need& n : needs) {
    if (n.flag) {
      if (!(*n.flag > 0.0) || !std::isfinite(*n.flag))
        throw Error(std::string(n.option) + ": must be a positive number");
      *n.value = n.flag;
    }
    if (!*n.value) {
      missing_keys.push_back(n.key);
      missing_flags.push_back(n.option);
    }
  }
  if (!missing_keys.empty()) {
    const bool one = missing_keys.size() == 1;
    if (has_cfg) {
      throw Error(cfg_file.string() + ": missing key" + (one ? " " : "s ") +
                  quoted_list(missing_keys) + " (add " + (one ? "it" : "them") +
                  " to the file, or give " + detail::list_names(missing_flags) +
                  " on the command line)");
    }
    throw Error(dir.string() + ": no parameters.cfg; the HCI geometry needs " +
                quoted_list(missing_keys) + ": give " + detail::list_names(missing_flags) +
                " on the command line (the image size comes from the views, the grid from --grid "
                "ROWSxCOLS or a square view count), or write " +
                cfg_file.string() + " with " + (one ? "that key" : "those keys"));
  }

  // The grid: --grid, else the file's num_cams_y x num_cams_x, else a square of the views.
  const std::vector<int> found = list_hci_views(dir);
  if (found.empty())
    throw Error(dir.string() + ": no input_CamNNN.png views in the folder (expected an HCI scene)");
  HciParameters p;
  p.focal_length_mm = *cfg.focal_length_mm;
  p.sensor_size_mm = *cfg.sensor_size_mm;
  p.baseline_mm = *cfg.baseline_mm;
  p.focus_distance_m = *cfg.focus_distance_m;
  std::string grid_from;
  if (overrides.rows > 0 && overrides.cols > 0) {
    p.cams_y = overrides.rows;
    p.cams_x = overrides.cols;
    grid_from = "--grid " + grid_text(p.cams_y, p.cams_x);
  } else if (cfg.cams_x && cfg.cams_y) {
    p.cams_y = *cfg.cams_y;
    p.cams_x = *cfg.cams_x;
    grid_from = "parameters.cfg: num_cams_y = " + std::to_string(p.cams_y) +
                ", num_cams_x = " + std::to_string(p.cams_x);
  } else if (cfg.cams_x || cfg.cams_y) {
    throw Error(cfg_file.string() + ": has " + (cfg.cams_x ? "num_cams_x" : "num_cams_y") +
                " but not " + (cfg.cams_x ? "num_cams_y" : "num_cams_x") +
                ": add it, or give the grid with --grid ROWSxCOLS");
  } else {
    const int n = int(found.size());
    const int side = int(std::lround(std::sqrt(double(n))));
    if (side * side != n) {
      throw Error(dir.string() + ": " + std::to_string(n) +
                  " input_CamNNN.png views are not a square grid, and " +
                  (has_cfg ? "parameters.cfg has no num_cams_x and num_cams_y"
                           : "there is no parameters.cfg") +
                  ": give the grid with --grid ROWSxCOLS");
    }
    p.cams_x = p.cams_y = side;
    grid_from = "a square of the " + std::to_string(n) + " views";
  }
  const int count = p.cams_x * p.cams_y;

  // The files against the grid, before anything is decoded.
  std::vector<int> missing, extra;
  {
    size_t k = 0;
    for (int i = 0; i < count; ++i) {
      while (k < found.size() && found[k] < i) ++k;
      if (k == found.size() || found[k] != i) missing.push_back(i);
    }
    for (int i : found) {
      if (i >= count) extra.push_back(i);
    }
  }
  const std::string capture =
      "the " + grid_text(p.cams_y, p.cams_x) + " capture (" + grid_from + ")";
  if (!missing.empty()) {
    std::string what = view_ranges(missing);
    if (missing.size() == 1) {
      what += " (row " + std::to_string(missing[0] / p.cams_x) + ", col " +
              std::to_string(missing[0] % p.cams_x) + ")";
    }
    throw Error(dir.string() + ": " + std::to_string(missing.size()) + " view" +
                (missing.size() == 1 ? "" : "s") + " of " + capture + " missing: " + what);
  }
  if (!extra.empty()) {
    const std::string what = std::to_string(extra.size()) + " input_CamNNN.png file" +
                             (extra.size() == 1 ? "" : "s") + " beyond " + capture + ": " +
                             view_ranges(extra);
    if (!options.allow_extra) {
      throw Error(dir.string() + ": " + what +
                  " (check the grid; --allow-extra ingests the first " + std::to_string(count) +
                  " and leaves " + (extra.size() == 1 ? "it" : "them") + " out)");
    }
    detail::warn(options, dir.string() + ": " + what + ", left out");
  }

  // The view size: the file's, else the first view's; every view is checked from its header.
  std::string size_from;
  if (cfg.width && cfg.height) {
    p.width = *cfg.width;
    p.height = *cfg.height;
    size_from = "parameters.cfg says";
  } else {
    const ImageHeader first = read_image_header(hci_view_file(dir, 0));
    p.width = first.width;
    p.height = first.height;
    size_from = hci_view_name(0) + " is";
  }
  auto check_size = [&](const fs::path& file, int width, int height) {
    if (width != p.width || height != p.height) {
      throw Error(file.string() + ": the view is " + std::to_string(width) + "x" +
                  std::to_string(height) + " but " + size_from + " " + std::to_string(p.width) +
                  "x" + std::to_string(p.height));
    }
  };
  for (int i = 0; i < count; ++i) {
    const fs::path file = hci_view_file(dir, i);
    ImageHeader h;
    try {
      h = read_image_header(file);
    } catch (const Error&) {
      continue;  // unreadable: read_image below names it the same way, nothing written yet
    }
    check_size(file, h.width, h.height);
  }

  LightFieldInfo info = hci_geometry(p);
  info.provenance.source = "hci:" + detail::source_path(dir);
  info.provenance.tool = "lfedit ingest hci";

  // Views are decoded as they are written (write_lightfield calls back from its workers), so
  // memory holds a few views, not the whole capture; any error leaves nothing behind.
  ReadOptions read;
  read.color_space = ColorSpace::Srgb;
  read.alpha = AlphaMode::Opaque;
  write_lightfield(
      out, info,
      [&](int i) {
        const fs::path file = hci_view_file(dir, i);
        Image view = read_image(file, read);
        check_size(file, view.width, view.height);
        return view;
      },
      options.quiet);
  return read_manifest(out / "lightfield.json");
}

}  // namespace lf
