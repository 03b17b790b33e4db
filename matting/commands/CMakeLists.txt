# lf_matting_commands: `lfedit matte` (folders of images and plates -> folders of mattes), for the
# program's table and the demo.
add_library(lf_matting_commands matting_commands.cpp)
target_include_directories(lf_matting_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_matting_commands
  PUBLIC lf_base_private lf_matting_core
  PRIVATE lf_matting_bayes lf_matting_keying lf_readers lf_base nlohmann_json::nlohmann_json lf_warnings)
