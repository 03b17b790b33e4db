// `lfedit render` and `lfedit info`: parse options, call the library, report. No algorithm
// lives here.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <system_error>

#include "args.hpp"
#include "files.hpp"
#include "gpu_context.hpp"
#include "ingest_commands.hpp"
#include "lf/error.hpp"
#include "lf/render.hpp"
#include "render_commands.hpp"

namespace lf {

namespace {

void check_output_name(const std::filesystem::path& out) {
  std::string ext = out.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" && ext != ".exr" && ext != ".tif" && ext != ".tiff")
    throw Error(out.string() + ": unsupported output format '" + ext +
                "': use .png (sRGB), .exr (linear) or .tif");
  auto parent = out.parent_path();
  std::error_code ec;
  if (!parent.empty() && std::filesystem::exists(parent, ec) &&
      !std::filesystem::is_directory(parent, ec))
    throw Error(out.string() + ": " + parent.string() + " is a file, not a folder");
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw Error(out.string() + ": the folder " + parent.string() + " does not exist");
  if (std::filesystem::is_directory(out, ec))
    throw Error(out.string() + ": is a folder; -o names the image file to write");
}

// The default of --timeout: long enough for any render the benchmarks make (the largest take
// minutes on the CPU), short enough that a scripted render whose GLSL body never ends stops.
constexpr double kDefaultTimeoutSeconds = 600.0;

// The temporaries this process made beside `out` (detail::temp_sibling names them
// ".NAME.tmp-PID-N.EXT"), removed by the watchdog before it ends the process. The image is
// written after the render, so there are none while a pass runs; this keeps it so if that
// changes.
void remove_own_temporaries(const std::filesystem::path& out) {
  std::error_code ec;
  const auto parent = out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) about "." + std::string.
  std::string prefix(1, '.');
  prefix += out.stem().string();
  prefix += ".tmp-";
  prefix += std::to_string(long(::getpid()));
  prefix += "-";
  for (const auto& e : std::filesystem::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) std::filesystem::remove(e.path(), ec);
  }
}

constexpr const char* kRenderUsage =
    "usage: lfedit render SCENE.lfs -o OUT.png|OUT.exr|OUT.tif [--size WxH] [--set NAME=VALUE]...\n"
    "                     [--backend gpu|cpu] [--explain] [--max-layers N] [--repeat N]\n"
    "                     [--timeout SECONDS] [--lens-samples N] [--quiet]\n"
    "  renders the scene's render expression (the language: render/lang/LANGUAGE.md).\n"
    "  --size WxH        output size in pixels (default 512x512)\n"
    "  --set NAME=VALUE  overrides a param (repeatable; checked against its range)\n"
    "  --backend         gpu (default: one fragment program, OpenGL 4.5 through EGL) or cpu\n"
    "                    (the reference evaluator)\n"
    "  --explain         print what the scene reads (light fields, views, channels, the bytes\n"
    "                    read from each file) and, on the GPU, the device, uploads, operators,\n"
    "                    shader and draws; without -o nothing is rendered on the CPU backend,\n"
    "                    and the bytes are those a render would read\n"
    "  --max-layers N    GPU: at most N array layers per light field (views tile beyond it)\n"
    "  --repeat N        draw N more frames and print 'draw_ms median=M min=m' last\n"
    "  --lens-samples N  a preview: each sum over at most N of its lens's samples, spread over\n"
    "                    the lens (lfedit view draws 8 while the user drags); fewer views read\n"
    "  --timeout S       stop with an error when a frame (the first with start-up) takes more\n"
    "                    than S seconds, e.g. a GLSL body that loops without end (default 600;\n"
    "                    0: no limit). Checked between passes; a pass that never returns ends\n"
    "                    the program (exit code 1) a short grace after the deadline\n";

constexpr const char* kInfoUsage =
    "usage: lfedit info NAME.lf [--gpu]\n"
    "       lfedit info --gpu\n"
    "  describes a light field: grid, views, planes, colour, alpha, provenance, texture.\n"
    "  --gpu  also describe the GPU lfedit renders on (renderer, OpenGL version, how it was\n"
    "         reached, limits, memory)\n";

constexpr const char* kBenchUsage =
    "usage: lfedit bench render [--quick] [--backend cpu|gpu|both] [--hci DIR] [--csv FILE]\n"
    "                           [--no-paper-sizes] [--no-scale] [--scale-only]\n"
    "                           [--scale-size GRIDxRES] [--quiet]\n"
    "       lfedit bench pack [--hci DIR] [--csv FILE] [--plot FILE.png] [--size N] [--quiet]\n"
    "       lfedit bench pack --make-capture OUT.lf [--grid 27x27] [--view-size 960x640]\n"
    "       lfedit bench lut [--sizes N,N,NPOSxNSLOPE,...] [--size WxH] [--quiet]\n"
    "  render: ms per frame against PSNR on both backends side by side, and with --hci an\n"
    "          OpenCV shift-and-sum of the scene beside lfedit's refocus. Last (not with\n"
    "          --quick or --no-scale) the 32x32x1024² capture ingested, packed and rendered,\n"
    "          each step's seconds and peak resident memory (several minutes, ~2 GB of disk);\n"
    "          --scale-only runs that table alone, --scale-size 8x256 a smaller capture.\n"
    "  pack:   every block encoder's RGB/alpha PSNR against Mpix/s; with --hci also what\n"
    "          packing adds to a rendered refocus. --make-capture writes a synthetic opaque\n"
    "          capture (views rendered as written) to time `lfedit pack` on.\n"
    "  lut:    ray tables (lfedit lut sphere) against the direct trace through the sphere: per\n"
    "          resolution the table's MB, build s, lookup ms and image PSNR (refraction, index\n"
    "          1, reflection). --sizes: the resolutions (N for N,N; AxB for positions A, slopes\n"
    "          B); --size: the image (default 256x256).\n";

}  // namespace

