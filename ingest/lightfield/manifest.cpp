// The NAME.lf/ directory format: lightfield.json (schema in lf/lightfield.hpp), the atomic
// folder write, and the `lfedit info` summary.

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "files.hpp"
#include "json_errors.hpp"
#include "lf/error.hpp"
#include "lf/lightfield.hpp"
#include "memory_budget.hpp"
#include "parallel.hpp"

namespace lf {

namespace fs = std::filesystem;
// Ordered, so that free-form objects (provenance.matting) keep their key order.
using json = nlohmann::ordered_json;
using nlohmann::ordered_json;

namespace {

constexpr const char* kFormatName = "lfedit-lightfield";

const char* color_space_name(ColorSpace c) { return c == ColorSpace::Srgb ? "srgb" : "linear"; }

const char* alpha_name(AlphaMode a) {
  switch (a) {
    case AlphaMode::Opaque:
      return "opaque";
    case AlphaMode::Straight:
      return "straight";
    case AlphaMode::Premultiplied:
      return "premultiplied";
  }
  return "opaque";
}

// Reads typed fields out of the manifest; every error names the file and the JSON path of the
// field ("views[3].uv"), and says what was expected and what was found.
class ManifestReader {
 public:
  explicit ManifestReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw Error(file_ + ": " + (path.empty() ? "" : path + ": ") + what);
  }

  static std::string join(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
  }

  static std::string found(const json& j) {
    if (j.is_string()) return "the string " + j.dump();
    if (j.is_number() || j.is_boolean() || j.is_null()) return j.dump();
    return article(j.type_name());
  }

  const json& field(const json& obj, const std::string& parent, const char* key) const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(join(parent, key), "missing field");
    return *it;
  }

  const json& object(const json& obj, const std::string& parent, const char* key) const {
    const json& j = field(obj, parent, key);
    if (!j.is_object()) fail(join(parent, key), "expected an object, got " + found(j));
    return j;
  }

  int integer(const json& obj, const std::string& parent, const char* key) const {
    return integer_value(field(obj, parent, key), join(parent, key));
  }

  int integer_value(const json& j, const std::string& path) const {
    if (j.is_number_integer() || j.is_number_unsigned()) {
      const auto v = j.get<long long>();
      if (v >= -(1LL << 31) && v < (1LL << 31)) return int(v);
    }
    fail(path, "expected an integer, got " + found(j));
  }

  double number(const json& obj, const std::string& parent, const char* key) const {
    const json& j = field(obj, parent, key);
    if (!j.is_number()) fail(join(parent, key), "expected a number, got " + found(j));
    return j.get<double>();
  }

  std::string string(const json& obj, const std::string& parent, const char* key) const {
    const json& j = field(obj, parent, key);
    if (!j.is_string()) fail(join(parent, key), "expected a string, got " + found(j));
    return j.get<std::string>();
  }

  template <size_t N>
  std::array<double, N> numbers(const json& obj, const std::string& parent, const char* key) const {
    const json& j = field(obj, parent, key);
    const std::string path = join(parent, key);
    const std::string expected = "expected an array of " + std::to_string(N) + " numbers";
    if (!j.is_array()) fail(path, expected + ", got " + found(j));
    if (j.size() != N) fail(path, expected + ", got " + std::to_string(j.size()) + " elements");
    std::array<double, N> out;
    for (size_t i = 0; i < N; ++i) {
      if (!j[i].is_number())
        fail(path, expected + ", element " + std::to_string(i) + " is " + found(j[i]));
      out[i] = j[i].get<double>();
    }
    return out;
  }

  Vec3 vec3(const json& obj, const std::string& parent, const char* key) const {
    const auto v = numbers<3>(obj, parent, key);
    return Vec3(v[0], v[1], v[2]);
  }

  Rect rect(const json& obj, const char* key) const {
    const json& r = object(obj, "", key);
    return Rect{vec3(r, key, "origin"), vec3(r, key, "right"), vec3(r, key, "up")};
  }

  template <typename Enum>
  Enum choice(const json& obj, const char* key,
              const std::vector<std::pair<const char*, Enum>>& options) const {
    const std::string v = string(obj, "", key);
    std::string names;
    for (const auto& [name, value] : options) {
      if (v == name) return value;
      names += (names.empty() ? "\"" : ", \"") + std::string(name) + "\"";
    }
    fail(key, "expected one of " + names + ", got \"" + v + "\"");
  }

