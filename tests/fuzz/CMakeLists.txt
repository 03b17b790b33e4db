# libFuzzer targets, one per parser of outside input (README.md here). Built with LF_FUZZ=ON
# (clang; the top-level CMakeLists.txt gives every library -fsanitize=fuzzer-no-link); each
# target links libFuzzer's driver with -fsanitize=fuzzer. Usually together with LF_SANITIZE=ON.
add_library(lf_fuzz_support STATIC fuzz_support.cpp)
target_include_directories(lf_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lf_fuzz_support PUBLIC lf_base PRIVATE lf_lightfield lf_warnings)

set(lf_fuzz_targets)
function(lf_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE lf_fuzz_support ${ARGN} lf_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set(lf_fuzz_targets ${lf_fuzz_targets} ${name} PARENT_SCOPE)
endfunction()

lf_fuzz_target(fuzz_scene lf_lang)
lf_fuzz_target(fuzz_manifest lf_lightfield)
lf_fuzz_target(fuzz_grid lf_readers)
lf_fuzz_target(fuzz_rig lf_readers)
lf_fuzz_target(fuzz_hci lf_readers)
lf_fuzz_target(fuzz_pfm lf_base)
lf_fuzz_target(fuzz_ktx2 lf_texture)
lf_fuzz_target(fuzz_lut lf_lut)
lf_fuzz_target(fuzz_image lf_base)

# Every target at once: cmake --build BUILD --target lf_fuzz
add_custom_target(lf_fuzz DEPENDS ${lf_fuzz_targets})

# The seed generator (not a fuzzer): writes the KTX2, LUT, PFM, image and manifest seeds with
# lfedit's own writers (tests/fuzz/README.md, "Seeds").
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE lf_pack lf_lightfield lf_texture lf_lut lf_base lf_warnings)
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
