# lf_matting_synth: matting problems with a known answer (ground-truth alpha × procedural
# foreground over photographs, noise, 8-bit; a synthetic camera array in front of a studio wall
# with its clean plates), for the matting tests, the bench and the demo.
add_library(lf_matting_synth matting_synth.cpp matting_capture.cpp matting_array.cpp)
target_include_directories(lf_matting_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_matting_synth PUBLIC lf_base lf_lightfield
  PRIVATE nlohmann_json::nlohmann_json lf_warnings)
