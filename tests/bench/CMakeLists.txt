# Benchmarks: built with the tests, never run by CTest. `lfedit bench render` runs the same
# measurements from the installed program.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE lf_render_commands lf_warnings)
target_compile_definitions(bench_render PRIVATE LF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# What bounded passes cost: a GLSL program in its default passes against one pass, the direct
# path under a deadline against none (README, Measured figures).
add_executable(bench_passes bench_passes.cpp)
target_link_libraries(bench_passes PRIVATE lf_render lf_warnings)
