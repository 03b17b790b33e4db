// The render entry points: the backend choice, and parse + analyze + load + render in one call.
#include "lf/render.hpp"

namespace lf {

Image render(const Scene& scene, const SceneNeeds& needs, const RenderOptions& options,
             RenderStats* stats) {
  if (options.backend == Backend::Cpu) return render_cpu(scene, needs, options, stats);
  GpuRenderer gpu(scene, needs, options, stats);
  return gpu.draw(stats);
}

Image render_scene_file(const std::filesystem::path& scene_file, const RenderOptions& options,
                        const std::vector<std::string>& assignments, RenderStats* stats) {
  Scene scene = parse_scene(scene_file);
  for (const auto& a : assignments) set_param_assignment(scene, a);
  SceneNeeds needs = analyze_scene(scene, options);
  load_needed_views(needs, options.quiet);
  return render(scene, needs, options, stats);
}

Image render_scene_text(const std::string& text, const std::filesystem::path& file,
                        const LightFieldMap& in_memory, const RenderOptions& options,
                        RenderStats* stats) {
  Scene scene = parse_scene_text(text, file);
  SceneNeeds needs = analyze_scene(scene, options, &in_memory);
  load_needed_views(needs, options.quiet);
  return render(scene, needs, options, stats);
}

}  // namespace lf
