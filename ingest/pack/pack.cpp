// `lfedit pack`: tiling of views into array layers, block compression on all cores, the report
// of error against time, the atomic write of texture and manifest, and `lfedit bench pack`.
#include "lf/pack.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>

#include "bench_pack.hpp"
#include "files.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"
#include "lf/synthetic.hpp"
#include "memory_budget.hpp"
#include "parallel.hpp"
#include "plot.hpp"

namespace lf {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifestKey = "lfedit.lightfield";

const std::pair<const char*, PackFormat> kFormats[] = {{"auto", PackFormat::Auto},
                                                       {"bc1", PackFormat::Bc1},
                                                       {"bc3", PackFormat::Bc3},
                                                       {"rgba8", PackFormat::Rgba8}};
const std::pair<const char*, BlockEncoder> kEncoders[] = {
    {"squish-range", BlockEncoder::SquishRange},
    {"squish-cluster", BlockEncoder::SquishCluster},
    {"squish-iterative", BlockEncoder::SquishIterative},
    {"stb", BlockEncoder::Stb},
    {"stb-hq", BlockEncoder::StbHq}};

template <typename Enum, size_t N>
Enum parse_name(const std::pair<const char*, Enum> (&table)[N], const std::string& name,
                const std::string& option, const char* what) {
  std::string known;
  for (const auto& [n, value] : table) {
    if (name == n) return value;
    known += (known.empty() ? "" : ", ") + std::string(n);
  }
  throw Error(option + ": unknown " + what + " '" + name + "' (known: " + known + ")");
}

double psnr(double sum_sq, double count) {
  if (sum_sq == 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 / (sum_sq / count));
}

std::string db(double v) {
  if (std::isinf(v)) return "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The views' texels in the texture's form (sRGB8, premultiplied), a few views at a time. 8-bit
// storage is used as it is; float storage is converted the way LightField stores 8-bit views
// (colour of a texel with alpha 0 dropped). With a `loader` the views are decoded from their
// files on load() and freed on drop(); without one they must all be loaded already.
class ViewSource {
 public:
  ViewSource(const LightField& lf, LightField* loader)
      : lf_(lf),
        loader_(loader),
        ptrs_(size_t(lf.info().view_count()), nullptr),
        converted_(ptrs_.size()) {}

  void load(const std::vector<int>& views) {
    if (loader_) loader_->load_views(views, Channels::Rgba);
    const LightFieldInfo& in = lf_.info();
    parallel_for(0, views.size(), [&](size_t k) {
      const int i = views[k];
      LF_CHECK(lf_.view_loaded(i), "pack: view not loaded");
      const ViewTexels& t = lf_.view_texels(i);
      if (in.color_space == ColorSpace::Srgb) {
        LF_CHECK(t.srgb8.size() == size_t(in.width) * in.height * 4 && t.has_alpha,
                 "pack: 8-bit view without its alpha");
        ptrs_[size_t(i)] = t.srgb8.data();
        return;
      }
      std::vector<uint8_t>& dst = converted_[size_t(i)];
      if (dst.empty()) {
        const std::vector<float>& src = t.linear;
        dst.resize(src.size());
        for (size_t j = 0; j < src.size(); j += 4) {
          const uint8_t a = uint8_t(std::lround(std::clamp(src[j + 3], 0.0f, 1.0f) * 255.0f));
          dst[j + 3] = a;
          for (int c = 0; c < 3; ++c) dst[j + c] = a == 0 ? 0 : linear_to_srgb8(src[j + c]);
        }
      }
      ptrs_[size_t(i)] = dst.data();
    });
  }
  void drop(const std::vector<int>& views) {
    for (int i : views) {
      ptrs_[size_t(i)] = nullptr;
      converted_[size_t(i)] = {};
    }
    if (loader_) loader_->unload_views(views);
  }
  // Every view's texels by index; null where not loaded.
  const std::vector<const uint8_t*>& views() const { return ptrs_; }
  bool streams() const { return loader_ != nullptr; }

 private:
  const LightField& lf_;
  LightField* loader_;
  std::vector<const uint8_t*> ptrs_;
  std::vector<std::vector<uint8_t>> converted_;
};

bool all_opaque(const std::vector<const uint8_t*>& views, const std::vector<int>& which,
                size_t texels) {
  for (int i : which) {
    const uint8_t* v = views[size_t(i)];
    for (size_t k = 0; k < texels; ++k) {
      if (v[k * 4 + 3] != 255) return false;
    }
  }
  return true;
}

// Views in batches of about `per_batch`, in order.
std::vector<std::vector<int>> view_batches(int count, int per_batch) {
  std::vector<std::vector<int>> out;
  for (int v = 0; v < count; v += per_batch) {
    out.emplace_back();
    for (int i = v; i < std::min(count, v + per_batch); ++i) out.back().push_back(i);
  }
  return out;
}

// The 4x4 block of view texels at block (bx, by), repeating the edge texels past the view's
// edge as the layout's padding does.
void view_block(const uint8_t* view, int w, int h, int bx, int by, uint8_t out[64]) {
  for (int y = 0; y < 4; ++y) {
    const int vy = std::min(by * 4 + y, h - 1);
    for (int x = 0; x < 4; ++x) {
      const int vx = std::min(bx * 4 + x, w - 1);
      std::copy_n(view + (size_t(vy) * w + vx) * 4, 4, out + (y * 4 + x) * 4);
    }
  }
}

// The encoder for an unset PackOptions::encoder: the fastest candidate whose PSNR (RGBA, capped
// at 60 dB, where the difference no longer shows) on a fixed sample of blocks is within 1 dB of
// the best candidate's. Candidates fastest first by the README's bench figures; stb (normal) is
// left out (stb-hq is as fast and never worse there), and so is squish-iterative (slower than
// cluster fit and no better). The sample: whole rows of blocks, evenly spaced, from up to four
// views evenly spaced, about 1 in 4000 of the light field's blocks (1024 to 8192).
BlockEncoder choose_encoder(ViewSource& source, const LightFieldInfo& in, TextureFormat format,
                            std::string* why) {
  const BlockEncoder candidates[] = {BlockEncoder::StbHq, BlockEncoder::SquishRange,
                                     BlockEncoder::SquishCluster};
  const int n = in.view_count(), w = in.width, h = in.height;
  const int sample_views = std::min(n, 4);
  std::vector<int> views;
  for (int k = 0; k < sample_views; ++k) {
    const int v = sample_views == 1 ? 0 : int((long long)k * (n - 1) / (sample_views - 1));
    if (views.empty() || views.back() != v) views.push_back(v);
  }
  const int block_cols = (w + 3) / 4, block_rows = (h + 3) / 4;
  const long long total = (long long)n * block_cols * block_rows;
  const long long target = std::clamp(total / 4000, 1024LL, 8192LL);
  const int rows_per_view = int(std::clamp<long long>(
      (target + (long long)views.size() * block_cols - 1) / ((long long)views.size() * block_cols),
      1, block_rows));
  std::vector<std::pair<int, int>> rows;  // (view, block row)
  for (int v : views) {
    for (int k = 0; k < rows_per_view; ++k)
      rows.emplace_back(v, int((2LL * k + 1) * block_rows / (2LL * rows_per_view)));
  }
  const long long blocks = (long long)rows.size() * block_cols;

  source.load(views);
  const std::vector<const uint8_t*>& texels = source.views();
  const bool bc3 = format == TextureFormat::Bc3Srgb;
  double psnr_of[3] = {}, seconds_of[3] = {};
  for (size_t c = 0; c < 3; ++c) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<double> sse(rows.size(), 0.0);
    parallel_for(0, rows.size(), [&](size_t r) {
      uint8_t src[64], block[16], dec[64];
      for (int bx = 0; bx < block_cols; ++bx) {
        view_block(texels[size_t(rows[r].first)], w, h, bx, rows[r].second, src);
        encode_block(candidates[c], format, src, block);
        if (bc3) {
          decode_bc3_block(block, dec);
        } else {
          decode_bc1_block(block, dec);
        }
        for (int k = 0; k < 64; ++k) {
          const double d = double(src[k]) - double(dec[k]);
          sse[r] += d * d;
        }
      }
    });
    seconds_of[c] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    double sum = 0.0;
    for (double e : sse) sum += e;
    psnr_of[c] = std::min(psnr(sum, double(blocks) * 64.0), 60.0);
  }
  if (source.streams()) source.drop(views);

  size_t best = 0;
  for (size_t c = 1; c < 3; ++c)
    if (psnr_of[c] > psnr_of[best]) best = c;
  size_t chosen = 0;
  while (psnr_of[chosen] < psnr_of[best] - 1.0) ++chosen;
  char text[256];
  if (chosen == best || psnr_of[chosen] >= psnr_of[best]) {
    std::snprintf(text, sizeof text,
                  "auto: the best of stb-hq, squish-range, squish-cluster on a "
                  "sample of %lld blocks",
                  blocks);
  } else {
    std::snprintf(text, sizeof text,
                  "auto: within %.1f dB of %s on a sample of %lld blocks, %.0fx "
                  "faster",
                  psnr_of[best] - psnr_of[chosen], encoder_name(candidates[best]), blocks,
                  seconds_of[best] / std::max(seconds_of[chosen], 1e-9));
  }
  *why = text;
  return candidates[chosen];
}

// Squared errors of one decoded layer against the views it holds (their texels only, not the
// gutters): {rgb, alpha}.
std::pair<double, double> layer_error(const TextureLayout& L,
                                      const std::vector<const uint8_t*>& views,
                                      const std::vector<int>& layer_views,
                                      const std::vector<uint8_t>& decoded) {
  double rgb = 0.0, alpha = 0.0;
  for (int v : layer_views) {
    const TexelRect r = address_of_view(L, v).view;
    for (int y = 0; y < r.height; ++y) {
      const uint8_t* src = views[size_t(v)] + size_t(y) * r.width * 4;
      const uint8_t* dec = &decoded[(size_t(r.y + y) * L.layer_width + r.x) * 4];
      for (int k = 0; k < r.width * 4; ++k) {
        const double d = double(src[k]) - double(dec[k]);
        ((k & 3) == 3 ? alpha : rgb) += d * d;
      }
    }
  }
  return {rgb, alpha};
}

}  // namespace

