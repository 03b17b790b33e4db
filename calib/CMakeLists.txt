# The calibration side of lfedit: checkerboard shots of a camera array -> RIG.json. One library
# per folder, sources listed by name:
#
#   solve     lf_calib_solve     the Ceres bundle adjustment of the whole rig (lf/calib.hpp)
#   parallax  lf_calib_parallax  plane + parallax calibration to a reference plane
#                                (lf/plane_parallax.hpp)
#   synth     lf_calib_synth     a synthetic rig with a known answer: rendered shots (tests, demo)
#   board     lf_calib_board     checkerboard detection, the initial guess (a CalibProblem)
#   rig       lf_calib_rig       the rig frame, ST plane, homographies, RIG.json
#   commands  lf_calib_commands  `lfedit calib`, `lfedit bench calib`
#
# Nothing in render/ depends on these; only the lfedit executable links the calib commands.
find_package(Ceres CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)

add_subdirectory(solve)
add_subdirectory(parallax)
add_subdirectory(synth)
add_subdirectory(board)
add_subdirectory(rig)
add_subdirectory(commands)