 private:
  static std::string article(const char* type) {
    const std::string t = type;
    const bool vowel = !t.empty() && std::string("aeiou").find(t[0]) != std::string::npos;
    return (vowel ? "an " : "a ") + t;
  }

  std::string file_;
};

// A view file must stay inside the light field folder.
bool is_safe_relative(const std::string& file) {
  const fs::path p(file);
  if (file.empty() || p.is_absolute() || p.has_root_path()) return false;
  for (const auto& part : p) {
    if (part == "..") return false;
  }
  return true;
}

ordered_json rect_json(const Rect& r) {
  auto v = [](const Vec3& p) { return ordered_json::array({p.x, p.y, p.z}); };
  return ordered_json{{"origin", v(r.origin)}, {"right", v(r.right)}, {"up", v(r.up)}};
}

// One line: {"row": 0, "col": 1, "uv": [0.25, 0.75], "file": "views/r000_c001.png"}.
std::string inline_json(const ordered_json& j) {
  std::string out;
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      out += (out.empty() ? "{" : ", ") + ordered_json(key).dump() + ": " + inline_json(value);
    }
    return out.empty() ? "{}" : out + "}";
  }
  if (j.is_array()) {
    for (const auto& e : j) out += (out.empty() ? "[" : ", ") + inline_json(e);
    return out.empty() ? "[]" : out + "]";
  }
  return j.dump();
}

// Objects one field per line; arrays of numbers (points, vectors) on one line, arrays of
// objects one element per line: a 9x9 manifest stays short enough to read.
std::string pretty_json(const ordered_json& j, int indent) {
  const std::string pad(size_t(indent) + 2, ' ');
  if (j.is_object() && !j.empty()) {
    std::string out = "{\n";
    size_t k = 0;
    for (const auto& [key, value] : j.items()) {
      out += pad + ordered_json(key).dump() + ": " + pretty_json(value, indent + 2);
      out += ++k < j.size() ? ",\n" : "\n";
    }
    return out + std::string(size_t(indent), ' ') + "}";
  }
  const bool flat = std::none_of(
      j.begin(), j.end(), [](const ordered_json& e) { return e.is_object() || e.is_array(); });
  if (j.is_array() && !j.empty() && !flat) {
    std::string out = "[\n";
    for (size_t i = 0; i < j.size(); ++i) {
      out += pad + inline_json(j[i]) + (i + 1 < j.size() ? ",\n" : "\n");
    }
    return out + std::string(size_t(indent), ' ') + "]";
  }
  return inline_json(j);
}

// The optional "texture" object: every field is checked alone and against the light field, so a
// renderer can address the texture from the manifest without opening it.
// The largest texture layer side a manifest may give.
constexpr long long kMaxLayerSide = 65536;

