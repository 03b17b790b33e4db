// The HCI 4D light field benchmark reader: parameters.cfg, the geometry it implies, and the
// ingest of its input_CamNNN.png views. HCI views are already rectified to the focal plane
// (the sensors are shifted so that every view covers the same rectangle there), so ingest is a
// check and a copy into the NAME.lf format.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>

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

HciParameters read_hci_parameters(const fs::path& cfg) {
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

  auto find = [&](const char* key) -> const CfgValue& {
    auto it = values.find(key);
    if (it == values.end()) throw Error(name + ": missing key '" + std::string(key) + "'");
    return it->second;
  };
  auto positive = [&](const char* key) {
    const CfgValue& v = find(key);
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
  auto real = [&](const char* key) { return positive(key).first; };
  auto count = [&](const char* key) {
    const auto [d, where] = positive(key);
    if (d != std::floor(d) || d > 1e6)
      throw Error(where + ": expected a whole number, got " + find(key).text);
    return int(d);
  };

  HciParameters p;
  p.focal_length_mm = real("focal_length_mm");
  p.sensor_size_mm = real("sensor_size_mm");
  p.width = count("image_resolution_x_px");
  p.height = count("image_resolution_y_px");
  p.cams_x = count("num_cams_x");
  p.cams_y = count("num_cams_y");
  p.baseline_mm = real("baseline_mm");
  p.focus_distance_m = real("focus_distance_m");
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

fs::path hci_view_file(const fs::path& dir, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "input_Cam%03d.png", index);
  return dir / name;
}

}  // namespace

LightFieldInfo ingest_hci(const fs::path& dir, const fs::path& out, const IngestOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(dir.string() + ": not a folder (expected an HCI scene)");
  const HciParameters p = read_hci_parameters(dir / "parameters.cfg");
  LightFieldInfo info = hci_geometry(p);
  info.provenance.source = "hci:" + fs::absolute(dir, ec).lexically_normal().string();
  info.provenance.tool = "lfedit ingest hci";

  // A missing view is found before any decoding, so the error comes at once.
  for (int i = 0; i < info.view_count(); ++i) {
    const fs::path file = hci_view_file(dir, i);
    if (!fs::is_regular_file(file, ec)) {
      throw Error(file.string() + ": missing view (row " + std::to_string(i / p.cams_x) + ", col " +
                  std::to_string(i % p.cams_x) + ") of the " + std::to_string(p.cams_y) + "x" +
                  std::to_string(p.cams_x) + " capture");
    }
  }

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
        if (view.width != p.width || view.height != p.height) {
          throw Error(file.string() + ": the view is " + std::to_string(view.width) + "x" +
                      std::to_string(view.height) + " but parameters.cfg says " +
                      std::to_string(p.width) + "x" + std::to_string(p.height));
        }
        return view;
      },
      options.quiet);
  return read_manifest(out / "lightfield.json");
}

}  // namespace lf
