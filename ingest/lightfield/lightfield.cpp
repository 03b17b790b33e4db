// The light field model: validation, texel storage, loading views, and quadrilinear sampling.
//
// sample() is the inner loop of the CPU renderer (about 10^8 calls for one refocused frame),
// so it allocates nothing, decodes 8-bit sRGB through a table, and computes the texel taps on
// the ST plane once for all (up to four) views it blends.
#include "lf/lightfield.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <optional>

#include "files.hpp"
#include "lf/error.hpp"
#include "lf/ktx2.hpp"
#include "parallel.hpp"

namespace lf {

namespace fs = std::filesystem;

namespace {

// Interpolation weights this close to 0 or 1 are snapped: a ray through a camera position (or a
// pixel centre) computed in floating point lands a few ulps off, and should still read exactly
// one view (one texel), as pruning expects.
constexpr double kSnap = 1e-6;
// Views of one grid column share a (and of one row b) up to this.
constexpr double kGridTolerance = 1e-9;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Two neighbours i0, i1 along one axis of the camera grid and the weight f of i1; i0 == i1 and
// f == 0 where one camera takes all the weight (clamping at the outermost row/column, or a
// snapped position). `before(p, q)` orders positions along the axis: a increases with col,
// b decreases with row.
struct AxisTaps {
  int i0 = 0;
  int i1 = 0;
  double f = 0.0;
};

template <typename Before>
AxisTaps axis_taps(const std::vector<double>& pos, double x, Before before) {
  const int n = int(pos.size());
  if (n == 1 || !before(pos[0], x)) return {0, 0, 0.0};
  if (!before(x, pos[n - 1])) return {n - 1, n - 1, 0.0};
  const int i1 = int(std::upper_bound(pos.begin(), pos.end(), x, before) - pos.begin());
  const int i0 = i1 - 1;
  const double f = (x - pos[i0]) / (pos[i1] - pos[i0]);
  if (f < kSnap) return {i0, i0, 0.0};
  if (f > 1.0 - kSnap) return {i1, i1, 0.0};
  return {i0, i1, f};
}

// The views bilinear UV interpolation blends at (a, b), with their weights; n of them non-zero.
struct ViewTaps {
  int view[4];
  float weight[4];
  int n = 0;
};

ViewTaps view_taps(const std::vector<double>& col_a, const std::vector<double>& row_b, int cols,
                   double a, double b) {
  const AxisTaps c = axis_taps(col_a, a, std::less<double>());
  const AxisTaps r = axis_taps(row_b, b, std::greater<double>());
  ViewTaps t;
  auto add = [&](int row, int col, double w) {
    if (w <= 0.0) return;
    t.view[t.n] = row * cols + col;
    t.weight[t.n] = float(w);
    ++t.n;
  };
  add(r.i0, c.i0, (1.0 - r.f) * (1.0 - c.f));
  if (c.i1 != c.i0) add(r.i0, c.i1, (1.0 - r.f) * c.f);
  if (r.i1 != r.i0) {
    add(r.i1, c.i0, r.f * (1.0 - c.f));
    if (c.i1 != c.i0) add(r.i1, c.i1, r.f * c.f);
  }
  return t;
}

// Bilinear taps inside a view at ST coordinates (a, b): texel offsets (in floats or bytes / 4)
// and weights, clamped to the edge texels within the half-texel border.
struct TexelTaps {
  size_t offset[4];
  float weight[4];
};

TexelTaps texel_taps(int width, int height, double a, double b) {
  auto axis = [](double x, int n, int* i0, int* i1, double* f) {
    x = std::clamp(x, 0.0, double(n - 1));
    const double fl = std::floor(x);
    *i0 = int(fl);
    *f = x - fl;
    if (*f < kSnap) *f = 0.0;
    if (*f > 1.0 - kSnap) {
      *f = 0.0;
      *i0 = std::min(*i0 + 1, n - 1);
    }
    *i1 = std::min(*i0 + 1, n - 1);
  };
  int x0, x1, y0, y1;
  double fx, fy;
  axis(a * width - 0.5, width, &x0, &x1, &fx);
  axis((1.0 - b) * height - 0.5, height, &y0, &y1, &fy);
  TexelTaps t;
  const size_t w = size_t(width);
  t.offset[0] = (size_t(y0) * w + size_t(x0)) * 4;
  t.offset[1] = (size_t(y0) * w + size_t(x1)) * 4;
  t.offset[2] = (size_t(y1) * w + size_t(x0)) * 4;
  t.offset[3] = (size_t(y1) * w + size_t(x1)) * 4;
  t.weight[0] = float((1.0 - fx) * (1.0 - fy));
  t.weight[1] = float(fx * (1.0 - fy));
  t.weight[2] = float((1.0 - fx) * fy);
  t.weight[3] = float(fx * fy);
  return t;
}

// Decoding tables for 8-bit texels: sRGB colour and linear alpha (code / 255, exactly as a
// decoder divides).
struct Decode8 {
  const float* colour;
  const float* alpha;
};

Decode8 decode8() {
  static const auto alpha = [] {
    std::array<float, 256> t;
    for (int c = 0; c < 256; ++c) t[size_t(c)] = float(c) / 255.0f;
    return t;
  }();
  static const float* const colour = srgb8_to_linear_table();
  return {colour, alpha.data()};
}

Rgba bilinear(const ViewTexels& v, const TexelTaps& t, const Decode8& d) {
  Rgba sum(0.0f);
  if (!v.srgb8.empty()) {
    const uint8_t* base = v.srgb8.data();
    for (int k = 0; k < 4; ++k) {
      if (t.weight[k] == 0.0f) continue;
      const uint8_t* p = base + t.offset[k];
      sum += t.weight[k] * Rgba(d.colour[p[0]], d.colour[p[1]], d.colour[p[2]], d.alpha[p[3]]);
    }
  } else {
    const float* base = v.linear.data();
    for (int k = 0; k < 4; ++k) {
      if (t.weight[k] == 0.0f) continue;
      const float* p = base + t.offset[k];
      sum += t.weight[k] * Rgba(p[0], p[1], p[2], p[3]);
    }
  }
  return sum;
}

// Premultiplied linear pixels into the light field's storage. Alpha is clamped to [0, 1], and a
// texel whose stored alpha is 0 gets colour 0 (see the header).
ViewTexels to_texels(const Image& image, ColorSpace storage) {
  ViewTexels t;
  const size_t n = image.pixels.size();
  if (storage == ColorSpace::Srgb) {
    t.srgb8.resize(n * 4);
    for (size_t i = 0; i < n; ++i) {
      const Rgba& p = image.pixels[i];
      uint8_t* out = &t.srgb8[i * 4];
      out[3] = uint8_t(std::lround(std::clamp(p.a, 0.0f, 1.0f) * 255.0f));
      for (int c = 0; c < 3; ++c) out[c] = out[3] == 0 ? 0 : linear_to_srgb8(p[c]);
    }
  } else {
    t.linear.resize(n * 4);
    for (size_t i = 0; i < n; ++i) {
      const Rgba& p = image.pixels[i];
      float* out = &t.linear[i * 4];
      out[3] = std::clamp(p.a, 0.0f, 1.0f);
      for (int c = 0; c < 3; ++c) out[c] = out[3] == 0.0f ? 0.0f : p[c];
    }
  }
  return t;
}

void check_rect(const std::string& where, const char* name, const Rect& r) {
  if (!finite(r.origin) || !finite(r.right) || !finite(r.up)) {
    throw Error(where + ": " + name + ": the rectangle has a coordinate that is not finite");
  }
  const double right_len = glm::length(r.right);
  const double up_len = glm::length(r.up);
  if (!(right_len > 0.0) || !(up_len > 0.0) ||
      !(glm::length(r.normal()) > 1e-12 * right_len * up_len)) {
    throw Error(where + ": " + name +
                ": the rectangle is degenerate (right and up are zero or parallel)");
  }
}

}  // namespace

void LightFieldInfo::validate(const std::string& where) const {
  auto fail = [&](const std::string& what) { throw Error(where + ": " + what); };
  if (version != kLightFieldFormatVersion) {
    fail("version: this lfedit reads format version " + std::to_string(kLightFieldFormatVersion) +
         ", not " + std::to_string(version));
  }
  if (rows < 1 || cols < 1) {
    fail("grid: rows and cols must be at least 1, got " + std::to_string(rows) + "x" +
         std::to_string(cols));
  }
  if (width < 1 || height < 1) {
    fail("view_size: width and height must be at least 1, got " + std::to_string(width) + "x" +
         std::to_string(height));
  }
  if (width > kMaxImageSide || height > kMaxImageSide ||
      size_t(width) * size_t(height) > kMaxImagePixels) {
    fail("view_size: " + std::to_string(width) + "x" + std::to_string(height) +
         " is larger than lfedit reads (views of at most " + std::to_string(kMaxImageSide) +
         " texels a side and " + std::to_string(kMaxImagePixels) + " in all)");
  }
  check_rect(where, "uv", uv);
  check_rect(where, "st", st);
  const size_t expected = size_t(rows) * size_t(cols);
  if (views.size() != expected) {
    fail("grid is " + std::to_string(rows) + "x" + std::to_string(cols) + " = " +
         std::to_string(expected) + " views but " + std::to_string(views.size()) + " are listed");
  }
  for (size_t i = 0; i < views.size(); ++i) {
    const ViewInfo& v = views[i];
    const std::string at = "views[" + std::to_string(i) + "]";
    const int row = int(i) / cols, col = int(i) % cols;
    if (v.row != row || v.col != col) {
      fail(at + ": expected row " + std::to_string(row) + ", col " + std::to_string(col) +
           " (views are listed row by row), got row " + std::to_string(v.row) + ", col " +
           std::to_string(v.col));
    }
    if (!std::isfinite(v.a) || !std::isfinite(v.b)) fail(at + ".uv: not finite");
    if (!inside_unit(v.a, v.b)) {
      fail(at + ".uv: (" + fmt(v.a) + ", " + fmt(v.b) + ") lies outside the UV rectangle [0,1]^2");
    }
    const ViewInfo& top = views[size_t(col)];
    const ViewInfo& left = views[size_t(row) * size_t(cols)];
    if (std::abs(v.a - top.a) > kGridTolerance) {
      fail(at + ".uv: a = " + fmt(v.a) + " differs from a = " + fmt(top.a) + " of views[" +
           std::to_string(col) + "] in the same column (the cameras must form a grid)");
    }
    if (std::abs(v.b - left.b) > kGridTolerance) {
      fail(at + ".uv: b = " + fmt(v.b) + " differs from b = " + fmt(left.b) + " of views[" +
           std::to_string(size_t(row) * size_t(cols)) +
           "] in the same row (the cameras must form a grid)");
    }
    if (row == 0 && col > 0 && !(v.a > views[i - 1].a)) {
      fail(at + ".uv: a must increase with col, but " + fmt(v.a) + " follows " +
           fmt(views[i - 1].a));
    }
    if (col == 0 && row > 0 && !(v.b < views[i - size_t(cols)].b)) {
      fail(at + ".uv: b must decrease with row (row 0 is the top row), but " + fmt(v.b) +
           " follows " + fmt(views[i - size_t(cols)].b));
    }
  }
}

std::string view_file_name(int row, int col, ColorSpace color_space) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "views/r%03d_c%03d.%s", row, col,
                color_space == ColorSpace::Srgb ? "png" : "exr");
  return buf;
}