PackedTexture read_texture_layout(const ManifestReader& r, const json& t,
                                  const LightFieldInfo& info) {
  const std::string at = "texture";
  if (!t.is_object()) r.fail(at, "expected an object, got " + ManifestReader::found(t));
  PackedTexture packed;
  packed.file = r.string(t, at, "file");
  if (!is_safe_relative(packed.file)) {
    r.fail("texture.file",
           "expected a relative path inside the light field folder, got \"" + packed.file + "\"");
  }
  // The format's name is read here once; everything after this sees the enum.
  const std::string format = r.string(t, at, "format");
  const std::optional<TextureFormat> parsed = format_from_name(format);
  if (!parsed || !packable(*parsed)) {
    r.fail("texture.format", "expected one of \"bc1\", \"bc3\", \"rgba8\", got \"" + format + "\"");
  }
  packed.encoder = r.string(t, at, "encoder");
  if (packed.encoder.empty()) r.fail("texture.encoder", "expected an encoder name, got \"\"");
  auto positive = [&](const char* key) {
    const int v = r.integer(t, at, key);
    if (v < 1)
      r.fail(ManifestReader::join(at, key), "expected at least 1, got " + std::to_string(v));
    return v;
  };
  TextureLayout& tex = packed.layout;
  tex.format = *parsed;
  tex.view_width = info.width;
  tex.view_height = info.height;
  tex.layers = positive("layers");
  tex.tiles_x = positive("tiles_x");
  tex.tiles_y = positive("tiles_y");
  tex.tile_width = positive("tile_width");
  tex.tile_height = positive("tile_height");
  tex.gutter = r.integer(t, at, "gutter");
  if (tex.gutter < 0)
    r.fail("texture.gutter", "expected 0 or more, got " + std::to_string(tex.gutter));
  tex.layer_width = positive("layer_width");
  tex.layer_height = positive("layer_height");
  // Every view in its own slot, in order.
  tex.slot_of_view.resize(size_t(info.view_count()));
  for (size_t v = 0; v < tex.slot_of_view.size(); ++v) tex.slot_of_view[v] = int(v);

  // Consistency with the views: each tile holds a view and its gutters, the layers hold every
  // view and no layer is empty.
  auto n = [](long long v) { return std::to_string(v); };
  // Sums and products in 64 bits: every field may be up to 2^31 - 1 in a hand-edited file.
  if (tex.tile_width < info.width + 2LL * tex.gutter) {
    r.fail("texture.tile_width", n(tex.tile_width) + " cannot hold a view of width " +
                                     n(info.width) + " with a gutter of " + n(tex.gutter));
  }
  if (tex.tile_height < info.height + 2LL * tex.gutter) {
    r.fail("texture.tile_height", n(tex.tile_height) + " cannot hold a view of height " +
                                      n(info.height) + " with a gutter of " + n(tex.gutter));
  }
  if (tex.layer_width != (long long)tex.tiles_x * tex.tile_width) {
    r.fail("texture.layer_width",
           "expected tiles_x * tile_width = " + n((long long)tex.tiles_x * tex.tile_width) +
               ", got " + n(tex.layer_width));
  }
  if (tex.layer_height != (long long)tex.tiles_y * tex.tile_height) {
    r.fail("texture.layer_height",
           "expected tiles_y * tile_height = " + n((long long)tex.tiles_y * tex.tile_height) +
               ", got " + n(tex.layer_height));
  }
  // No GPU takes a layer beyond 65536 texels a side; the bound also keeps slots_per_layer() (an
  // int) exact.
  for (const auto& [key, v] :
       {std::pair{"layer_width", tex.layer_width}, std::pair{"layer_height", tex.layer_height}}) {
    if (v > kMaxLayerSide) {
      r.fail(ManifestReader::join(at, key),
             n(v) + " texels; a texture layer has at most " + n(kMaxLayerSide));
    }
  }
  if ((long long)tex.tiles_x * tex.tiles_y > (1LL << 24)) {
    r.fail("texture",
           n((long long)tex.tiles_x * tex.tiles_y) + " tiles per layer; lfedit reads at most 2^24");
  }
  const long long per_layer = tex.slots_per_layer();
  const long long needed = (info.view_count() + per_layer - 1) / per_layer;
  if (tex.layers != needed) {
    r.fail("texture.layers", n(info.view_count()) + " views in " + std::to_string(per_layer) +
                                 " tiles per layer need " + std::to_string(needed) +
                                 " layers, got " + n(tex.layers));
  }
  // BC textures are whole 4x4 blocks, and a tiled one keeps every block inside one view.
  if (block_compressed(tex.format)) {
    const int block = block_size(tex.format);
    if (tex.tile_width % block || tex.tile_height % block) {
      r.fail("texture", "BC tiles must be multiples of 4 texels, got " + n(tex.tile_width) + "x" +
                            n(tex.tile_height));
    }
    if (per_layer > 1 && tex.gutter % block) {
      r.fail("texture.gutter",
             "tiled BC layers need a gutter that is a multiple of 4 (so no "
             "block spans two views), got " +
                 n(tex.gutter));
    }
  }
  return packed;
}

}  // namespace

LightFieldInfo read_manifest(const fs::path& manifest_file) {
  const std::string name = manifest_file.string();
  std::ifstream in(manifest_file, std::ios::binary);
  if (!in) throw Error(name + ": cannot open the light field manifest");
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(name + ": cannot read the light field manifest");
  return parse_manifest(text.str(), name);
}

