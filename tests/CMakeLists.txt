# GoogleTest suites, one executable per side (tests/ingest, tests/render), each test registered
# with CTest. A suite links the public libraries, as a user would, plus the private-header
# targets of the modules it tests. Tests that read ../shared/data skip with a message where it
# is absent. Benchmarks live in tests/bench/ and are not run by CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

# Every suite is registered with CTest test by test, labelled by its executable (ctest -L), and
# listed in tests/suites.txt with the environment its tests run in: .ci/suites runs each
# executable once per shard instead of once per test, which spares the ~280 shared libraries'
# start-up of every test (most of a sanitized test's time).
set(LF_TEST_ENVIRONMENT "LFEDIT_THREADS=2")
# The sanitizer tree (issue 22): every test process gets tests/sanitize/keep_modules.cpp preloaded,
# a dlclose that keeps libraries mapped, so that LeakSanitizer names the library of each leak at
# exit even after Mesa has unloaded its driver, and tests/fuzz/lsan.supp can suppress by library
# name alone. It is built without the sanitizers (it loads before their runtime starts): the
# directory-wide compile and link options are replaced, not added to.
if(LF_SANITIZE)
  add_library(lf_keep_modules SHARED sanitize/keep_modules.cpp)
  set_target_properties(lf_keep_modules PROPERTIES COMPILE_OPTIONS "-O2" LINK_OPTIONS ""
    UNITY_BUILD OFF LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set(LF_KEEP_MODULES ${CMAKE_CURRENT_BINARY_DIR}/liblf_keep_modules.so)
  list(APPEND LF_TEST_ENVIRONMENT "LD_PRELOAD=${LF_KEEP_MODULES}")
endif()
function(lf_test_suite suite)
  gtest_discover_tests(${suite} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "${LF_TEST_ENVIRONMENT}" LABELS ${suite})
  set_property(GLOBAL APPEND PROPERTY LF_TEST_SUITES ${suite})
endfunction()

add_library(lf_test_support STATIC support/test_support.cpp)
target_include_directories(lf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(lf_test_support PUBLIC lf_base GTest::gtest PRIVATE lf_warnings)
target_compile_definitions(lf_test_support PUBLIC
  LF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LF_BINARY_DIR="${PROJECT_BINARY_DIR}"
  LFEDIT_EXE="$<TARGET_FILE:lfedit>")

add_executable(test_ingest
  ingest/camera_test.cpp ingest/cli_test.cpp ingest/geometry_test.cpp ingest/grid_names_test.cpp
  ingest/hci_test.cpp ingest/image_test.cpp
  ingest/ktx2_test.cpp ingest/lightfield_test.cpp ingest/manifest_test.cpp ingest/pack_test.cpp
  ingest/parallel_test.cpp ingest/reader_guard_test.cpp ingest/readers_test.cpp
  ingest/rig_undistort_test.cpp ingest/synthetic_test.cpp
  ingest/texture_layout_test.cpp ingest/memory_budget_test.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)
target_link_libraries(test_ingest PRIVATE
  opencv_core opencv_imgproc opencv_calib3d lf_readers lf_pack lf_texture lf_base_private lf_pack_private
  lf_test_support GTest::gtest_main lf_warnings)

add_executable(test_render
  render/lang_syntax_test.cpp render/lang_check_test.cpp render/lang_errors_test.cpp
  render/glsl_check_test.cpp render/ir_test.cpp
  render/eval_geometry_test.cpp render/eval_operators_test.cpp render/eval_pruning_test.cpp
  render/eval_stability_test.cpp render/editing_lut_test.cpp
  render/gpu_platform_test.cpp render/gpu_render_test.cpp render/gpu_s3tc_test.cpp
  render/gpu_packed_test.cpp render/packed_reads_test.cpp render/gpu_direct_test.cpp
  render/gpu_stream_upload_test.cpp
  render/e2e_cli_test.cpp render/e2e_hci_test.cpp render/render_timeout_test.cpp
  render/camera_test.cpp)
target_link_libraries(test_render PRIVATE
  lf_render lf_readers lf_pack
  lf_lang_private lf_analysis_private lf_cpu_private lf_glsl lf_glsl_private lf_gpu_private
  lf_base_private lf_test_support GTest::gtest_main lf_warnings)

# Deformation and refocus shown on synthetic light fields with known answers: twists that undo
# each other, synthetic-aperture focus sweeps, a disk aperture's convergence with its samples.
add_executable(test_editing render/editing_test.cpp)
target_include_directories(test_editing PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/render)
target_link_libraries(test_editing PRIVATE lf_render lf_analysis_private lf_test_support GTest::gtest_main lf_warnings)
lf_test_suite(test_editing)

# The render benchmark's peers (render/commands/bench_taps.cpp): the OpenCV shift-and-sum's
# homography against the renderer's rays, its image against render_cpu, the tap-limit program.
add_executable(test_bench_shift render/bench_shift_test.cpp)
target_link_libraries(test_bench_shift PRIVATE
  lf_render_commands lf_render lf_analysis_private lf_test_support GTest::gtest_main lf_warnings)
lf_test_suite(test_bench_shift)

# The calibration solver: links Ceres for the cost functors' Jacobian test, OpenCV to compare
# with calibrateCamera.
find_package(Ceres CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
add_executable(test_calib_solve calib/solve_test.cpp)
target_link_libraries(test_calib_solve PRIVATE
  lf_calib_solve lf_calib_solve_private Ceres::ceres opencv_core opencv_calib3d
  GTest::gtest_main lf_warnings)
lf_test_suite(test_calib_solve)

# The calibration pipeline: synthetic shots, detection, the rig frame, RIG.json, `lfedit calib`.
add_executable(test_calib
  calib/calib_synth_test.cpp calib/calib_board_test.cpp calib/calib_rig_test.cpp
  calib/calib_cli_test.cpp)
target_link_libraries(test_calib PRIVATE
  lf_calib_synth lf_calib_board lf_calib_rig lf_calib_solve lf_readers lf_base_private
  opencv_core opencv_calib3d lf_test_support GTest::gtest_main lf_warnings)

foreach(suite test_ingest test_render test_calib)
  add_dependencies(${suite} lfedit)
  lf_test_suite(${suite})
endforeach()

# Plane + parallax calibration (calib/parallax/) and `lfedit calib --plane-parallax`.
add_executable(test_calib_parallax calib/parallax_test.cpp)
target_link_libraries(test_calib_parallax PRIVATE
  lf_calib_parallax lf_test_support GTest::gtest_main lf_warnings)
add_dependencies(test_calib_parallax lfedit)
lf_test_suite(test_calib_parallax)

# Matting evaluation: the synthetic problems (matting/synth/), difference keying and
# triangulation (matting/keying/), the error measures (matting/metrics/).
add_executable(test_matting_eval
  matting/matting_synth_test.cpp matting/matting_keying_test.cpp matting/matting_metrics_test.cpp)
target_link_libraries(test_matting_eval PRIVATE
  lf_matting_synth lf_matting_keying lf_matting_metrics lf_test_support GTest::gtest_main
  lf_warnings)
lf_test_suite(test_matting_eval)

# Acceptance of the matting methods on the standard composites, with OpenCV's infoFlow as the
# peer (tests/matting/quality_test.cpp).
add_executable(test_matting_quality matting/quality_test.cpp)
target_link_libraries(test_matting_quality PRIVATE
  lf_matting_bench lf_matting_synth lf_matting_keying lf_matting_bayes lf_matting_metrics
  lf_test_support GTest::gtest_main lf_warnings)
add_dependencies(test_matting_quality lfedit)
lf_test_suite(test_matting_quality)

# Known-background Bayesian matting (matting/bayes/): synthetic composites with known answers,
# the GT mattes of ../shared/data/alphamatting_gt where present, the numerical edge cases.
add_executable(test_matting_bayes matting/bayes_test.cpp)
target_link_libraries(test_matting_bayes PRIVATE lf_matting_bayes lf_matting_synth GTest::gtest_main
  lf_warnings)
target_compile_definitions(test_matting_bayes PRIVATE LF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_matting_bayes PRIVATE ${PROJECT_SOURCE_DIR}/matting/bayes)
lf_test_suite(test_matting_bayes)

# The array mode: the other cameras' evidence (matting/bayes/bayes_array.cpp) on the synthetic
# array with a real hole and a plate-coloured patch (matting/synth/matting_array.cpp).
add_executable(test_matting_array matting/array_test.cpp)
target_link_libraries(test_matting_array PRIVATE lf_matting_bayes lf_matting_synth
  GTest::gtest_main lf_warnings)
target_compile_definitions(test_matting_array PRIVATE LF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lf_test_suite(test_matting_array)

if(LF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(LF_FUZZ)
  add_subdirectory(fuzz)
endif()

# The matting core and `lfedit matte`.
add_executable(test_matting matting/matting_core_test.cpp matting/matting_cli_test.cpp)
target_link_libraries(test_matting PRIVATE
  lf_matting_core lf_matting_synth lf_lightfield lf_base_private lf_test_support
  nlohmann_json::nlohmann_json GTest::gtest_main lf_warnings)
add_dependencies(test_matting lfedit)
lf_test_suite(test_matting)

# Ray tables (render/lut/): the sphere trace against Snell's law, the table against the trace,
# the .lut file and its refusals, `lfedit lut sphere`.
add_executable(test_lut render/lut_test.cpp)
target_link_libraries(test_lut PRIVATE lf_lut lf_test_support GTest::gtest_main lf_warnings)
add_dependencies(test_lut lfedit)
lf_test_suite(test_lut)

# The paper's figures as scenes (render/examples/, render/app/demo_figures.cpp): every figure on
# both backends, what each shows, and `lfedit demo OUTDIR --figure NAME`.
add_executable(test_figures test_figures.cpp)
target_link_libraries(test_figures PRIVATE
  lf_demo_figures lf_render lf_test_support GTest::gtest_main lf_warnings)
add_dependencies(test_figures lfedit)
lf_test_suite(test_figures)

# Nothing lost (issue 13): lfedit's writers killed with SIGKILL at moments over their run (pack
# at 20, ingest --force, matte --force, calib --force), the old or the new output left whole and
# no temporary inside it; stale temporaries removed by the next run; --force refusals.
add_executable(test_nothing_lost ingest/nothing_lost_test.cpp)
target_link_libraries(test_nothing_lost PRIVATE
  lf_render lf_readers lf_pack lf_base_private lf_matting_synth lf_calib_synth
  nlohmann_json::nlohmann_json
  lf_test_support GTest::gtest_main lf_warnings)
add_dependencies(test_nothing_lost lfedit)
lf_test_suite(test_nothing_lost)

# The bad-input corpus (issue 13): each case breaks one synthetic input, runs lfedit on it as a
# child process and checks the exit, the error line, that nothing is left behind, the time and
# the peak memory (tests/README.md lists the cases and their messages).
add_executable(test_bad_input bad_input/bad_input_test.cpp bad_input/bad_input_fixtures.cpp)
target_link_libraries(test_bad_input PRIVATE
  lf_pack lf_lightfield OpenImageIO::OpenImageIO lf_test_support GTest::gtest_main lf_warnings)
add_dependencies(test_bad_input lfedit)
lf_test_suite(test_bad_input)

# `lfedit view` (render/view/): its --script parser, and the window driven by scripts under Xvfb
# (xvfb-run; skipped where it is not installed) against `lfedit render`.
add_executable(test_view render/view_test.cpp)
target_link_libraries(test_view PRIVATE
  lf_view_script lf_lightfield lf_test_support GTest::gtest_main lf_warnings)
add_dependencies(test_view lfedit)
lf_test_suite(test_view)

# The sanitized runs' leak settings (issue 22): lf_leak_probe renders on the GPU and loses four
# blocks of its own; test_sanitizer runs it under this tree's settings and asserts that exactly
# those four are reported, so the suppressions cannot grow into hiding lfedit's leaks.
if(LF_SANITIZE)
  add_executable(lf_leak_probe sanitize/leak_probe.cpp)
  target_include_directories(lf_leak_probe PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/render)
  target_link_libraries(lf_leak_probe PRIVATE lf_render lf_lightfield lf_test_support GTest::gtest lf_warnings)
  add_executable(test_sanitizer sanitize/sanitizer_test.cpp)
  target_link_libraries(test_sanitizer PRIVATE GTest::gtest_main lf_warnings)
  target_compile_definitions(test_sanitizer PRIVATE
    LF_LEAK_PROBE="$<TARGET_FILE:lf_leak_probe>" LF_KEEP_MODULES="${LF_KEEP_MODULES}"
    LF_LSAN_SUPPRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/lsan.supp")
  add_dependencies(test_sanitizer lf_leak_probe lf_keep_modules)
  lf_test_suite(test_sanitizer)
endif()

# One line per suite: the executable, then the environment (.ci/suites runs them from here, the
# folder CTest runs them from).
get_property(lf_suites GLOBAL PROPERTY LF_TEST_SUITES)
string(REPLACE ";" " " lf_suite_env "${LF_TEST_ENVIRONMENT}")
set(lf_suite_lines "")
foreach(suite IN LISTS lf_suites)
  string(APPEND lf_suite_lines "$<TARGET_FILE:${suite}> ${lf_suite_env}\n")
endforeach()
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/suites.txt CONTENT "${lf_suite_lines}")
