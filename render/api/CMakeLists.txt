# lf_render: what include/lf/render.hpp promises a library user, the backends behind it.
add_library(lf_render render.cpp)
target_link_libraries(lf_render
  PUBLIC lf_lang lf_analysis lf_cpu lf_gpu
  PRIVATE lf_warnings)