LightFieldInfo parse_manifest(const std::string& text, const std::string& name) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error(name + ": invalid JSON " + json_error_text(text, e.what(), e.byte));
  } catch (const json::out_of_range& e) {  // a number beyond a double: 1e999
    throw Error(name + ": invalid JSON " + json_error_text(text, e.what(), 0));
  }

  const ManifestReader r(name);
  if (!root.is_object()) r.fail("", "expected a JSON object, got " + ManifestReader::found(root));
  const std::string format = r.string(root, "", "format");
  if (format != kFormatName) {
    r.fail("format", std::string("expected \"") + kFormatName + "\", got \"" + format + "\"");
  }
  LightFieldInfo info;
  info.version = r.integer(root, "", "version");
  if (info.version != kLightFieldFormatVersion) {
    r.fail("version", "this lfedit reads format version " +
                          std::to_string(kLightFieldFormatVersion) + ", not " +
                          std::to_string(info.version));
  }
  const json& grid = r.object(root, "", "grid");
  info.rows = r.integer(grid, "grid", "rows");
  info.cols = r.integer(grid, "grid", "cols");
  const json& size = r.object(root, "", "view_size");
  info.width = r.integer(size, "view_size", "width");
  info.height = r.integer(size, "view_size", "height");
  info.uv = r.rect(root, "uv");
  info.st = r.rect(root, "st");
  info.color_space = r.choice<ColorSpace>(
      root, "color_space", {{"srgb", ColorSpace::Srgb}, {"linear", ColorSpace::Linear}});
  info.alpha = r.choice<AlphaMode>(root, "alpha",
                                   {{"opaque", AlphaMode::Opaque},
                                    {"straight", AlphaMode::Straight},
                                    {"premultiplied", AlphaMode::Premultiplied}});

  const json& views = r.field(root, "", "views");
  if (!views.is_array()) r.fail("views", "expected an array, got " + ManifestReader::found(views));
  info.views.reserve(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    const std::string at = "views[" + std::to_string(i) + "]";
    const json& v = views[i];
    if (!v.is_object()) r.fail(at, "expected an object, got " + ManifestReader::found(v));
    ViewInfo view;
    view.row = r.integer(v, at, "row");
    view.col = r.integer(v, at, "col");
    const auto uv = r.numbers<2>(v, at, "uv");
    view.a = uv[0];
    view.b = uv[1];
    view.file = r.string(v, at, "file");
    if (!is_safe_relative(view.file)) {
      r.fail(at + ".file",
             "expected a relative path inside the light field folder, got \"" + view.file + "\"");
    }
    info.views.push_back(std::move(view));
  }

  if (auto it = root.find("provenance"); it != root.end()) {
    const json& p = *it;
    if (!p.is_object()) r.fail("provenance", "expected an object, got " + ManifestReader::found(p));
    if (p.contains("source")) info.provenance.source = r.string(p, "provenance", "source");
    if (p.contains("tool")) info.provenance.tool = r.string(p, "provenance", "tool");
    if (p.contains("calibration_rms_px")) {
      info.provenance.calibration_rms_px = r.number(p, "provenance", "calibration_rms_px");
    }
    if (p.contains("matting"))
      info.provenance.matting_json = r.object(p, "provenance", "matting").dump();
    if (p.contains("axes")) info.provenance.axes = r.string(p, "provenance", "axes");
  }
  info.validate(name);
  if (auto it = root.find("texture"); it != root.end()) {
    info.texture = read_texture_layout(r, *it, info);
  }
  return info;
}

// A double as nlohmann::json writes one: the shortest text that reads back to it, with ".0" on
// a whole number.
void append_number(std::string& out, double d) {
  char text[40];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, d);
  LF_CHECK(ec == std::errc(), "append_number: to_chars failed");
  const size_t start = out.size();
  out.append(text, end);
  if (out.find_first_of(".eEn", start) == std::string::npos) out += ".0";
}

