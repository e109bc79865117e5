# The test suite, by kind. Each area adds its executables in its own folder;
# labels: unit, golden, error, numerics, e2e, package, robustness, slow.
# The default run (README, .ci/run) excludes `slow`.
include(GoogleTest)

# hjc_add_gtest(<name> LABELS <labels...> SOURCES <files...> LIBS <targets...>
#               [FILTER <gtest filter>] [SUFFIX <test-name suffix>] [PREFIX <test-name prefix>]
#               [PROPERTIES ...])
# One GoogleTest executable, its tests discovered into CTest with every label
# given. (gtest_discover_tests() would split a label list passed through its
# PROPERTIES, keeping only the first label and so running `slow` tests in
# the default suite: the labels are set by an include script that CTest runs
# after discovery; in a sanitized build the same script sets the sanitizers'
# environment, HJC_TEST_ENVIRONMENT, and the test's SANITIZED_ENVIRONMENT:
# what it runs with there only, such as a longer fuzz run.) Calling it again for the same <name>
# with another FILTER and SUFFIX registers a second set of tests from the
# same executable.
function(hjc_add_gtest name)
  cmake_parse_arguments(ARG "" "FILTER;SUFFIX;PREFIX" "LABELS;SOURCES;LIBS;PROPERTIES;SANITIZED_ENVIRONMENT" ${ARGN})
  if(NOT TARGET ${name})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      HJC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      HJC_BINARY_DIR="${PROJECT_BINARY_DIR}"
      HJC_EXE="$<TARGET_FILE:hjc>")
    add_dependencies(${name} hjc)
    hjc_set_warnings(${name})
  endif()
  set(list_var "${name}${ARG_SUFFIX}_TESTS")
  set(extra)
  if(ARG_FILTER)
    list(APPEND extra TEST_FILTER "${ARG_FILTER}")
  endif()
  if(ARG_SUFFIX)
    list(APPEND extra TEST_SUFFIX "${ARG_SUFFIX}")
  endif()
  if(ARG_PREFIX)
    list(APPEND extra TEST_PREFIX "${ARG_PREFIX}")
  endif()
  gtest_discover_tests(${name} ${extra} TEST_LIST ${list_var} DISCOVERY_TIMEOUT 60
    PROPERTIES ${ARG_PROPERTIES})
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${name}${ARG_SUFFIX}_labels.cmake")
  set(environment "")
  if(HJC_TEST_ENVIRONMENT)  # a sanitized build (cmake/HjcSanitize.cmake), and the test's own there
    set(environment " ENVIRONMENT \"${HJC_TEST_ENVIRONMENT};${ARG_SANITIZED_ENVIRONMENT}\"")
  endif()
  file(WRITE "${script}"
    "if(DEFINED ${list_var})\n  set_tests_properties(\${${list_var}} PROPERTIES LABELS \"${ARG_LABELS}\"${environment})\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

add_subdirectory(layers)
add_subdirectory(package)
add_subdirectory(runtime)
add_subdirectory(compiler)
add_subdirectory(e2e)
add_subdirectory(grammar)
add_subdirectory(behaviour)
add_subdirectory(cli)
if(HJC_WITH_MPI)
  add_subdirectory(mpi)
endif()
if(HJC_PLOT)
  add_subdirectory(plot)
endif()