int run_render(const std::vector<std::string>& argv) {
  Args args(argv,
            {"-o", "--size", "--set", "--backend", "--max-layers", "--repeat", "--timeout",
             "--lens-samples"},
            {"--explain"}, {"--set"});
  const std::string& scene_file = args.need(0, "a scene file (SCENE.lfs)");
  RenderOptions options;
  if (auto size = args.value("--size"))
    parse_size(*size, "--size", &options.width, &options.height);
  options.quiet = args.flag("--quiet");
  std::string backend = args.value("--backend").value_or("gpu");
  if (backend != "cpu" && backend != "gpu")
    throw Error("--backend: expected cpu or gpu, got '" + backend + "'");
  options.backend = backend == "cpu" ? Backend::Cpu : Backend::Gpu;
  if (auto m = args.value("--max-layers"))
    options.max_layers = parse_positive_int(*m, "--max-layers");
  if (auto n = args.value("--lens-samples"))
    options.lens_limit = parse_positive_int(*n, "--lens-samples");
  int repeat = 0;
  if (auto r = args.value("--repeat")) repeat = parse_positive_int(*r, "--repeat");
  options.timeout_seconds = kDefaultTimeoutSeconds;
  if (auto t = args.value("--timeout")) {
    options.timeout_seconds = parse_number(*t, "--timeout");
    if (options.timeout_seconds < 0.0)
      throw Error("--timeout: expected seconds, 0 or more (0: no limit), got '" + *t + "'");
  }
  auto out = args.value("-o");
  if (!out && !args.flag("--explain") && !repeat) throw Error("missing -o OUT.png|OUT.exr");
  if (out) check_output_name(*out);
  // A pass still running after the deadline and its grace (a GLSL body that loops without end
  // blocks inside the driver) cannot be unwound: say so as main() would and end the process.
  options.on_hang = [out](const std::string& message) {
    std::fprintf(stderr, "lfedit render: %s\n", message.c_str());
    std::fflush(stderr);
    if (out) remove_own_temporaries(*out);
    ::_exit(1);
  };

  Scene scene = parse_scene(scene_file);
  for (const auto& a : args.values("--set")) set_param_assignment(scene, a);
  SceneNeeds needs = analyze_scene(scene, options);
  // Without -o the CPU backend renders nothing: --explain says what a render would read. Otherwise
  // it comes after the render and gives the bytes read.
  if (!out && !repeat && options.backend == Backend::Cpu) {
    if (args.flag("--explain")) std::cout << explain(scene, needs, options) << std::flush;
    return 0;
  }

  load_needed_views(needs, options.quiet);
  RenderStats stats;
  Image image;
  if (options.backend == Backend::Cpu) {
    image = render_cpu(scene, needs, options, &stats);
    if (args.flag("--explain"))
      std::cout << explain(scene, needs, options, /*rendered=*/true) << std::flush;
    for (int k = 0; k < repeat; ++k) {
      RenderStats again;
      render_cpu(scene, needs, options, &again);
      stats.draw_ms.push_back(again.seconds * 1000.0);
    }
  } else {
    GpuRenderer gpu(scene, needs, options, &stats);
    if (out || repeat) image = gpu.draw(&stats);  // the first frame is also the warm-up
    if (args.flag("--explain"))
      std::cout << explain(scene, needs, options, /*rendered=*/true) << gpu.explain() << std::flush;
    stats.draw_ms.clear();
    for (int k = 0; k < repeat; ++k) gpu.draw(&stats);
  }
  if (out) {
    detail::remove_stale_temporaries(*out);  // what a killed render left beside OUT
    write_image(*out, image);
    if (!options.quiet)
      std::fprintf(stderr, "wrote %s (%dx%d, %s backend)\n", out->c_str(), options.width,
                   options.height, backend.c_str());
  }
  if (repeat) {
    std::vector<double> ms = stats.draw_ms;
    std::sort(ms.begin(), ms.end());
    if (options.backend == Backend::Gpu)
      std::printf("startup_ms context=%.1f upload=%.1f compile=%.1f passes=%d\n", stats.context_ms,
                  stats.upload_ms, stats.compile_ms, stats.passes);
    std::printf("draw_ms median=%.3f min=%.3f\n", ms[ms.size() / 2], ms.front());
  }
  return 0;
}

int run_info(const std::vector<std::string>& argv) {
  const Args args(argv, {}, {"--gpu"});
  if (!args.flag("--gpu")) return run_info_lightfield(argv);
  if (!args.positional().empty()) {
    if (const int code = run_info_lightfield(args.positional()); code != 0) return code;
    std::cout << "\n";
  }
  // No GPU is an error here (the lf::Error says what each EGL platform answered), unlike in
  // gpu_description(), whose callers describe a render that may run on the CPU.
  std::cout << gpu::Context::create()->info().describe();
  return 0;
}

std::vector<Command> render_commands() {
  return {
      {"info", run_info, "describe a light field or the GPU: info NAME.lf, info --gpu", kInfoUsage},
      {"render", run_render, "render a scene: render SCENE.lfs -o OUT.png --size WxH",
       kRenderUsage},
      {"lut", run_lut, "trace a ray table through a sphere: lut sphere --center ... -o T.lut",
       kLutUsageText},
      {"bench", run_bench, "measure error against run time: bench render|pack|lut|calib|matte",
       kBenchUsage},
  };
}

}  // namespace lf