namespace {

// The description of a texture that a killed `lfedit pack` put in place without the manifest
// that names it (pack_lightfield in ingest/pack/pack.cpp says why it goes first). The texture
// holds the manifest it was packed with (key "lfedit.lightfield"): when that describes the
// same light field as `info` but for its "texture" object, or `info` names no texture, the
// texture's own description is returned, and nullopt otherwise (no texture, a texture of
// another light field or that cannot be read: its errors come when it is read, as before).
std::optional<PackedTexture> texture_of_interrupted_pack(const fs::path& dir,
                                                         const LightFieldInfo& info) {
  const std::string name = info.texture ? info.texture->file : PackedTexture{}.file;
  const fs::path file = dir / name;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  try {
    const Ktx2File in(file);
    const auto& kv = in.texture().key_values;
    const auto it = std::find_if(kv.begin(), kv.end(),
                                 [](const auto& e) { return e.first == "lfedit.lightfield"; });
    if (it == kv.end()) return std::nullopt;
    LightFieldInfo packed = parse_manifest(it->second, file.string());
    if (!packed.texture || packed.texture->file != name) return std::nullopt;
    LightFieldInfo a = info, b = packed;
    a.texture.reset();
    b.texture.reset();
    if (manifest_to_json(a) != manifest_to_json(b)) return std::nullopt;
    if (info.texture && manifest_to_json(info) == manifest_to_json(packed)) return std::nullopt;
    return packed.texture;
  } catch (const std::exception&) {  // lf::Error, or a bad_alloc on a hostile file
    return std::nullopt;
  }
}

}  // namespace