const char* pack_format_name(PackFormat f) {
  for (const auto& [name, value] : kFormats) {
    if (value == f) return name;
  }
  return "auto";
}

const char* encoder_name(BlockEncoder e) {
  for (const auto& [name, value] : kEncoders) {
    if (value == e) return name;
  }
  return "squish-cluster";
}

PackFormat parse_pack_format(const std::string& name, const std::string& option) {
  return parse_name(kFormats, name, option, "format");
}

BlockEncoder parse_encoder(const std::string& name, const std::string& option) {
  return parse_name(kEncoders, name, option, "encoder");
}

std::vector<BlockEncoder> all_encoders() {
  std::vector<BlockEncoder> out;
  for (const auto& entry : kEncoders) out.push_back(entry.second);
  return out;
}

void PackOptions::check() const {
  bool format_known = false, encoder_known = false;
  for (const auto& entry : kFormats) format_known |= entry.second == format;
  encoder_known = !encoder;
  for (const auto& entry : kEncoders) encoder_known |= encoder && entry.second == *encoder;
  if (!format_known) throw Error("--format: not a known texture format");
  if (!encoder_known) throw Error("--encoder: not a known encoder");
  if (max_layers < 1) {
    throw Error("--max-layers: expected at least 1, got " + std::to_string(max_layers));
  }
  if (gutter < 0 || gutter % 4 != 0) {
    throw Error("gutter: expected a multiple of 4 (so no BC block spans two views), got " +
                std::to_string(gutter));
  }
  if (max_layer_size < 4) {
    throw Error("max_layer_size: expected at least 4, got " + std::to_string(max_layer_size));
  }
}

