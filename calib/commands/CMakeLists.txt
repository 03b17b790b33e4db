# lf_calib_commands: `lfedit calib` (and --plane-parallax) and `lfedit bench calib`, for the
# program's table.
add_library(lf_calib_commands calib_commands.cpp)
target_include_directories(lf_calib_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_calib_commands
  PUBLIC lf_base_private lf_calib_rig
  PRIVATE lf_calib_board lf_calib_solve lf_calib_solve_private lf_calib_parallax lf_base
          lf_warnings)