// The views array as pretty_json(views, indent) writes it, a line a view, formatted directly: a
// manifest may list a million views, and a JSON object apiece made that take seconds.
// Appended to `out`, whose room the caller has reserved (a large manifest's text is built in one
// buffer: on a machine where each new page costs a fault, copies of 100 MB took seconds).
void append_views_json(std::string& out, const std::vector<ViewInfo>& views, int indent) {
  if (views.empty()) {
    out += "[]";
    return;
  }
  const std::string pad(size_t(indent) + 2, ' ');
  out += "[\n";
  for (size_t i = 0; i < views.size(); ++i) {
    const ViewInfo& v = views[i];
    char number[16];
    out += pad;
    out += "{\"row\": ";
    out.append(number, std::to_chars(number, number + sizeof number, v.row).ptr);
    out += ", \"col\": ";
    out.append(number, std::to_chars(number, number + sizeof number, v.col).ptr);
    out += ", \"uv\": [";
    append_number(out, v.a);
    out += ", ";
    append_number(out, v.b);
    out += "], \"file\": ";
    // A plain name goes in as it is; one with a quote, a backslash or a control character
    // through the JSON library's escaping.
    const bool plain = std::none_of(v.file.begin(), v.file.end(), [](char c) {
      return c == '"' || c == '\\' || (unsigned char)c < 0x20;
    });
    if (plain) {
      out += '"';
      out += v.file;
      out += '"';
    } else {
      out += ordered_json(v.file).dump();
    }
    out += i + 1 < views.size() ? "},\n" : "}\n";
  }
  out.append(size_t(indent), ' ');
  out += ']';
}

std::string manifest_to_json(const LightFieldInfo& info) {
  ordered_json doc;
  doc["format"] = kFormatName;
  doc["version"] = info.version;
  doc["grid"] = {{"rows", info.rows}, {"cols", info.cols}};
  doc["view_size"] = {{"width", info.width}, {"height", info.height}};
  doc["uv"] = rect_json(info.uv);
  doc["st"] = rect_json(info.st);
  doc["color_space"] = color_space_name(info.color_space);
  doc["alpha"] = alpha_name(info.alpha);
  doc["views"] = nullptr;  // its place in the order; written by views_json below
  ordered_json prov;
  prov["source"] = info.provenance.source;
  prov["tool"] = info.provenance.tool;
  if (info.provenance.calibration_rms_px) {
    prov["calibration_rms_px"] = *info.provenance.calibration_rms_px;
  }
  if (!info.provenance.axes.empty()) prov["axes"] = info.provenance.axes;
  if (!info.provenance.matting_json.empty()) {
    ordered_json matting = ordered_json::parse(info.provenance.matting_json, nullptr, false);
    LF_CHECK(matting.is_object(), "provenance.matting_json is not a JSON object");
    prov["matting"] = std::move(matting);
  }
  doc["provenance"] = std::move(prov);
  if (info.texture) {
    const TextureLayout& t = info.texture->layout;
    doc["texture"] = {{"file", info.texture->file},
                      {"format", format_name(t.format)},
                      {"encoder", info.texture->encoder},
                      {"layers", t.layers},
                      {"tiles_x", t.tiles_x},
                      {"tiles_y", t.tiles_y},
                      {"tile_width", t.tile_width},
                      {"tile_height", t.tile_height},
                      {"gutter", t.gutter},
                      {"layer_width", t.layer_width},
                      {"layer_height", t.layer_height}};
  }

  // The top-level object as pretty_json writes one, with the views from append_views_json.
  size_t room = 1 << 16;
  for (const ViewInfo& v : info.views) room += 96 + v.file.size();
  std::string out;
  out.reserve(room);
  out += "{\n";
  size_t k = 0;
  for (const auto& [key, value] : doc.items()) {
    out += "  " + ordered_json(key).dump() + ": ";
    if (key == "views")
      append_views_json(out, info.views, 2);
    else
      out += pretty_json(value, 2);
    out += ++k < doc.size() ? ",\n" : "\n";
  }
  out += "}\n";
  return out;
}

void write_lightfield(const fs::path& dir, LightFieldInfo info, const std::vector<Image>& views,
                      bool quiet) {
  const fs::path target = detail::without_trailing_slash(dir);
  if (views.size() != info.views.size()) {
    throw Error(target.string() + ": " + std::to_string(views.size()) + " view images for " +
                std::to_string(info.views.size()) + " views");
  }
  write_lightfield(
      dir, std::move(info), [&](int i) { return views[size_t(i)]; }, quiet);
}

