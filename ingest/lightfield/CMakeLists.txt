# lf_lightfield: the light field model and sampling, the NAME.lf manifest and folder format,
# and synthetic captures with exact radiance. lf_texture is public: a manifest's "texture" object
# holds an lf::TextureLayout (lf/texture_layout.hpp).
add_library(lf_lightfield lightfield.cpp manifest.cpp synthetic.cpp)
target_link_libraries(lf_lightfield
  PUBLIC lf_base lf_texture
  PRIVATE lf_base_private OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json
          lf_warnings)
