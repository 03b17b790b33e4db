# lfedit: an executable only, the command table of every library's commands.
add_executable(lfedit main.cpp)
target_link_libraries(lfedit PRIVATE lf_base lf_ingest_commands lf_render_commands lf_calib_commands
  lf_warnings)
