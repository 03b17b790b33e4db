# lf_lut: 4D ray-to-ray tables (include/lf/raytable.hpp): lookup, the sphere tracer that builds
# them, and the .lut file.
add_library(lf_lut lut_sample.cpp lut_trace.cpp lut_file.cpp)
target_link_libraries(lf_lut
  PUBLIC lf_base
  PRIVATE lf_base_private lf_warnings)
