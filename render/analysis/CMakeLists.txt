# lf_analysis: lowering of the bound IR for evaluation (field programs, lens samples), what a
# scene needs before anything is read (pruning), the --explain report, and the render's deadline
# and watchdog (--timeout).
add_library(lf_analysis lowering.cpp needs.cpp render_deadline.cpp view_geometry.cpp)
target_link_libraries(lf_analysis
  PUBLIC lf_lang lf_lightfield lf_lut
  PRIVATE lf_analysis_private lf_lang_private lf_base_private lf_warnings)

add_library(lf_analysis_private INTERFACE)
target_include_directories(lf_analysis_private INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_analysis_private INTERFACE lf_lang_private)
