# lf_calib_synth: a synthetic camera array with a known answer (truth, rendered checkerboard
# shots, scene shots), for calibration's tests and demo.
add_library(lf_calib_synth calib_synth.cpp)
target_include_directories(lf_calib_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_calib_synth PUBLIC lf_base PRIVATE lf_base_private lf_warnings)
