# lf_ingest_commands: `ingest`, `pack`, `bench pack` and `info NAME.lf`, for the program's table.
add_library(lf_ingest_commands ingest_commands.cpp)
target_include_directories(lf_ingest_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_ingest_commands
  PUBLIC lf_base_private
  PRIVATE lf_readers lf_pack lf_pack_private lf_warnings)