TextureLayout plan_pack_layout(int w, int h, int view_count, const PackOptions& options,
                               TextureFormat format) {
  options.check();
  LF_CHECK(w > 0 && h > 0 && view_count > 0, "plan_pack_layout: empty light field");
  LF_CHECK(packable(format), "plan_pack_layout: a format pack does not write");
  std::vector<int> views(static_cast<size_t>(view_count));
  for (int v = 0; v < view_count; ++v) views[size_t(v)] = v;
  TexturePlanOptions plan;
  plan.format = format;
  plan.max_layers = options.max_layers;
  plan.max_layer_size = options.max_layer_size;
  plan.gutter = options.gutter;
  plan.tiled_view_align = 4;  // RGBA8 tiles as BC ones, so the layout does not hang on the format
  plan.error_prefix = "--max-layers";
  plan.limits_by = "pack";
  return plan_texture_layout(w, h, view_count, views, plan);
}

void layer_row(const TextureLayout& L, const std::vector<const uint8_t*>& views,
               const std::vector<int>& layer_views, int y, uint8_t* out) {
  std::fill(out, out + size_t(L.layer_width) * 4, uint8_t(0));  // tiles without a view
  for (int v : layer_views) {
    const TextureAddress a = address_of_view(L, v);
    if (y < a.tile.y || y >= a.tile.y + a.tile.height) continue;
    // Gutter and padding repeat the view's nearest edge texel (clamp to edge).
    const int vy = std::clamp(y - a.view.y, 0, a.view.height - 1);
    const uint8_t* row = views[size_t(v)] + size_t(vy) * a.view.width * 4;
    const uint8_t* last = row + size_t(a.view.width - 1) * 4;
    uint8_t* tile = out + size_t(a.tile.x) * 4;
    const int left = a.view.x - a.tile.x, right = left + a.view.width;
    for (int x = 0; x < left; ++x) std::copy(row, row + 4, tile + size_t(x) * 4);
    std::copy(row, row + size_t(a.view.width) * 4, tile + size_t(left) * 4);
    for (int x = right; x < a.tile.width; ++x) std::copy(last, last + 4, tile + size_t(x) * 4);
  }
}