std::shared_ptr<LightField> LightField::open(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    const bool loop = ec.value() == ELOOP;
    const bool dangling = !loop && fs::is_symlink(fs::symlink_status(dir, ec));
    throw Error(dir.string() + ": not a light field folder (" +
                (loop       ? "a loop of symbolic links"
                 : dangling ? "a symbolic link to " + fs::read_symlink(dir, ec).string() +
                                  ", which does not exist"
                 : fs::exists(dir, ec) ? "it is a file"
                                       : "no such folder") +
                ")");
  }
  const fs::path manifest = dir / "lightfield.json";
  if (!fs::exists(manifest, ec)) {
    throw Error(dir.string() + ": not a light field folder (lightfield.json is missing)");
  }
  auto lf = std::make_shared<LightField>();
  lf->info_ = read_manifest(manifest);
  if (auto texture = texture_of_interrupted_pack(dir, lf->info_)) lf->info_.texture = *texture;
  lf->dir_ = dir;
  lf->texels_.resize(lf->info_.views.size());
  lf->init_grid();
  return lf;
}

std::shared_ptr<LightField> LightField::open_view_files(const fs::path& dir) {
  std::shared_ptr<LightField> lf = open(dir);
  lf->info_.texture.reset();  // packed() is then false: load_views() reads the view files
  return lf;
}

