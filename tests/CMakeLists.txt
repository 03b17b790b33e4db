# GoogleTest suites, one executable per module (tests/<module>/*.cpp), each test registered with
# CTest. Tests that read ../shared/data skip with a message where it is absent. Benchmarks live in
# tests/bench/ and are not run by CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(lf_test_support STATIC support/test_support.cpp)
target_include_directories(lf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(lf_test_support PUBLIC lf_ingest GTest::gtest PRIVATE lf_warnings)
target_compile_definitions(lf_test_support PUBLIC
  LF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LF_BINARY_DIR="${PROJECT_BINARY_DIR}"
  LFEDIT_EXE="$<TARGET_FILE:lfedit>")

foreach(module ingest render)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(sources)
    add_executable(test_${module} ${sources})
    target_link_libraries(test_${module} PRIVATE lf_${module} lf_test_support GTest::gtest_main
                          lf_warnings)
    if(module STREQUAL "render")
      target_include_directories(test_render PRIVATE ${PROJECT_SOURCE_DIR}/render)
    endif()
    add_dependencies(test_${module} lfedit)
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "LFEDIT_THREADS=2")
  endif()
endforeach()

add_subdirectory(bench)
