// Helpers for the ingest tests: hand-built light field geometry and small light fields.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "lf/error.hpp"
#include "lf/lightfield.hpp"
#include "test_support.hpp"

namespace lf::test {

// A rows x cols grid of cameras `spacing` apart on z = 0 (each owning one cell of the UV
// rectangle), the ST plane at z = -1 with half extents 0.5, views of w x h texels.
inline LightFieldInfo grid_info(int rows, int cols, int w, int h,
                                ColorSpace space = ColorSpace::Linear, double spacing = 0.1) {
  LightFieldInfo info;
  info.rows = rows;
  info.cols = cols;
  info.width = w;
  info.height = h;
  info.uv = Rect{Vec3(-0.5 * cols * spacing, -0.5 * rows * spacing, 0.0),
                 Vec3(cols * spacing, 0.0, 0.0), Vec3(0.0, rows * spacing, 0.0)};
  info.st = Rect::from_center(Vec3(0.0, 0.0, -1.0), Vec3(0.5, 0.0, 0.0), Vec3(0.0, 0.5, 0.0));
  info.color_space = space;
  info.alpha = AlphaMode::Premultiplied;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      info.views.push_back(
          ViewInfo{r, c, (c + 0.5) / cols, 1.0 - (r + 0.5) / rows, view_file_name(r, c, space)});
    }
  }
  return info;
}

using TexelFn = std::function<Rgba(int view, int x, int y)>;

inline std::vector<Image> make_views(const LightFieldInfo& info, const TexelFn& texel) {
  std::vector<Image> views;
  for (int v = 0; v < info.view_count(); ++v) {
    Image im(info.width, info.height);
    for (int y = 0; y < info.height; ++y) {
      for (int x = 0; x < info.width; ++x) im.at(x, y) = texel(v, x, y);
    }
    views.push_back(std::move(im));
  }
  return views;
}

inline std::shared_ptr<LightField> make_lf(const LightFieldInfo& info, const TexelFn& texel) {
  return LightField::from_views(info, make_views(info, texel));
}

// The ray from view v's camera through the centre of its pixel (x, y) on the ST plane.
inline Ray pixel_ray(const LightFieldInfo& info, int v, int x, int y) {
  const Vec3 eye = info.camera_position(v);
  const Vec3 target = info.st.at((x + 0.5) / info.width, 1.0 - (y + 0.5) / info.height);
  return Ray{eye, target - eye};
}

// Names in `dir` that start with a dot: the temporaries of atomic writes.
inline std::vector<std::string> hidden_entries(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!name.empty() && name[0] == '.') out.push_back(name);
  }
  return out;
}

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

}  // namespace lf::test