std::string PackReport::summary() const {
  std::ostringstream s;
  const TextureLayout& L = texture.layout;
  s << format_name(L.format) << " " << texture.encoder;
  if (!encoder_choice.empty()) s << " (" << encoder_choice << ")";
  s << ": " << L.layers << " layers (" << L.tiles_x << "x" << L.tiles_y << " tiles of "
    << L.tile_width << "x" << L.tile_height << ", gutter " << L.gutter << ")";
  if (converted_from_linear) s << ", converted from linear";
  s << ", RGB PSNR " << db(rgb_psnr) << " dB, alpha PSNR " << db(alpha_psnr) << " dB, "
    << fixed(mpix_per_s(), 2) << " Mpix/s (" << fixed(mpix_per_s_per_core(), 2) << " per core, "
    << threads << " threads), " << fixed(seconds, 2) << " s";
  return s.str();
}

namespace {

// Where pack_views sends the texture: begin() once its fields and the report's layout and
// encoder are settled (before any layer is encoded; `fields.data` is empty), then layers() with
// each batch of encoded layers in order, first to last.
struct LayerSink {
  std::function<void(const Ktx2Texture& fields, const PackReport& report)> begin;
  std::function<void(int first, int count, const uint8_t* bytes)> layers;
};

// The memory a pack holds at once, per view in flight and at least, worked out before any view
// is decoded: each view's texels (and their 8-bit copy for a float light field), and for each
// layer its encoded bytes and, while its error is measured, its RGBA8 decoding.
struct PackMemory {
  uint64_t per_view = 0;  // a view's share of a batch
  uint64_t minimum = 0;   // the smallest batch: one layer and its views
};

PackMemory pack_memory(const LightFieldInfo& in, const TextureLayout& L) {
  const uint64_t texels = uint64_t(in.width) * uint64_t(in.height);
  const uint64_t view = in.color_space == ColorSpace::Srgb ? texels * 4 : texels * (16 + 4);
  const uint64_t layer = uint64_t(L.layer_bytes()) + uint64_t(L.layer_width) * L.layer_height * 4;
  const uint64_t per_layer = uint64_t(std::max(1, L.slots_per_layer()));
  return {view + (layer + per_layer - 1) / per_layer, view * per_layer + layer};
}

// Both entry points: `loader` set streams the views from their files (pack_lightfield), null
// reads the views already loaded (pack_texture). `whole_texture` is what the caller keeps in
// memory besides (the in-memory texture of pack_texture), for the memory check.
void pack_views(const LightField& lf, LightField* loader, const PackOptions& options,
                PackReport* report, const LayerSink& sink, bool whole_texture) {
  options.check();
  const LightFieldInfo& in = lf.info();
  const int w = in.width, h = in.height, n = in.view_count();
  const auto start = std::chrono::steady_clock::now();
  ViewSource source(lf, loader);
  const std::vector<const uint8_t*>& views = source.views();
  // The memory, before anything is decoded, in the format asked for (RGBA8, the largest, for
  // auto: it is chosen from the texels). Too little for one layer and its views is an error
  // with the numbers.
  const TextureFormat estimate_format = options.format == PackFormat::Bc1 ? TextureFormat::Bc1Srgb
                                        : options.format == PackFormat::Bc3
                                            ? TextureFormat::Bc3Srgb
                                            : TextureFormat::Rgba8Srgb;
  const TextureLayout estimate = plan_pack_layout(w, h, n, options, estimate_format);
  const PackMemory memory = pack_memory(in, estimate);
  {
    const uint64_t texture = whole_texture ? uint64_t(estimate.bytes()) : 0;
    const std::string views_text = std::to_string(estimate.slots_per_layer()) + " decoded view" +
                                   (estimate.slots_per_layer() == 1 ? "" : "s") + " of " +
                                   std::to_string(w) + "x" + std::to_string(h) + " and a " +
                                   format_name(estimate_format) + " layer of " +
                                   std::to_string(estimate.layer_width) + "x" +
                                   std::to_string(estimate.layer_height) + " at a time";
    check_memory(
        "pack", memory.minimum + texture,
        whole_texture ? views_text + ", and the whole texture, " + gib_text(texture) : views_text,
        "free some memory, or raise LFEDIT_MEMORY_LIMIT where it is set");
  }
  // Views decoded at once: enough to keep every core busy, few enough to hold little memory,
  // and no more than a quarter of the available memory allows.
  const int per_batch = items_in_flight(memory.per_view, std::max(4, 2 * worker_count()));

  TextureFormat format = TextureFormat::Rgba8Srgb;
  switch (options.format) {
    case PackFormat::Auto:
      format = TextureFormat::Bc1Srgb;
      // An opaque light field's files are read with alpha 1; otherwise every alpha is looked
      // at (streaming, the first that is not 1 ends the look).
      if (!(loader && in.alpha == AlphaMode::Opaque)) {
        for (const std::vector<int>& batch : view_batches(n, per_batch)) {
          source.load(batch);
          const bool opaque = all_opaque(views, batch, size_t(w) * h);
          if (source.streams()) source.drop(batch);
          if (!opaque) {
            format = TextureFormat::Bc3Srgb;
            break;
          }
        }
      }
      break;
    case PackFormat::Bc1:
      format = TextureFormat::Bc1Srgb;
      break;
    case PackFormat::Bc3:
      format = TextureFormat::Bc3Srgb;
      break;
    case PackFormat::Rgba8:
      format = TextureFormat::Rgba8Srgb;
      break;
  }
  const bool bc = block_compressed(format);

  BlockEncoder encoder = options.encoder.value_or(BlockEncoder::StbHq);
  std::string choice;
  double choice_seconds = 0.0;
  if (bc && !options.encoder) {
    const auto t0 = std::chrono::steady_clock::now();
    encoder = choose_encoder(source, in, format, &choice);
    choice_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    choice += ", " + fixed(choice_seconds, 2) + " s";
  }

  const TextureLayout L = plan_pack_layout(w, h, n, options, format);
  std::vector<std::vector<int>> layer_views(size_t(L.layers));
  for (int v = 0; v < n; ++v) layer_views[size_t(address_of_view(L, v).layer)].push_back(v);

  Ktx2Texture tex;  // the fields only: the layers go to the sink batch by batch
  tex.format = format;
  tex.width = L.layer_width;
  tex.height = L.layer_height;
  tex.layers = L.layers;
  tex.alpha_premultiplied = true;
  const size_t layer_bytes = tex.layer_bytes();
  PackReport local;
  PackReport& out = report ? *report : local;
  out.texture.layout = L;
  out.texture.encoder = bc ? encoder_name(encoder) : "none";
  out.encoder = encoder;
  out.encoder_choice = choice;
  out.choice_seconds = choice_seconds;
  out.converted_from_linear = in.color_space == ColorSpace::Linear;
  sink.begin(tex, out);

  // Layers in batches of about per_batch views; within a batch one task per layer row of blocks
  // (per texel row for RGBA8): enough tasks to keep every core busy even with few large layers.
  // BC layers are whole blocks (plan_pack_layout pads).
  LF_CHECK(!bc || (L.layer_width % 4 == 0 && L.layer_height % 4 == 0),
           "pack: BC layer not aligned");
  std::vector<std::pair<int, int>> layer_batches;  // [first, last) layers
  for (int layer = 0; layer < L.layers;) {
    int end = layer, count = 0;
    while (end < L.layers &&
           (count == 0 || count + int(layer_views[size_t(end)].size()) <= per_batch))
      count += int(layer_views[size_t(end++)].size());
    layer_batches.emplace_back(layer, end);
    layer = end;
  }
  const int block_cols = (L.layer_width + 3) / 4;
  const int block_rows = (L.layer_height + 3) / 4;
  const int rows_per_layer = bc ? block_rows : L.layer_height;
  const int bytes = block_bytes(format);
  ProgressStyle style;
  style.quiet = options.quiet;
  style.when_not_a_terminal = true;
  style.plain_every_s = options.progress_every_s;
  style.rate_unit = "Mpix/s";
  style.unit_per_item = double(w) * h / 1e6;
  Progress progress("pack: views", size_t(n), style);
  std::vector<std::pair<double, double>> errors(size_t(L.layers));
  std::vector<uint8_t> encoded;  // the batch's layers
  for (const auto& first_last : layer_batches) {
    // Plain names, not a structured binding: the lambdas below use them, which clang before 16
    // cannot capture.
    const int first = first_last.first, last = first_last.second;
    std::vector<int> batch;
    for (int layer = first; layer < last; ++layer)
      for (int v : layer_views[size_t(layer)]) batch.push_back(v);
    source.load(batch);
    encoded.assign(layer_bytes * size_t(last - first), 0);
    const size_t tasks = size_t(last - first) * size_t(rows_per_layer);
    parallel_for(0, tasks, [&](size_t task) {
      const int layer = first + int(task / size_t(rows_per_layer));
      const int r = int(task % size_t(rows_per_layer));
      uint8_t* layer_out = encoded.data() + size_t(layer - first) * layer_bytes;
      if (!bc) {
        layer_row(L, views, layer_views[size_t(layer)], r,
                  layer_out + size_t(r) * L.layer_width * 4);
        return;
      }
      // The four texel rows of this row of blocks.
      const size_t pitch = size_t(L.layer_width) * 4;
      std::vector<uint8_t> rows(pitch * 4);
      for (int k = 0; k < 4; ++k)
        layer_row(L, views, layer_views[size_t(layer)], r * 4 + k, &rows[size_t(k) * pitch]);
      uint8_t block[64];
      for (int bx = 0; bx < block_cols; ++bx) {
        for (int k = 0; k < 4; ++k) {
          std::copy_n(&rows[size_t(k) * pitch + size_t(bx) * 16], 16, block + k * 16);
        }
        encode_block(encoder, format, block,
                     layer_out + (size_t(r) * block_cols + bx) * size_t(bytes));
      }
    });
    if (report) {
      // Error of what the GPU will read: each layer decoded, against the source texels, while
      // they are still here.
      parallel_for(size_t(first), size_t(last), [&](size_t layer) {
        errors[layer] = layer_error(
            L, views, layer_views[layer],
            decode_layer_data(format, L.layer_width, L.layer_height,
                              encoded.data() + (layer - size_t(first)) * layer_bytes, layer_bytes));
      });
    }
    source.drop(batch);
    sink.layers(first, last - first, encoded.data());
    progress.advance(batch.size());
  }
  progress.finish();
  const double encode_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (report) {
    double rgb = 0.0, alpha = 0.0;
    for (const auto& [e_rgb, e_alpha] : errors) {
      rgb += e_rgb;
      alpha += e_alpha;
    }
    const double texels = double(n) * w * h;
    report->rgb_psnr = psnr(rgb, texels * 3);
    report->alpha_psnr = psnr(alpha, texels);
    report->texels = (long long)n * w * h;
    report->encode_seconds = std::max(encode_seconds, 1e-9);
    report->threads = worker_count();
  }
}

}  // namespace

