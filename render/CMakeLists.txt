# The render side of lfedit: one library per folder, sources listed by name. Folder-private
# headers reach other libraries and tests through INTERFACE targets lf_<name>_private.
#
#   lut       lf_lut       4D ray-to-ray tables (lut()): lookup, the sphere tracer, the .lut file
#   lang      lf_lang      lexer, parser, syntax tree, diagnostics, checker, the typed IR (its
#                          accessors, visitor, mutator, operator facts, folding and the one warp
#                          push-down), glslang checks of GLSL (user bodies when a scene loads,
#                          whole programs), the language reference (LANGUAGE.md)
#   analysis  lf_analysis  evaluation of numbers, planes, transforms and lenses, field programs
#                          from the lowered tree, what a scene needs (pruning), --explain
#   cpu       lf_cpu       the reference evaluator
#   glsl      lf_glsl      fragment program generation
#   gpu       lf_gpu       EGL/GL platform layer, array textures, the GPU renderer
#   api       lf_render    the render entry points of include/lf/render.hpp (backend choice)
#   commands  lf_render_commands  `info`, `render`, `demo`, `bench`
#   view      lf_view_commands    `view`: the live editor (GLFW, Dear ImGui) on the GPU renderer
#   app       lfedit       the program: the command table and main()
#
# lf_render depends on the ingest libraries (it reads what they write) and on nothing of
# calibration or matting; only the lfedit executable links every library.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glslang CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)

add_subdirectory(lut)
add_subdirectory(lang)
add_subdirectory(analysis)
add_subdirectory(cpu)
add_subdirectory(glsl)
add_subdirectory(gpu)
add_subdirectory(api)
add_subdirectory(commands)
add_subdirectory(view)
add_subdirectory(app)