std::shared_ptr<LightField> LightField::from_views(LightFieldInfo info, std::vector<Image> views) {
  const std::string where =
      info.provenance.source.empty() ? "in-memory light field" : info.provenance.source;
  info.validate(where);
  if (views.size() != info.views.size()) {
    throw Error(where + ": " + std::to_string(views.size()) + " view images for " +
                std::to_string(info.views.size()) + " views");
  }
  auto lf = std::make_shared<LightField>();
  lf->info_ = std::move(info);
  lf->texels_.resize(views.size());
  lf->init_grid();
  const LightFieldInfo& in = lf->info_;
  parallel_for(0, views.size(), [&](size_t i) {
    const Image& image = views[i];
    if (image.width != in.width || image.height != in.height ||
        image.pixels.size() != size_t(in.width) * size_t(in.height)) {
      throw Error(where + ": " + view_label(in, i) + " is " + std::to_string(image.width) + "x" +
                  std::to_string(image.height) + " but the light field's views are " +
                  std::to_string(in.width) + "x" + std::to_string(in.height));
    }
    if (const std::string bad = detail::first_nonfinite(image); !bad.empty()) {
      throw Error(where + ": " + view_label(in, i) + ": " + bad);
    }
    lf->texels_[i] = to_texels(image, in.color_space);
  });
  return lf;
}

void LightField::init_grid() {
  uv_hit_ = PlaneIntersector(info_.uv);
  st_hit_ = PlaneIntersector(info_.st);
  col_a_.resize(size_t(info_.cols));
  row_b_.resize(size_t(info_.rows));
  for (int c = 0; c < info_.cols; ++c) col_a_[size_t(c)] = info_.views[size_t(c)].a;
  for (int r = 0; r < info_.rows; ++r) {
    row_b_[size_t(r)] = info_.views[size_t(info_.view_index(r, 0))].b;
  }
}

void LightField::load_views(const std::vector<int>& which, Channels channels) {
  // Straight alpha is needed to premultiply; premultiplied colour is usable without its alpha.
  const bool read_alpha = info_.alpha == AlphaMode::Straight ||
                          (info_.alpha == AlphaMode::Premultiplied && channels == Channels::Rgba);
  std::vector<int> todo;
  std::vector<bool> queued(texels_.size(), false);
  for (int i : which) {
    LF_CHECK(i >= 0 && size_t(i) < texels_.size(), "view index out of range");
    const ViewTexels& t = texels_[size_t(i)];
    if (queued[size_t(i)] || (t.loaded() && (t.has_alpha || channels == Channels::Rgb))) continue;
    queued[size_t(i)] = true;
    todo.push_back(i);
  }
  if (todo.empty()) return;
  LF_CHECK(!dir_.empty(), "an in-memory light field has views that are not loaded");
  if (packed()) return load_packed_views(todo);

  ReadOptions options;
  options.color_space = info_.color_space;
  options.alpha = read_alpha ? info_.alpha : AlphaMode::Opaque;
  parallel_for(0, todo.size(), [&](size_t k) {
    const int i = todo[k];
    const fs::path file = dir_ / info_.views[size_t(i)].file;
    Image image = read_image(file, options);  // its errors name the file
    if (image.width != info_.width || image.height != info_.height) {
      throw Error(file.string() + ": the view is " + std::to_string(image.width) + "x" +
                  std::to_string(image.height) + " but lightfield.json says " +
                  std::to_string(info_.width) + "x" + std::to_string(info_.height));
    }
    ViewTexels t = to_texels(image, info_.color_space);
    t.has_alpha = read_alpha || info_.alpha == AlphaMode::Opaque;
    texels_[size_t(i)] = std::move(t);
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
    const std::lock_guard<std::mutex> lock(reads_mutex_);
    reads_.view_files += 1;
    if (!ec) reads_.view_file_bytes += (long long)size;
  });
}

