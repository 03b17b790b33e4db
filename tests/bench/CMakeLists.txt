# Benchmarks: built with the tests, never run by CTest. `lfedit bench render` runs the same
# measurements from the installed program.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(bench_sources)
  add_executable(bench_render ${bench_sources})
  target_link_libraries(bench_render PRIVATE lf_render lf_warnings)
  target_compile_definitions(bench_render PRIVATE LF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
