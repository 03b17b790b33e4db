# lf_calib_rig: a solved calibration moved into the rig frame, the ST plane and rectangle, the
# rectifying homographies, and RIG.json (schema in calib_rig.hpp and the README).
add_library(lf_calib_rig calib_rig.cpp)
target_include_directories(lf_calib_rig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_calib_rig PUBLIC lf_base PRIVATE opencv_core opencv_imgproc lf_warnings)
