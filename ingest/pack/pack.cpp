// `lfedit pack`: tiling of views into array layers, block compression on all cores, the report
// of error against time, the atomic write of texture and manifest, and `lfedit bench pack`.
#include "lf/pack.hpp"

#include "bench_pack.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "files.hpp"
#include "lf/error.hpp"
#include "lf/readers.hpp"
#include "parallel.hpp"
#include "lf/synthetic.hpp"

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

int round_up4(int v) { return (v + 3) / 4 * 4; }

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

// The views' texels in the texture's form (sRGB8, premultiplied). 8-bit storage is used as it
// is; float storage is converted the way LightField stores 8-bit views (colour of a texel with
// alpha 0 dropped), into `converted`.
std::vector<const uint8_t*> srgb8_views(const LightField& lf,
                                        std::vector<std::vector<uint8_t>>* converted) {
  const LightFieldInfo& in = lf.info();
  const size_t n = size_t(in.view_count());
  std::vector<const uint8_t*> out(n, nullptr);
  if (in.color_space == ColorSpace::Srgb) {
    for (size_t i = 0; i < n; ++i) {
      LF_CHECK(lf.view_loaded(int(i)), "pack: view not loaded");
      const ViewTexels& t = lf.view_texels(int(i));
      LF_CHECK(t.srgb8.size() == size_t(in.width) * in.height * 4 && t.has_alpha,
               "pack: 8-bit view without its alpha");
      out[i] = t.srgb8.data();
    }
    return out;
  }
  converted->assign(n, {});
  parallel_for(0, n, [&](size_t i) {
    LF_CHECK(lf.view_loaded(int(i)), "pack: view not loaded");
    const std::vector<float>& src = lf.view_texels(int(i)).linear;
    std::vector<uint8_t>& dst = (*converted)[i];
    dst.resize(src.size());
    for (size_t k = 0; k < src.size(); k += 4) {
      const uint8_t a = uint8_t(std::lround(std::clamp(src[k + 3], 0.0f, 1.0f) * 255.0f));
      dst[k + 3] = a;
      for (int c = 0; c < 3; ++c) dst[k + c] = a == 0 ? 0 : linear_to_srgb8(src[k + c]);
    }
  });
  for (size_t i = 0; i < n; ++i) out[i] = (*converted)[i].data();
  return out;
}

bool all_opaque(const std::vector<const uint8_t*>& views, size_t texels) {
  for (const uint8_t* v : views) {
    for (size_t k = 0; k < texels; ++k) {
      if (v[k * 4 + 3] != 255) return false;
    }
  }
  return true;
}

