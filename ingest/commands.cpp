// `lfedit ingest` and `lfedit info`: parse, call the library, print.
#include <cstdio>
#include <iostream>

#include "lf/cli.hpp"
#include "lf/error.hpp"
#include "lf/ingest.hpp"
#include "lf/lightfield.hpp"

namespace lf {

namespace {

constexpr const char* kIngestUsage =
    "usage: lfedit ingest hci DIR -o OUT.lf [--quiet]\n"
    "  hci   an HCI 4D light field benchmark scene (parameters.cfg, input_CamNNN.png)\n";

}  // namespace

int run_ingest(const std::vector<std::string>& argv) {
  const Args args(argv, {"-o", "--output"}, {"-q", "--quiet", "-h", "--help"});
  if (args.flag("-h") || args.flag("--help")) {
    std::cout << kIngestUsage;
    return 0;
  }
  const std::string& kind = args.need(0, "capture kind (lfedit ingest knows: hci)");
  if (kind != "hci") {
    throw Error("unknown capture kind '" + kind + "' (lfedit ingest knows: hci)");
  }
  const std::string& dir = args.need(1, "the HCI scene folder (lfedit ingest hci DIR -o OUT.lf)");
  if (args.positional().size() > 2) {
    throw Error("unexpected argument '" + args.positional()[2] + "'");
  }
  auto out = args.value("-o");
  if (!out) out = args.value("--output");
  if (!out) throw Error("missing option -o OUT.lf (where to write the light field)");

  IngestOptions options;
  options.quiet = args.flag("-q") || args.flag("--quiet");
  const LightFieldInfo info = ingest_hci(dir, *out, options);
  std::printf(
      "wrote %s: %dx%d views of %dx%d (%s, %s) from %s\n", out->c_str(), info.rows, info.cols,
      info.width, info.height, info.color_space == ColorSpace::Srgb ? "sRGB" : "linear",
      info.alpha == AlphaMode::Opaque ? "opaque" : "with alpha", info.provenance.source.c_str());
  return 0;
}

int run_info(const std::vector<std::string>& argv) {
  const Args args(argv, {}, {"-h", "--help"});
  if (args.flag("-h") || args.flag("--help")) {
    std::cout << "usage: lfedit info NAME.lf\n";
    return 0;
  }
  const std::string& dir = args.need(0, "a light field folder (lfedit info NAME.lf)");
  if (args.positional().size() > 1) {
    throw Error("unexpected argument '" + args.positional()[1] + "'");
  }
  std::cout << describe_lightfield(*LightField::open(dir));
  return 0;
}

}  // namespace lf
