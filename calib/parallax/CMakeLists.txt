# lf_calib_parallax: plane + parallax calibration of camera arrays (lf/plane_parallax.hpp): the
# homography fit to a reference camera (DLT, Hartley normalization), the rank-1 factorization of
# the off-plane points' parallax, checkerboard input from images and the text report.
find_package(Eigen3 CONFIG REQUIRED)
add_library(lf_calib_parallax plane_parallax.cpp plane_parallax_detect.cpp)
target_include_directories(lf_calib_parallax PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(lf_calib_parallax
  PUBLIC lf_base
  PRIVATE Eigen3::Eigen opencv_core opencv_imgproc opencv_calib3d lf_warnings)
