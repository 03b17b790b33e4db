// `lfedit ingest`, `lfedit pack` and `lfedit bench pack`: parse, call the library, print.
#include "ingest_commands.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "args.hpp"
#include "bench_pack.hpp"
#include "files.hpp"
#include "lf/error.hpp"
#include "lf/lightfield.hpp"
#include "lf/pack.hpp"
#include "lf/readers.hpp"

namespace lf {

namespace {

constexpr const char* kIngestUsage =
    "usage: lfedit ingest hci DIR -o OUT.lf [--focal-mm MM] [--sensor-mm MM] [--baseline-mm MM]\n"
    "                         [--focus-m M] [--grid ROWSxCOLS] [--allow-extra] [--force]\n"
    "       lfedit ingest grid MANIFEST.json -o OUT.lf [--alpha DIR] [--allow-extra] [--force]\n"
    "       lfedit ingest stanford DIR -o OUT.lf [--units mm|cm|m|METRES_PER_UNIT]\n"
    "                              [--st-depth METRES] [--st-half-width METRES] [--alpha DIR]\n"
    "                              [--allow-extra] [--force]\n"
    "       lfedit ingest rig RIG.json IMAGES_DIR -o OUT.lf [--alpha DIR] [--force]\n"
    "  hci       an HCI 4D light field benchmark scene (parameters.cfg, input_CamNNN.png); the\n"
    "            flags give (or override) parameters.cfg's focal_length_mm, sensor_size_mm,\n"
    "            baseline_mm, focus_distance_m and num_cams_y x num_cams_x; without the file\n"
    "            the image size comes from the views and the grid from a square view count\n"
    "  grid      rectified views named by a capture manifest (schema in the README)\n"
    "  stanford  a Stanford archive folder of out_RR_CC_Y_X_.png views; positions in mm unless\n"
    "            --units; ST plane at --st-depth (1 m) with half width --st-half-width\n"
    "            (default half the depth)\n"
    "  rig       raw camera images rectified by the homographies of RIG.json (schema in the\n"
    "            README), cropped to the ST rectangle every camera sees\n"
    "  --alpha DIR    mattes with the views' file names (grey, linear coverage) as alpha\n"
    "  --allow-extra  files the capture's metadata (or manifest) does not name are a warning\n"
    "               naming them, not an error\n"
    "  --force        replace an existing OUT.lf (atomically, once the new one is complete)\n";

constexpr const char* kKinds = "lfedit ingest knows: hci, grid, stanford, rig";

double parse_units(const std::string& text) {
  if (text == "mm") return 0.001;
  if (text == "cm") return 0.01;
  if (text == "m") return 1.0;
  const double v = parse_number(text, "--units");
  if (!(v > 0.0))
    throw Error("--units: expected mm, cm, m or a positive number of metres per unit");
  return v;
}

constexpr const char* kPackUsage =
    "usage: lfedit pack NAME.lf [--format auto|bc1|bc3|rgba8]\n"
    "                   [--encoder squish-range|squish-cluster|squish-iterative|stb|stb-hq]\n"
    "                   [--max-layers N] [--quiet]\n"
    "  writes NAME.lf/texture.ktx2 (views as layers of a 2D array texture, tiled when they\n"
    "  outnumber N, default 2048) and records its layout in NAME.lf/lightfield.json.\n"
    "  auto: BC1 when every alpha is 1, else BC3. Without --encoder: the fastest of stb-hq,\n"
    "  squish-range and squish-cluster within 1 dB of the best on a sample of the views' blocks\n"
    "  (stb-hq on the data measured so far); the slow fits only when named. Progress (views,\n"
    "  Mpix/s, time left) goes to stderr, a plain line every few seconds when it is not a\n"
    "  terminal; --quiet silences it. Both files are written beside NAME.lf and renamed into\n"
    "  it, the texture first: a pack killed at any moment leaves the old light field or the\n"
    "  new one, whole. No --force: the texture is rebuilt from the views, never touched.\n";

}  // namespace

int run_pack(const std::vector<std::string>& argv) {
  const Args args(argv, {"--format", "--encoder", "--max-layers"}, {});
  const std::string& dir = args.need(0, "a light field folder (lfedit pack NAME.lf)");
  if (args.positional().size() > 1) {
    throw Error("unexpected argument '" + args.positional()[1] + "'");
  }
  PackOptions options;
  if (auto v = args.value("--format")) options.format = parse_pack_format(*v);
  if (auto v = args.value("--encoder")) options.encoder = parse_encoder(*v);
  if (auto v = args.value("--max-layers")) options.max_layers = parse_int(*v, "--max-layers");
  options.quiet = args.flag("--quiet");
  options.check();
  const PackReport report = pack_lightfield(dir, options);
  std::printf("packed %s/%s: %s\n", dir.c_str(), report.texture.file.c_str(),
              report.summary().c_str());
  return 0;
}

int run_bench_pack(const std::vector<std::string>& argv) {
  const Args args(
      argv, {"--hci", "--csv", "--plot", "--size", "--make-capture", "--grid", "--view-size"}, {});
  if (!args.positional().empty()) {
    throw Error("unexpected argument '" + args.positional()[0] + "'");
  }
  if (auto out = args.value("--make-capture")) {
    int rows = 27, cols = 27, width = 960, height = 640;
    if (auto g = args.value("--grid")) parse_size(*g, "--grid", &rows, &cols);
    if (auto s = args.value("--view-size")) parse_size(*s, "--view-size", &width, &height);
    std::cout << make_bench_capture(*out, rows, cols, width, height, args.flag("--quiet"));
    return 0;
  }
  for (const char* option : {"--grid", "--view-size"}) {
    if (args.value(option)) throw Error(std::string(option) + ": only with --make-capture");
  }
  BenchPackOptions options;
  if (auto v = args.value("--hci")) options.hci_dir = *v;
  if (auto v = args.value("--csv")) options.csv = *v;
  if (auto v = args.value("--plot")) options.plot = *v;
  if (auto v = args.value("--size")) options.synthetic_size = parse_int(*v, "--size");
  options.quiet = args.flag("--quiet");
  std::cout << bench_pack(options);
  return 0;
}

int run_ingest(const std::vector<std::string>& argv) {
  const Args args(argv,
                  {"-o", "--output", "--alpha", "--units", "--st-depth", "--st-half-width",
                   "--focal-mm", "--sensor-mm", "--baseline-mm", "--focus-m", "--grid"},
                  {"--allow-extra", "--force"});
  const std::string& kind = args.need(0, std::string("capture kind (") + kKinds + ")");
  if (kind != "hci" && kind != "grid" && kind != "stanford" && kind != "rig") {
    throw Error("unknown capture kind '" + kind + "' (" + kKinds + ")");
  }
  const std::string& input = args.need(
      1, kind == "hci"        ? "the HCI scene folder (lfedit ingest hci DIR -o OUT.lf)"
         : kind == "grid"     ? "the capture manifest (lfedit ingest grid MANIFEST.json -o OUT.lf)"
         : kind == "stanford" ? "the archive folder (lfedit ingest stanford DIR -o OUT.lf)"
                              : "the rig file (lfedit ingest rig RIG.json IMAGES_DIR -o OUT.lf)");
  const size_t positionals = kind == "rig" ? 3 : 2;
  if (kind == "rig")
    args.need(2, "the camera images folder (lfedit ingest rig RIG.json IMAGES_DIR)");
  if (args.positional().size() > positionals) {
    throw Error("unexpected argument '" + args.positional()[positionals] + "'");
  }
  auto out = args.value("-o");
  if (!out) out = args.value("--output");
  if (!out) throw Error("missing option -o OUT.lf (where to write the light field)");
  for (const char* option : {"--units", "--st-depth", "--st-half-width"}) {
    if (kind != "stanford" && args.value(option))
      throw Error(std::string(option) + ": only for lfedit ingest stanford");
  }
  for (const char* option : {"--focal-mm", "--sensor-mm", "--baseline-mm", "--focus-m", "--grid"}) {
    if (kind != "hci" && args.value(option))
      throw Error(std::string(option) + ": only for lfedit ingest hci");
  }
  if (kind == "hci" && args.value("--alpha")) throw Error("--alpha: not for lfedit ingest hci");

  IngestOptions options;
  options.quiet = args.flag("--quiet");
  options.allow_extra = args.flag("--allow-extra");
  options.force = args.flag("--force");
  if (auto alpha = args.value("--alpha")) options.alpha_dir = *alpha;
  // Every kind refuses an existing output before reading anything (once what a killed run left
  // beside it is gone: an interrupted swap's old light field is put back first).
  {
    std::error_code ec;
    const std::filesystem::path target = detail::without_trailing_slash(*out);
    detail::remove_stale_temporaries(target);
    if (!options.force && std::filesystem::exists(std::filesystem::symlink_status(target, ec)))
      throw Error(target.string() + " exists; --force replaces it");
  }
  LightFieldInfo info;
  if (kind == "hci") {
    HciOverrides hci;
    auto positive = [&](const char* option) -> std::optional<double> {
      const auto v = args.value(option);
      if (!v) return std::nullopt;
      const double d = parse_number(*v, option);
      if (!(d > 0.0)) throw Error(std::string(option) + ": must be positive, got " + *v);
      return d;
    };
    hci.focal_length_mm = positive("--focal-mm");
    hci.sensor_size_mm = positive("--sensor-mm");
    hci.baseline_mm = positive("--baseline-mm");
    hci.focus_distance_m = positive("--focus-m");
    if (auto g = args.value("--grid")) parse_size(*g, "--grid", &hci.rows, &hci.cols);
    info = ingest_hci(input, *out, options, hci);
  } else if (kind == "rig") {
    RigReport report;
    info = ingest_rig(input, args.positional()[2], *out, options, &report);
    std::cout << report.summary();
  } else if (kind == "grid") {
    info = ingest_grid(input, *out, options);
  } else {
    StanfordOptions stanford;
    if (auto u = args.value("--units")) stanford.metres_per_unit = parse_units(*u);
    if (auto d = args.value("--st-depth")) stanford.st_depth = parse_number(*d, "--st-depth");
    if (auto w = args.value("--st-half-width"))
      stanford.st_half_width = parse_number(*w, "--st-half-width");
    info = ingest_stanford(input, *out, stanford, options);
  }
  std::printf(
      "wrote %s: %dx%d views of %dx%d (%s, %s) from %s\n", out->c_str(), info.rows, info.cols,
      info.width, info.height, info.color_space == ColorSpace::Srgb ? "sRGB" : "linear",
      info.alpha == AlphaMode::Opaque ? "opaque" : "with alpha", info.provenance.source.c_str());
  return 0;
}

int run_info_lightfield(const std::vector<std::string>& argv) {
  const Args args(argv, {}, {});
  const std::string& dir = args.need(0, "a light field folder (lfedit info NAME.lf)");
  if (args.positional().size() > 1) {
    throw Error("unexpected argument '" + args.positional()[1] + "'");
  }
  const auto lf = LightField::open(dir);
  // A packed texture's header and index are read and checked against the manifest (no layer
  // is read): a corrupt texture.ktx2 is named here rather than at the first render.
  if (lf->packed())
    lf->read_packed_layers(
        {}, [](int, const std::vector<uint8_t>&) {}, false);
  std::cout << describe_lightfield(*lf);
  return 0;
}

std::vector<Command> ingest_commands() {
  return {
      {"ingest", run_ingest, "turn a capture into a light field (hci, grid, stanford, rig)",
       kIngestUsage},
      {"pack", run_pack, "tile and compress the views into NAME.lf/texture.ktx2", kPackUsage},
  };
}

}  // namespace lf
