# lf_calib_solve: the Ceres bundle adjustment of the whole rig (solve_rig, lf/calib.hpp),
# synthetic rigs with known answers and the calib benchmark (bench_calib.hpp).
add_library(lf_calib_solve solve_rig.cpp synthetic_rig.cpp bench_calib.cpp)
target_link_libraries(lf_calib_solve
  PUBLIC lf_base
  PRIVATE Ceres::ceres lf_base_private lf_warnings)

# rig_cost.hpp (the cost functors), solve_rig_impl.hpp, synthetic_rig.hpp, bench_calib.hpp: for
# the tests and the bench command.
add_library(lf_calib_solve_private INTERFACE)
target_include_directories(lf_calib_solve_private INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
