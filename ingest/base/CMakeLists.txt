# lf_base: image I/O (OpenImageIO), geometry and the camera model, the parallel loop and
# terminal progress, the argument parser and the command table type, atomic-write helpers,
# gnuplot plots for the benchmarks.
add_library(lf_base image.cpp geometry.cpp camera.cpp parallel.cpp args.cpp files.cpp plot.cpp
  memory_budget.cpp json_errors.cpp)
target_include_directories(lf_base PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(lf_base
  PUBLIC glm::glm Threads::Threads
  PRIVATE lf_base_private OpenImageIO::OpenImageIO lf_warnings)

# parallel.hpp, args.hpp, files.hpp, plot.hpp, memory_budget.hpp: for the other lfedit libraries
# and the tests, not for users.
add_library(lf_base_private INTERFACE)
target_include_directories(lf_base_private INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