// Squared errors of one decoded layer against the views it holds (their texels only, not the
// gutters): {rgb, alpha}.
std::pair<double, double> layer_error(const TextureLayoutInfo& L, int w, int h,
                                      const std::vector<const uint8_t*>& views, int layer,
                                      const std::vector<uint8_t>& decoded) {
  double rgb = 0.0, alpha = 0.0;
  const int per_layer = L.tiles_x * L.tiles_y;
  for (int s = layer * per_layer; s < std::min<int>((layer + 1) * per_layer, int(views.size()));
       ++s) {
    const int x0 = (s % L.tiles_x) * L.tile_width + L.gutter;
    const int y0 = ((s / L.tiles_x) % L.tiles_y) * L.tile_height + L.gutter;
    for (int y = 0; y < h; ++y) {
      const uint8_t* src = views[size_t(s)] + size_t(y) * w * 4;
      const uint8_t* dec = &decoded[(size_t(y0 + y) * L.layer_width + x0) * 4];
      for (int k = 0; k < w * 4; ++k) {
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
  for (const auto& entry : kEncoders) encoder_known |= entry.second == encoder;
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

TextureLayoutInfo plan_pack_layout(int w, int h, int view_count, const PackOptions& options,
                                   bool block_aligned) {
  options.check();
  LF_CHECK(w > 0 && h > 0 && view_count > 0, "plan_pack_layout: empty light field");
  TextureLayoutInfo L;
  if (view_count <= options.max_layers) {
    L.tile_width = L.layer_width = block_aligned ? round_up4(w) : w;
    L.tile_height = L.layer_height = block_aligned ? round_up4(h) : h;
    L.layers = view_count;
    return L;
  }
  L.gutter = options.gutter;
  L.tile_width = round_up4(w) + 2 * L.gutter;
  L.tile_height = round_up4(h) + 2 * L.gutter;
  const int need = (view_count + options.max_layers - 1) / options.max_layers;  // tiles/layer
  const int most_x = options.max_layer_size / L.tile_width;
  const int most_y = options.max_layer_size / L.tile_height;
  long long best_side = -1, best_tiles = 0;
  for (int tx = 1; tx <= std::min(most_x, need); ++tx) {
    const int ty = (need + tx - 1) / tx;
    if (ty > most_y) continue;
    const long long side =
        std::max<long long>((long long)tx * L.tile_width, (long long)ty * L.tile_height);
    const long long tiles = (long long)tx * ty;
    if (best_side < 0 || side < best_side || (side == best_side && tiles < best_tiles)) {
      best_side = side;
      best_tiles = tiles;
      L.tiles_x = tx;
      L.tiles_y = ty;
    }
  }
  if (best_side < 0) {
    throw Error("--max-layers: " + std::to_string(view_count) + " views of " + std::to_string(w) +
                "x" + std::to_string(h) + " in at most " + std::to_string(options.max_layers) +
                " layers need " + std::to_string(need) + " tiles of " +
                std::to_string(L.tile_width) + "x" + std::to_string(L.tile_height) +
                " per layer, more than a layer of " + std::to_string(options.max_layer_size) + "x" +
                std::to_string(options.max_layer_size) + " holds");
  }
  L.layer_width = L.tiles_x * L.tile_width;
  L.layer_height = L.tiles_y * L.tile_height;
  const int per_layer = L.tiles_x * L.tiles_y;
  L.layers = (view_count + per_layer - 1) / per_layer;
  return L;
}

void layer_row(const TextureLayoutInfo& L, int w, int h, const std::vector<const uint8_t*>& views,
               int layer, int y, uint8_t* out) {
  const int ty = y / L.tile_height;
  // Gutter and padding rows repeat the view's nearest edge row (clamp to edge).
  const int vy = std::clamp(y % L.tile_height - L.gutter, 0, h - 1);
  for (int tx = 0; tx < L.tiles_x; ++tx) {
    uint8_t* tile = out + size_t(tx) * L.tile_width * 4;
    const size_t slot = size_t(layer) * L.tiles_x * L.tiles_y + size_t(ty) * L.tiles_x + tx;
    if (slot >= views.size()) {
      std::fill(tile, tile + size_t(L.tile_width) * 4, uint8_t(0));
      continue;
    }
    const uint8_t* row = views[slot] + size_t(vy) * w * 4;
    const uint8_t* first = row;
    const uint8_t* last = row + size_t(w - 1) * 4;
    for (int x = 0; x < L.gutter; ++x) std::copy(first, first + 4, tile + x * 4);
    std::copy(row, row + size_t(w) * 4, tile + size_t(L.gutter) * 4);
    for (int x = L.gutter + w; x < L.tile_width; ++x) std::copy(last, last + 4, tile + x * 4);
  }
}

std::string PackReport::summary() const {
  std::ostringstream s;
  s << layout.format << " " << layout.encoder << ": " << layout.layers << " layers ("
    << layout.tiles_x << "x" << layout.tiles_y << " tiles of " << layout.tile_width << "x"
    << layout.tile_height << ", gutter " << layout.gutter << ")";
  if (converted_from_linear) s << ", converted from linear";
  s << ", RGB PSNR " << db(rgb_psnr) << " dB, alpha PSNR " << db(alpha_psnr) << " dB, "
    << fixed(mpix_per_s(), 2) << " Mpix/s (" << fixed(mpix_per_s_per_core(), 2) << " per core, "
    << threads << " threads), " << fixed(seconds, 2) << " s";
  return s.str();
}

Ktx2Texture pack_texture(const LightField& lf, const PackOptions& options, PackReport* report) {
  options.check();
  const LightFieldInfo& in = lf.info();
  const int w = in.width, h = in.height;
  const auto start = std::chrono::steady_clock::now();

  std::vector<std::vector<uint8_t>> converted;
  const std::vector<const uint8_t*> views = srgb8_views(lf, &converted);

  TextureFormat format = TextureFormat::Rgba8Srgb;
  switch (options.format) {
    case PackFormat::Auto:
      format = all_opaque(views, size_t(w) * h) ? TextureFormat::Bc1Srgb : TextureFormat::Bc3Srgb;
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
  const bool bc = format != TextureFormat::Rgba8Srgb;

  TextureLayoutInfo L = plan_pack_layout(w, h, in.view_count(), options, bc);
  L.format = format_name(format);
  L.encoder = bc ? encoder_name(options.encoder) : "none";

  Ktx2Texture tex;
  tex.format = format;
  tex.width = L.layer_width;
  tex.height = L.layer_height;
  tex.layers = L.layers;
  tex.alpha_premultiplied = true;
  const size_t layer_bytes = tex.layer_bytes();
  tex.data.assign(layer_bytes * size_t(L.layers), 0);

  // One task per layer row of blocks (per texel row for RGBA8): enough tasks to keep every
  // core busy even with few large layers. BC layers are whole blocks (plan_pack_layout pads).
  LF_CHECK(!bc || (L.layer_width % 4 == 0 && L.layer_height % 4 == 0),
           "pack: BC layer not aligned");
  const int block_cols = (L.layer_width + 3) / 4;
  const int block_rows = (L.layer_height + 3) / 4;
  const int rows_per_layer = bc ? block_rows : L.layer_height;
  const size_t tasks = size_t(L.layers) * size_t(rows_per_layer);
  const int bytes = block_bytes(format);
  Progress progress("blocks", size_t(L.layers) * block_rows * block_cols, options.quiet);
  parallel_for(0, tasks, [&](size_t task) {
    const int layer = int(task / size_t(rows_per_layer));
    const int r = int(task % size_t(rows_per_layer));
    uint8_t* layer_out = tex.data.data() + size_t(layer) * layer_bytes;
    if (!bc) {
      layer_row(L, w, h, views, layer, r, layer_out + size_t(r) * L.layer_width * 4);
      if (r % 4 == 3 || r == L.layer_height - 1) progress.advance(size_t(block_cols));
      return;
    }
    // The four texel rows of this row of blocks.
    const size_t pitch = size_t(L.layer_width) * 4;
    std::vector<uint8_t> rows(pitch * 4);
    for (int k = 0; k < 4; ++k)
      layer_row(L, w, h, views, layer, r * 4 + k, &rows[size_t(k) * pitch]);
    uint8_t block[64];
    for (int bx = 0; bx < block_cols; ++bx) {
      for (int k = 0; k < 4; ++k) {
        std::copy_n(&rows[size_t(k) * pitch + size_t(bx) * 16], 16, block + k * 16);
      }
      encode_block(options.encoder, format, block,
                   layer_out + (size_t(r) * block_cols + bx) * size_t(bytes));
    }
    progress.advance(size_t(block_cols));
  });
  progress.finish();
  const double encode_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (report) {
    // Error of what the GPU will read: every layer decoded, against the source texels.
    std::vector<std::pair<double, double>> errors(size_t(L.layers));
    parallel_for(0, size_t(L.layers), [&](size_t layer) {
      errors[layer] = layer_error(L, w, h, views, int(layer), decode_layer(tex, int(layer)));
    });
    double rgb = 0.0, alpha = 0.0;
    for (const auto& [e_rgb, e_alpha] : errors) {
      rgb += e_rgb;
      alpha += e_alpha;
    }
    const double texels = double(in.view_count()) * w * h;
    report->layout = L;
    report->format = format;
    report->encoder = options.encoder;
    report->converted_from_linear = in.color_space == ColorSpace::Linear;
    report->rgb_psnr = psnr(rgb, texels * 3);
    report->alpha_psnr = psnr(alpha, texels);
    report->texels = (long long)in.view_count() * w * h;
    report->encode_seconds = std::max(encode_seconds, 1e-9);
    report->threads = worker_count();
  }
  return tex;
}

PackReport pack_lightfield(const fs::path& dir, const PackOptions& options) {
  options.check();
  const auto start = std::chrono::steady_clock::now();
  const fs::path folder = detail::without_trailing_slash(dir);
  // The view files, not an earlier pack's texture: a repack starts from the source again.
  std::shared_ptr<LightField> lf = LightField::open_view_files(folder);
  lf->load_all_views(Channels::Rgba);

  PackReport report;
  Ktx2Texture tex = pack_texture(*lf, options, &report);
  LightFieldInfo info = lf->info();
  info.texture = report.layout;
  const std::string manifest = manifest_to_json(info);
  // The texture carries the manifest it was made with, so a reader can tell a texture that
  // does not belong to the manifest beside it.
  tex.key_values.emplace_back(kManifestKey, manifest);

  // Texture first, then the manifest that names it: until the manifest is replaced, the old
  // one stays in force.
  write_ktx2(folder / report.layout.file, tex);
  write_file_atomic(folder / "lightfield.json", manifest);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

namespace {

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream dirs(path);
  std::string d;
  while (std::getline(dirs, d, ':')) {
    if (!d.empty() && ::access((fs::path(d) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

struct BenchRow {
  std::string light_field;
  PackReport report;
};

// Plots RGB PSNR against Mpix/s per encoder and light field. Returns what happened, one line.
std::string plot_rows(const std::vector<BenchRow>& rows, const fs::path& png) {
  if (!on_path("gnuplot")) return "plot skipped: gnuplot is not on PATH";
  const fs::path data = detail::temp_sibling(png, /*keep_extension=*/false).string() + ".dat";
  const fs::path script = detail::temp_sibling(png, /*keep_extension=*/false).string() + ".gp";
  {
    std::ofstream d(data);
    for (const BenchRow& r : rows) {
      d << r.report.mpix_per_s() << " " << r.report.rgb_psnr << " \"" << r.light_field << " "
        << r.report.layout.encoder << "\"\n";
    }
    std::ofstream g(script);
    g << "set terminal pngcairo size 900,600\n"
      << "set output '" << png.string() << "'\n"
      << "set title 'lfedit pack: RGB PSNR against encoding speed'\n"
      << "set xlabel 'Mpix/s (all cores)'\nset ylabel 'RGB PSNR (dB)'\nset logscale x\n"
      << "set key off\nset grid\n"
      << "plot '" << data.string() << "' using 1:2 with points pt 7 ps 1.5, "
      << "'' using 1:2:3 with labels offset 0,1 font ',8'\n";
  }
  const std::string command = "gnuplot '" + script.string() + "' 2>&1";
  const int rc = std::system(command.c_str());
  std::error_code ec;
  fs::remove(data, ec);
  fs::remove(script, ec);
  if (rc != 0) return "plot failed: gnuplot exited with status " + std::to_string(rc);
  return "plot: " + png.string();
}

}  // namespace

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
                  r.light_field.c_str(), p.layout.format.c_str(), p.layout.encoder.c_str(),
                  db(p.rgb_psnr).c_str(), db(p.alpha_psnr).c_str(), p.mpix_per_s(),
                  p.mpix_per_s_per_core(), p.seconds);
    table << line;
    csv << r.light_field << "," << p.layout.format << "," << p.layout.encoder << ","
        << db(p.rgb_psnr) << "," << db(p.alpha_psnr) << "," << fixed(p.mpix_per_s(), 3) << ","
        << fixed(p.mpix_per_s_per_core(), 3) << "," << p.threads << "," << fixed(p.seconds, 3)
        << "\n";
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