DiskReads LightField::disk_reads() const {
  const std::lock_guard<std::mutex> lock(reads_mutex_);
  return reads_;
}

void LightField::unload_views(const std::vector<int>& which) {
  for (int i : which) {
    LF_CHECK(i >= 0 && size_t(i) < texels_.size(), "view index out of range");
    texels_[size_t(i)] = ViewTexels{};  // a fresh value: the vectors' memory is released
  }
}

bool LightField::packed() const {
  return info_.texture && !dir_.empty() && fs::exists(dir_ / info_.texture->file);
}

void LightField::read_packed_layers(
    const std::vector<int>& layers,
    const std::function<void(int layer, const std::vector<uint8_t>& bytes)>& use,
    bool parallel) const {
  LF_CHECK(packed(), "read_packed_layers of a light field that is not packed");
  const PackedTexture& packed = *info_.texture;
  const TextureLayout& layout = packed.layout;
  const fs::path file = dir_ / packed.file;
  const Ktx2File in(file);  // header and index only, checked field by field
  const auto count = [&](int layers_read) {
    const std::lock_guard<std::mutex> lock(reads_mutex_);
    reads_.texture_opens += 1;
    reads_.texture_header_bytes += (long long)in.header_bytes();
    reads_.texture_layers += layers_read;
    reads_.texture_bytes += (long long)in.bytes_read();
  };
  const Ktx2Texture& tex = in.texture();
  if (tex.width != layout.layer_width || tex.height != layout.layer_height ||
      tex.layers != layout.layers || tex.format != layout.format) {
    count(0);
    throw Error(file.string() + ": the texture is " + format_name(tex.format) + " " +
                std::to_string(tex.width) + "x" + std::to_string(tex.height) + "x" +
                std::to_string(tex.layers) + " but lightfield.json's \"texture\" says " +
                format_name(layout.format) + " " + std::to_string(layout.layer_width) + "x" +
                std::to_string(layout.layer_height) + "x" + std::to_string(layout.layers));
  }
  std::vector<bool> seen(size_t(tex.layers), false);
  for (int layer : layers) {
    LF_CHECK(layer >= 0 && layer < tex.layers && !seen[size_t(layer)],
             "read_packed_layers: a layer out of range or asked for twice");
    seen[size_t(layer)] = true;
  }
  std::atomic<int> done{0};
  try {
    const auto one = [&](size_t k) {
      const std::vector<uint8_t> bytes = in.read_layer(layers[k]);
      done += 1;
      use(layers[k], bytes);
    };
    if (parallel) {
      parallel_for(0, layers.size(), one);
    } else {
      for (size_t k = 0; k < layers.size(); ++k) one(k);
    }
  } catch (...) {
    count(done.load());
    throw;
  }
  count(done.load());
}

// A packed light field is read from its texture, not its view files, so that the CPU evaluator
// sees the very texels a GPU samples from the compressed layers: only the layers holding a wanted
// view are read, each once, decoded, and the views' tiles cut out of it.
void LightField::load_packed_views(const std::vector<int>& views) {
  const TextureLayout& layout = info_.texture->layout;
  std::map<int, std::vector<int>> by_layer;
  for (int v : views) by_layer[address_of_view(layout, v).layer].push_back(v);
  std::vector<int> layers;
  for (const auto& entry : by_layer) layers.push_back(entry.first);
  read_packed_layers(
      layers,
      [&](int layer, const std::vector<uint8_t>& bytes) {
        const std::vector<uint8_t> texels = decode_layer_data(
            layout.format, layout.layer_width, layout.layer_height, bytes.data(), bytes.size());
        for (int v : by_layer.at(layer)) {
          const TexelRect r = address_of_view(layout, v).view;
          ViewTexels t;
          t.srgb8.resize(size_t(r.width) * r.height * 4);
          for (int y = 0; y < r.height; ++y)
            std::memcpy(&t.srgb8[size_t(y) * r.width * 4],
                        &texels[(size_t(r.y + y) * layout.layer_width + size_t(r.x)) * 4],
                        size_t(r.width) * 4);
          t.has_alpha = true;
          texels_[size_t(v)] = std::move(t);
        }
      },
      /*parallel=*/true);
}

