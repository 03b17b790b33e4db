# lf_calib_board: checkerboard corners (OpenCV), per-camera intrinsics and board poses, and the
# rig's initial poses chained through shared shots: a CalibProblem ready for solve_rig.
add_library(lf_calib_board calib_board.cpp)
target_include_directories(lf_calib_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_calib_board
  PUBLIC lf_base
  PRIVATE lf_base_private opencv_core opencv_imgproc opencv_calib3d lf_warnings)
