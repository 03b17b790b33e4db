# lf_cpu: the CPU reference evaluator, the oracle every other backend is tested against.
add_library(lf_cpu cpu_eval.cpp)
target_link_libraries(lf_cpu
  PUBLIC lf_analysis
  PRIVATE lf_cpu_private lf_base_private lf_warnings)

add_library(lf_cpu_private INTERFACE)
target_include_directories(lf_cpu_private INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_cpu_private INTERFACE lf_analysis_private)