void LightField::load_all_views(Channels channels) {
  std::vector<int> all(texels_.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = int(i);
  load_views(all, channels);
}

int LightField::views_loaded() const {
  return int(std::count_if(texels_.begin(), texels_.end(),
                           [](const ViewTexels& t) { return t.loaded(); }));
}

size_t LightField::bytes_loaded() const {
  size_t bytes = 0;
  for (const auto& t : texels_) bytes += t.srgb8.size() + t.linear.size() * sizeof(float);
  return bytes;
}

Rgba LightField::sample(const Ray& ray) const {
  const auto on_uv = uv_hit_(ray);
  if (!on_uv || !inside_unit(on_uv->a, on_uv->b)) return Rgba(0.0f);
  const auto on_st = st_hit_(ray);
  if (!on_st || !inside_unit(on_st->a, on_st->b)) return Rgba(0.0f);
  const ViewTaps views = view_taps(col_a_, row_b_, info_.cols, on_uv->a, on_uv->b);
  const TexelTaps texels = texel_taps(info_.width, info_.height, on_st->a, on_st->b);
  const Decode8 decode = decode8();
  Rgba sum(0.0f);
  for (int k = 0; k < views.n; ++k) {
    const ViewTexels& v = texels_[size_t(views.view[k])];
    LF_CHECK(v.loaded(), "sample() touched a view that is not loaded");
    sum += views.weight[k] * bilinear(v, texels, decode);
  }
  return sum;
}

Rgba LightField::sample_view(int view, double a, double b) const {
  LF_CHECK(view >= 0 && size_t(view) < texels_.size(), "view index out of range");
  const ViewTexels& v = texels_[size_t(view)];
  LF_CHECK(v.loaded(), "sample_view() of a view that is not loaded");
  if (!inside_unit(a, b)) return Rgba(0.0f);
  return bilinear(v, texel_taps(info_.width, info_.height, a, b), decode8());
}

Rgba LightField::texel(int view, int x, int y) const {
  LF_CHECK(view >= 0 && size_t(view) < texels_.size(), "view index out of range");
  LF_CHECK(x >= 0 && x < info_.width && y >= 0 && y < info_.height, "texel out of range");
  const ViewTexels& v = texels_[size_t(view)];
  LF_CHECK(v.loaded(), "texel() of a view that is not loaded");
  const size_t offset = (size_t(y) * size_t(info_.width) + size_t(x)) * 4;
  if (!v.srgb8.empty()) {
    const Decode8 d = decode8();
    const uint8_t* p = &v.srgb8[offset];
    return Rgba(d.colour[p[0]], d.colour[p[1]], d.colour[p[2]], d.alpha[p[3]]);
  }
  const float* p = &v.linear[offset];
  return Rgba(p[0], p[1], p[2], p[3]);
}

std::vector<int> LightField::views_at_uv(double a, double b) const {
  if (!std::isfinite(a) || !std::isfinite(b) || !inside_unit(a, b)) return {};
  const ViewTaps t = view_taps(col_a_, row_b_, info_.cols, a, b);
  std::vector<int> out(t.view, t.view + t.n);
  std::sort(out.begin(), out.end());
  return out;
}

int LightField::uv_taps(double a, double b, int views[4], float weights[4]) const {
  if (!std::isfinite(a) || !std::isfinite(b) || !inside_unit(a, b)) return 0;
  const ViewTaps t = view_taps(col_a_, row_b_, info_.cols, a, b);
  for (int k = 0; k < t.n; ++k) {
    views[k] = t.view[k];
    weights[k] = t.weight[k];
  }
  return t.n;
}

Image LightField::view_image(int view) const {
  Image image(info_.width, info_.height);
  for (int y = 0; y < info_.height; ++y) {
    for (int x = 0; x < info_.width; ++x) image.at(x, y) = texel(view, x, y);
  }
  return image;
}

std::string view_label(const LightFieldInfo& info, size_t view) {
  return "view " + std::to_string(view) + " (row " + std::to_string(info.views[view].row) +
         ", col " + std::to_string(info.views[view].col) + ")";
}

}  // namespace lf
