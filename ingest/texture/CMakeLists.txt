# lf_texture: the one texture layout (formats, planner, addressing), the KTX 2.0 container
# (BC1/BC3/RGBA8 2D arrays) and the CPU S3TC decoder.
add_library(lf_texture texture_layout.cpp ktx2.cpp)
target_link_libraries(lf_texture
  PUBLIC lf_base
  PRIVATE lf_base_private lf_warnings)
