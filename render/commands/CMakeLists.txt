# lf_render_commands: `info`, `render`, `lut` and `bench` (the OpenCV shift-and-sum is the
# benchmark's CPU peer; its tap-limit program draws through lf_gpu), for the program's table.
add_library(lf_render_commands render_command.cpp bench.cpp bench_taps.cpp bench_scale.cpp
  lut_command.cpp
  bench_lut.cpp)
target_include_directories(lf_render_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_render_commands
  PUBLIC lf_base_private
  PRIVATE lf_lut lf_render lf_ingest_commands lf_pack lf_readers lf_gpu_private lf_cpu_private
          lf_glsl lf_glsl_private
          lf_gpu OpenGL::OpenGL opencv_core opencv_imgproc lf_warnings)
