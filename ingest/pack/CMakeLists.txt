# lf_pack: views tiled into array layers and S3TC-compressed (libsquish, stb_dxt) into
# NAME.lf/texture.ktx2, and the encoders' benchmark. libsquish (Debian libsquish-dev) ships no
# CMake config: it is one library, -lsquish. stb_dxt is header-only.
add_library(lf_pack encode.cpp pack.cpp)
target_link_libraries(lf_pack
  PUBLIC lf_lightfield lf_texture
  PRIVATE lf_readers lf_base_private squish lf_warnings)

# bench_pack.hpp: for the bench command.
add_library(lf_pack_private INTERFACE)
target_include_directories(lf_pack_private INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
