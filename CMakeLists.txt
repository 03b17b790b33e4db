cmake_minimum_required(VERSION 3.25)
project(lfedit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LF_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(LF_BUILD_TESTS "Build the test suites and benchmarks" ON)
option(LF_BUILD_BENCH "Build the benchmarks with the tests (never run by CTest)" ON)
option(LF_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LF_FUZZ "Build the libFuzzer targets of tests/fuzz/ (clang only)" OFF)

# Sanitizers apply to every target of the tree, libraries, tests and the program alike. Debian's
# glslang is built without RTTI, so UBSan's vptr check cannot link against it: -fno-sanitize=vptr.
# -O1 and line tables only keep the build and the runs cheap while reports still name file:line.
if(LF_SANITIZE)
  set(lf_sanitize_flags -fsanitize=address,undefined -fno-sanitize=vptr
      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_compile_options(${lf_sanitize_flags} -O1 -gline-tables-only)
  add_link_options(${lf_sanitize_flags})
endif()
# Fuzzing: every library gets libFuzzer's coverage instrumentation; only the fuzz targets link the
# libFuzzer driver (-fsanitize=fuzzer, tests/fuzz/CMakeLists.txt).
if(LF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LF_FUZZ=ON needs clang (libFuzzer): configure with "
      "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang; this is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(NOT LF_BUILD_TESTS)
    message(FATAL_ERROR "LF_FUZZ=ON needs LF_BUILD_TESTS=ON (the targets live in tests/fuzz/)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  add_link_options(-fsanitize=fuzzer-no-link)
endif()

add_library(lf_warnings INTERFACE)
target_compile_options(lf_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wno-missing-field-initializers)
if(LF_WERROR)
  target_compile_options(lf_warnings INTERFACE -Werror)
endif()

find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

# Every tool lands next to the build folder's top: build/lfedit.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_subdirectory(ingest)
add_subdirectory(calib)
add_subdirectory(matting)
add_subdirectory(render)

if(LF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
