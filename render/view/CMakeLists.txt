# lf_view_script: what of `lfedit view` needs no window, for tests: the --script actions and the
# camera controls (orbit, pan, dolly, steps).
# lf_view_commands: `lfedit view`, the live editor: a GLFW window with Dear ImGui controls over
# the GPU renderer, which draws on the window's OpenGL context (RenderOptions::window_context).
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

add_library(lf_view_script view_script.cpp view_camera.cpp)
target_include_directories(lf_view_script PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_view_script PUBLIC lf_base_private lf_render PRIVATE lf_base lf_warnings)

add_library(lf_view_commands view_command.cpp)
target_link_libraries(lf_view_commands
  PUBLIC lf_view_script lf_base_private
  PRIVATE lf_render lf_base glfw PkgConfig::IMGUI OpenGL::OpenGL lf_warnings)
