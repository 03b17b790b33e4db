// The render command: parse options, call the library, report. No algorithm lives here.
#include <cstdio>
#include <iostream>

#include "lf/cli.hpp"
#include "lf/error.hpp"
#include "lf/render.hpp"

namespace lf {

namespace {

void check_output_name(const std::filesystem::path& out) {
  std::string ext = out.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" && ext != ".exr" && ext != ".tif" && ext != ".tiff")
    throw Error(out.string() + ": unsupported output format '" + ext +
                "': use .png (sRGB), .exr (linear) or .tif");
  auto parent = out.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw Error(out.string() + ": the folder " + parent.string() + " does not exist");
}

}  // namespace

int run_render(const std::vector<std::string>& argv) {
  Args args(argv, {"-o", "--size", "--set", "--backend"}, {"--explain", "--quiet"}, {"--set"});
  const std::string& scene_file = args.need(0, "a scene file (SCENE.lfs)");
  RenderOptions options;
  if (auto size = args.value("--size")) parse_size(*size, "--size", &options.width, &options.height);
  options.quiet = args.flag("--quiet");
  std::string backend = args.value("--backend").value_or("cpu");
  if (backend == "gpu")
    throw Error("--backend gpu: the GPU backend is not built yet; use --backend cpu");
  if (backend != "cpu") throw Error("--backend: expected cpu or gpu, got '" + backend + "'");
  auto out = args.value("-o");
  if (!out && !args.flag("--explain")) throw Error("missing -o OUT.png|OUT.exr");
  if (out) check_output_name(*out);

  Scene scene = parse_scene(scene_file);
  for (const auto& a : args.values("--set")) set_param_assignment(scene, a);
  SceneNeeds needs = analyze_scene(scene, options);
  if (args.flag("--explain")) std::cout << explain(scene, needs, options) << std::flush;
  if (!out) return 0;

  load_needed_views(needs, options.quiet);
  RenderStats stats;
  Image image = render_cpu(scene, needs, options, &stats);
  write_image(*out, image);
  if (!options.quiet)
    std::fprintf(stderr, "wrote %s (%dx%d, %.3f s, %lld rays)\n", out->c_str(), options.width,
                 options.height, stats.seconds, stats.rays);
  return 0;
}

}  // namespace lf