Ktx2Texture pack_texture(const LightField& lf, const PackOptions& options, PackReport* report) {
  Ktx2Texture tex;
  LayerSink sink;
  sink.begin = [&](const Ktx2Texture& fields, const PackReport&) {
    tex = fields;
    tex.data.assign(tex.layer_bytes() * size_t(tex.layers), 0);
  };
  sink.layers = [&](int first, int count, const uint8_t* bytes) {
    std::copy_n(bytes, tex.layer_bytes() * size_t(count),
                tex.data.begin() + ptrdiff_t(tex.layer_bytes() * size_t(first)));
  };
  pack_views(lf, nullptr, options, report, sink, /*whole_texture=*/true);
  return tex;
}

// A pack changes two files of a light field, texture.ktx2 and lightfield.json, and must leave
// a light field that opens and renders whenever it is killed (SIGKILL, a power cut). Nothing is
// ever written inside the folder: each file is written to a temporary beside it
// (".NAME.lf.texture.ktx2.tmp-PID-N", ".NAME.lf.lightfield.json.tmp-PID-N", temp_beside),
// fsynced and renamed into the folder, each rename atomic. The texture goes first and is the
// commit point; the states a kill can leave are:
//   1. before the texture's rename: the old texture and the old manifest, as they were (the
//      temporaries beside the folder are never read, and the next writer removes them);
//   2. between the two renames: the new texture beside the old manifest. The texture carries
//      the manifest it was packed with (KTX2 key "lfedit.lightfield"); LightField::open sees
//      that it describes the same light field (views, geometry, provenance: a pack changes
//      nothing but "texture") with another "texture" object, or lightfield.json names no
//      texture, and takes the texture's own description: the light field is the new one;
//   3. after the manifest's rename: the new texture and the new manifest.
// The views, which both textures are made from, are never touched. The old manifest is thus
// valid with either texture, and at no moment does the folder hold a file that is not its own.
PackReport pack_lightfield(const fs::path& dir, const PackOptions& options) {
  options.check();
  const auto start = std::chrono::steady_clock::now();
  const fs::path folder = detail::without_trailing_slash(dir);
  // The view files, not an earlier pack's texture: a repack starts from the source again.
  std::shared_ptr<LightField> lf = LightField::open_view_files(folder);
  // What killed packs left: temporaries beside the folder, and inside it from an older lfedit.
  detail::remove_stale_temporaries(folder);
  detail::remove_stale_temporaries_in(folder);

  PackReport report;
  std::string manifest;
  // The texture is written as it is encoded, layer batch by layer batch, to a temporary file
  // renamed into place once whole (Ktx2Writer): memory holds a few layers, never the texture.
  std::unique_ptr<Ktx2Writer> writer;
  LayerSink sink;
  sink.begin = [&](const Ktx2Texture& fields, const PackReport& settled) {
    LightFieldInfo info = lf->info();
    info.texture = settled.texture;
    manifest = manifest_to_json(info);
    // The texture carries the manifest it was made with, so a reader can tell a texture that
    // does not belong to the manifest beside it (state 2 above).
    Ktx2Texture header = fields;
    header.key_values.emplace_back(kManifestKey, manifest);
    writer = std::make_unique<Ktx2Writer>(folder / settled.texture.file, header,
                                          detail::temp_beside(folder, settled.texture.file));
  };
  sink.layers = [&](int, int count, const uint8_t* bytes) { writer->write_layers(bytes, count); };
  pack_views(*lf, lf.get(), options, &report, sink, /*whole_texture=*/false);

  // Texture first (the commit point), then the manifest that names it.
  writer->finish();
  detail::write_file_atomic_via(folder / "lightfield.json", manifest,
                                detail::temp_beside(folder, "lightfield.json"));
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

namespace {

struct BenchRow {
  std::string light_field;
  PackReport report;
};

// Plots RGB PSNR against Mpix/s per encoder and light field. Returns what happened, one line.
std::string plot_rows(const std::vector<BenchRow>& rows, const fs::path& png) {
  std::ostringstream data;
  for (const BenchRow& r : rows) {
    data << r.report.mpix_per_s() << " " << r.report.rgb_psnr << " \"" << r.light_field << " "
         << r.report.texture.encoder << "\"\n";
  }
  return detail::gnuplot_png(png, data.str(),
                             "set title 'lfedit pack: RGB PSNR against encoding speed'\n"
                             "set xlabel 'Mpix/s (all cores)'\nset ylabel 'RGB PSNR (dB)'\n"
                             "set logscale x\nset key off\nset grid\n"
                             "plot datafile using 1:2 with points pt 7 ps 1.5, "
                             "'' using 1:2:3 with labels offset 0,1 font ',8'\n");
}

}  // namespace

std::string make_bench_capture(const fs::path& out, int rows, int cols, int width, int height,
                               bool quiet) {
  if (width < 1 || height < 1) throw Error("--view-size: expected a positive WxH");
  CaptureOptions capture;
  capture.rows = rows;
  capture.cols = cols;
  capture.width = width;
  capture.height = height;
  capture.source = "synthetic:backdrop";
  write_synthetic_capture(out, synth_backdrop(), capture, /*opaque=*/true, quiet);
  return "wrote " + out.string() + ": " + std::to_string(rows) + "x" + std::to_string(cols) +
         " views of " + std::to_string(width) + "x" + std::to_string(height) +
         " (synthetic backdrop)\n";
}

std::string bench_pack(const BenchPackOptions& options) {
  if (options.synthetic_size < 4) {
    throw Error("--size: expected at least 4, got " + std::to_string(options.synthetic_size));
  }
  std::vector<std::pair<std::string, std::shared_ptr<LightField>>> fields;
  CaptureOptions capture;
  capture.rows = capture.cols = 9;
  capture.width = capture.height = options.synthetic_size;
  capture.source = "synthetic:spheres";
  Capture spheres = render_capture(synth_spheres(), capture);
  fields.emplace_back("spheres 9x9x" + std::to_string(options.synthetic_size),
                      LightField::from_views(spheres.info, std::move(spheres.views)));

  fs::path scratch;
  if (!options.hci_dir.empty()) {
    scratch = fs::temp_directory_path() / (".lfedit-bench-pack-" + std::to_string(::getpid()));
    IngestOptions ingest;
    ingest.quiet = options.quiet;
    ingest_hci(options.hci_dir, scratch / "hci.lf", ingest);
    std::shared_ptr<LightField> hci = LightField::open(scratch / "hci.lf");
    hci->load_all_views(Channels::Rgba);
    fields.emplace_back(detail::without_trailing_slash(options.hci_dir).filename().string(), hci);
  }

  std::vector<BenchRow> rows;
  try {
    for (const auto& [name, lf] : fields) {
      for (BlockEncoder e : all_encoders()) {
        PackOptions pack;
        pack.encoder = e;
        pack.quiet = options.quiet;
        BenchRow row{name, {}};
        const auto start = std::chrono::steady_clock::now();
        pack_texture(*lf, pack, &row.report);
        row.report.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        rows.push_back(std::move(row));
      }
    }
  } catch (...) {
    std::error_code ec;
    if (!scratch.empty()) fs::remove_all(scratch, ec);
    throw;
  }
  std::error_code ec;
  if (!scratch.empty()) fs::remove_all(scratch, ec);

  std::ostringstream table, csv;
  char line[256];
  std::snprintf(line, sizeof line, "%-18s %-6s %-17s %9s %9s %9s %9s %8s\n", "light field",
                "format", "encoder", "RGB dB", "alpha dB", "Mpix/s", "per core", "seconds");
  table << line;
  csv << "light_field,format,encoder,rgb_psnr_db,alpha_psnr_db,mpix_per_s,mpix_per_s_per_core,"
         "threads,seconds\n";
  for (const BenchRow& r : rows) {
    const PackReport& p = r.report;
    std::snprintf(line, sizeof line, "%-18s %-6s %-17s %9s %9s %9.2f %9.2f %8.2f\n",
                  r.light_field.c_str(), format_name(p.texture.layout.format),
                  p.texture.encoder.c_str(), db(p.rgb_psnr).c_str(), db(p.alpha_psnr).c_str(),
                  p.mpix_per_s(), p.mpix_per_s_per_core(), p.seconds);
    table << line;
    csv << r.light_field << "," << format_name(p.texture.layout.format) << "," << p.texture.encoder
        << "," << db(p.rgb_psnr) << "," << db(p.alpha_psnr) << "," << fixed(p.mpix_per_s(), 3)
        << "," << fixed(p.mpix_per_s_per_core(), 3) << "," << p.threads << ","
        << fixed(p.seconds, 3) << "\n";
  }
  table << "threads: " << worker_count() << "\n";
  if (!options.csv.empty()) {
    write_file_atomic(options.csv, csv.str());
    table << "csv: " << options.csv.string() << "\n";
  }
  fs::path png = options.plot;
  if (png.empty() && !options.csv.empty()) png = fs::path(options.csv).replace_extension(".png");
  if (!png.empty()) table << plot_rows(rows, png) << "\n";
  return table.str();
}

}  // namespace lf
