# lf_render: the compositing language (lexer, parser, checker, IR), the CPU reference evaluator,
# pruning and --explain, and the render/demo/bench commands. The lfedit program lives here
# because render is the top of the dependency graph. The GPU backend reaches OpenGL 4.5 core
# through EGL (a device display, else Mesa's surfaceless platform); GLVND's libOpenGL exports the
# core entry points, so no loader is needed.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
# glslang checks user GLSL when a scene loads, and generated shaders in tests (glsl_check.hpp).
find_package(glslang CONFIG REQUIRED)
file(GLOB lf_render_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER lf_render_sources EXCLUDE REGEX "main\\.cpp$")
add_library(lf_render ${lf_render_sources})
target_include_directories(lf_render
  PUBLIC ${PROJECT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_render
  PUBLIC lf_ingest
  PRIVATE lf_warnings OpenGL::OpenGL OpenGL::EGL)
target_link_libraries(lf_render
  PRIVATE glslang::glslang glslang::glslang-default-resource-limits)
# OpenCV only for the benchmark's CPU peer (an OpenCV shift-and-sum beside lfedit's refocus).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_link_libraries(lf_render PRIVATE opencv_core opencv_imgproc)

add_executable(lfedit main.cpp)
target_link_libraries(lfedit PRIVATE lf_render lf_ingest lf_warnings)
