# The test suite, by kind. Each area adds its executables in its own folder;
# labels: unit, golden, error, numerics, e2e, package, robustness, slow.
# The default run (README, .ci/run) excludes `slow`.
include(GoogleTest)

# hjc_add_gtest(<name> LABELS <labels...> SOURCES <files...> LIBS <targets...>)
function(hjc_add_gtest name)
  cmake_parse_arguments(ARG "" "" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    HJC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HJC_BINARY_DIR="${PROJECT_BINARY_DIR}"
    HJC_EXE="$<TARGET_FILE:hjc>")
  add_dependencies(${name} hjc)
  hjc_set_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(unit)
add_subdirectory(package)
add_subdirectory(runtime)
add_subdirectory(compiler)
add_subdirectory(e2e)
add_subdirectory(grammar)
