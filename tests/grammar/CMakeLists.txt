# Front-end tests: grammar tables, files, golden ASTs and round trips,
# semantic validation, the `hjc check` command, robustness.
#
# grammar_gtest() is hjc_add_gtest() with several labels per test: every test
# here is also labelled `grammar` (ctest -L grammar runs them all).
# gtest_discover_tests() splits a list given in PROPERTIES, so the labels are
# set by a ctest include script that runs after discovery.
function(grammar_gtest name)
  cmake_parse_arguments(ARG "" "FILTER;SUFFIX" "LABELS;SOURCES;LIBS;PROPERTIES" ${ARGN})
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
  set(filter_args)
  if(ARG_FILTER)
    set(filter_args TEST_FILTER "${ARG_FILTER}")
  endif()
  if(ARG_SUFFIX)
    list(APPEND filter_args TEST_SUFFIX "${ARG_SUFFIX}")
  endif()
  gtest_discover_tests(${name} ${filter_args} TEST_LIST ${list_var} DISCOVERY_TIMEOUT 60
    PROPERTIES ${ARG_PROPERTIES})
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${name}${ARG_SUFFIX}_labels.cmake")
  file(WRITE "${script}" "if(DEFINED ${list_var})\n  set_tests_properties(\${${list_var}} PROPERTIES LABELS \"${ARG_LABELS};grammar\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

grammar_gtest(test_grammar_cases LABELS unit SOURCES test_grammar_cases.cpp LIBS hjc::grammar taocpp::pegtl)
grammar_gtest(test_grammar_files LABELS unit error SOURCES test_grammar_files.cpp LIBS hjc::grammar)
grammar_gtest(test_grammar_golden LABELS golden SOURCES test_grammar_golden.cpp LIBS hjc::grammar)
grammar_gtest(test_validate LABELS error SOURCES test_validate.cpp LIBS hjc::compiler)
grammar_gtest(test_check_cli LABELS e2e SOURCES test_check_cli.cpp LIBS hjc::grammar)

# Robustness: the fast part runs by default; GrammarRobustnessSlow.* is
# labelled `slow` (excluded by default; scripts/sanitize.sh runs it under
# AddressSanitizer + UBSan).
grammar_gtest(test_grammar_robustness LABELS robustness FILTER "GrammarRobustness.*"
  SOURCES test_grammar_robustness.cpp LIBS hjc::compiler)
grammar_gtest(test_grammar_robustness LABELS slow robustness FILTER "GrammarRobustnessSlow.*" SUFFIX ".slow"
  PROPERTIES TIMEOUT 3600)
