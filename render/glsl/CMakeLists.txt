# lf_glsl: one fragment program for a scene's render expression, assembled from sections.
add_library(lf_glsl glsl_gen.cpp)
target_link_libraries(lf_glsl
  PUBLIC lf_analysis lf_texture
  PRIVATE lf_glsl_private lf_gpu_private lf_warnings)

add_library(lf_glsl_private INTERFACE)
target_include_directories(lf_glsl_private INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_glsl_private INTERFACE lf_analysis_private)
