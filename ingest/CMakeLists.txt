# lf_ingest: the light field model and directory format, image I/O, capture readers, synthetic
# captures, and the ingest/info commands.
file(GLOB lf_ingest_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER lf_ingest_sources EXCLUDE REGEX "main\\.cpp$")
add_library(lf_ingest ${lf_ingest_sources})
target_include_directories(lf_ingest
  PUBLIC ${PROJECT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_ingest
  PUBLIC glm::glm Threads::Threads
  PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json lf_warnings)
# libsquish (Debian libsquish-dev) ships no CMake config; it is one library, -lsquish, for the
# S3TC encoders of `lfedit pack`. stb_dxt is header-only.
target_link_libraries(lf_ingest PRIVATE squish)
# OpenCV: the perspective warps (and SVDs) of `lfedit ingest rig`'s rectification.
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)
target_link_libraries(lf_ingest PRIVATE opencv_core opencv_imgproc opencv_calib3d)