void write_lightfield(const fs::path& dir, LightFieldInfo info,
                      const std::function<Image(int)>& make_view, bool quiet) {
  const fs::path target = detail::without_trailing_slash(dir);
  const std::string where = target.string();
  if (target.filename().empty() || target.filename() == "." || target.filename() == "..") {
    throw Error(where + ": expected a folder name such as NAME.lf");
  }
  info.validate(where);
  // The new folder has new views and no packed texture yet.
  info.texture.reset();
  for (ViewInfo& v : info.views) v.file = view_file_name(v.row, v.col, info.color_space);
  // PNG holds straight alpha, EXR premultiplied: the manifest says what the files hold.
  if (info.alpha != AlphaMode::Opaque) {
    info.alpha =
        info.color_space == ColorSpace::Srgb ? AlphaMode::Straight : AlphaMode::Premultiplied;
  }

  std::error_code ec;
  if (fs::exists(target, ec)) {
    // Replacing a folder means deleting it; only ever delete what lfedit wrote.
    if (!fs::is_directory(target, ec)) {
      throw Error(where + ": exists and is not a folder; refusing to replace it");
    }
    if (!fs::exists(target / "lightfield.json", ec) && !fs::is_empty(target, ec)) {
      throw Error(where +
                  ": exists and is not a light field folder (no lightfield.json); refusing to "
                  "replace it");
    }
  }
  const fs::path parent = target.parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec)
      throw Error(where + ": cannot create the folder " + parent.string() + ": " + ec.message());
  }

  // Views in flight: one per worker, and no more than the memory budget holds. A view costs its
  // float image (16 bytes a texel), the file's decoding on the way in (up to 16 bytes a texel
  // for a float file) and the 8-bit encoding on the way out (4): 36 bytes a texel. Refused
  // before anything is written when one view does not fit.
  const uint64_t view_bytes = uint64_t(info.width) * uint64_t(info.height) * 36;
  check_memory("writing " + where, view_bytes,
               "one view of " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                   " in flight, as float and as its files' texels",
               "free some memory, or raise LFEDIT_MEMORY_LIMIT where it is set");
  const int in_flight = items_in_flight(view_bytes, worker_count());

  // What an earlier, killed write of this light field left beside it (its half-built folder,
  // the old folder of an interrupted swap) goes first.
  detail::remove_stale_temporaries(target);
  const fs::path tmp = detail::temp_sibling(target, /*keep_extension=*/false);
  auto remove_tmp = [&] {
    std::error_code ignored;
    fs::remove_all(tmp, ignored);
  };
  try {
    fs::create_directories(tmp / "views");
    Progress progress(target.filename().string() + " views", info.views.size(), quiet);
    // `in_flight` workers, each taking the next view until none is left (or one failed).
    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false};
    parallel_for(0, size_t(in_flight), [&](size_t) {
      try {
        for (size_t i = next++; i < info.views.size() && !failed; i = next++) {
          const Image image = make_view(int(i));
          if (image.width != info.width || image.height != info.height) {
            throw Error(where + ": " + view_label(info, i) + " is " + std::to_string(image.width) +
                        "x" + std::to_string(image.height) + " but the light field's views are " +
                        std::to_string(info.width) + "x" + std::to_string(info.height));
          }
          write_image(tmp / info.views[i].file, image);
          progress.advance();
        }
      } catch (...) {
        failed = true;
        throw;
      }
    });
    progress.finish();
    write_file_atomic(tmp / "lightfield.json", manifest_to_json(info));

    // A folder cannot be renamed over a non-empty one: the new and the old folder swap names
    // in one step where the filesystem can (replace_folder), so that the name always holds a
    // complete light field. Killed before the swap, the old light field is as it was and the
    // new one a stale temporary beside it; killed after, the old one is.
    detail::replace_folder(tmp, target);
  } catch (const fs::filesystem_error& e) {
    remove_tmp();
    throw Error(where + ": cannot write the light field: " + e.code().message());
  } catch (...) {
    remove_tmp();
    throw;
  }
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

std::string vec(const Vec3& v) {
  std::string s(1, '(');  // not "(" + std::string: GCC 12 warns falsely (-Wrestrict)
  s += num(v.x) + ", " + num(v.y) + ", " + num(v.z) + ")";
  return s;
}

