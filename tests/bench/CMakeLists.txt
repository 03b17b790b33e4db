# Benchmarks: built with the tests, never run by CTest. `lfedit bench render` runs the same
# measurements from the installed program.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE lf_render_commands lf_warnings)
target_compile_definitions(bench_render PRIVATE LF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