std::string bytes(double n) {
  char buf[32];
  if (n < 1024.0) {
    std::snprintf(buf, sizeof buf, "%.0f B", n);
  } else if (n < 1024.0 * 1024.0) {
    std::snprintf(buf, sizeof buf, "%.1f KiB", n / 1024.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f MiB", n / (1024.0 * 1024.0));
  }
  return buf;
}

std::string describe_rect(const char* label, const Rect& r) {
  const Vec3 centre = r.at(0.5, 0.5);
  return std::string("  ") + label + "origin " + vec(r.origin) + ", right " + vec(r.right) +
         ", up " + vec(r.up) + "\n                centre " + vec(centre) + ", size " +
         num(glm::length(r.right)) + " x " + num(glm::length(r.up)) + " m\n";
}

}  // namespace

std::string describe_lightfield(const LightField& lf) {
  const LightFieldInfo& in = lf.info();
  std::ostringstream s;
  s << (lf.dir().empty() ? std::string("in-memory light field") : lf.dir().string())
    << " (format version " << in.version << ")\n";
  s << "  grid          " << in.rows << " x " << in.cols << " = " << in.view_count()
    << " views (rows x cols)\n";
  s << "  view size     " << in.width << " x " << in.height << " texels\n";
  s << "  colour        " << (in.color_space == ColorSpace::Srgb ? "sRGB" : "linear") << ", alpha "
    << alpha_name(in.alpha) << "\n";
  s << describe_rect("UV plane      ", in.uv);
  s << describe_rect("ST plane      ", in.st);

  std::string spacing;
  if (in.cols > 1) {
    spacing +=
        num(glm::length(in.camera_position(in.cols - 1) - in.camera_position(0)) / (in.cols - 1)) +
        " m between columns";
  }
  if (in.rows > 1) {
    if (!spacing.empty()) spacing += ", ";
    spacing +=
        num(glm::length(in.camera_position(in.view_index(in.rows - 1, 0)) - in.camera_position(0)) /
            (in.rows - 1)) +
        " m between rows";
  }
  s << "  cameras       " << (spacing.empty() ? "a single camera" : spacing) << "\n";
  const Vec3 n_uv = glm::normalize(in.uv.normal());
  const Vec3 n_st = glm::normalize(in.st.normal());
  if (std::abs(std::abs(glm::dot(n_uv, n_st)) - 1.0) < 1e-9) {
    s << "  planes        parallel, " << num(std::abs(glm::dot(in.st.origin - in.uv.origin, n_uv)))
      << " m apart\n";
  } else {
    s << "  planes        not parallel\n";
  }

  if (!lf.dir().empty()) {
    size_t files = 0;
    double total = 0.0;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(lf.dir(), ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (!it->is_regular_file(ec)) continue;
      ++files;
      total += double(it->file_size(ec));
    }
    s << "  on disk       " << bytes(total) << " in " << files << " files\n";
  }
  const size_t per_texel = in.color_space == ColorSpace::Srgb ? 4 : 16;
  const double decoded = double(in.view_count()) * in.width * in.height * double(per_texel);
  s << "  decoded       " << bytes(decoded) << " as "
    << (in.color_space == ColorSpace::Srgb ? "8-bit sRGB" : "float linear") << " RGBA ("
    << lf.views_loaded() << " of " << in.view_count() << " views loaded)\n";
  if (in.texture) {
    const TextureLayout& t = in.texture->layout;
    s << "  packed        " << in.texture->file << ": " << format_name(t.format) << " ("
      << in.texture->encoder << "), " << t.layers << " layers of " << t.layer_width << " x "
      << t.layer_height;
    if (t.slots_per_layer() > 1)
      s << ", " << t.tiles_x << " x " << t.tiles_y << " tiles of " << t.tile_width << " x "
        << t.tile_height << " (gutter " << t.gutter << ")";
    s << (lf.packed() ? "" : " — the file is missing") << "\n";
  }
  if (!in.provenance.source.empty()) s << "  source        " << in.provenance.source << "\n";
  if (!in.provenance.tool.empty()) s << "  tool          " << in.provenance.tool << "\n";
  if (in.provenance.calibration_rms_px) {
    s << "  calibration   " << num(*in.provenance.calibration_rms_px) << " px RMS\n";
  }
  if (!in.provenance.axes.empty()) s << "  axes          " << in.provenance.axes << "\n";
  if (!in.provenance.matting_json.empty()) {
    s << "  matting       " << in.provenance.matting_json << "\n";
  }
  return s.str();
}

}  // namespace lf
