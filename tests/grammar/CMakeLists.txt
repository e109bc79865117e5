# Front-end tests: grammar tables, files, golden ASTs and round trips,
# semantic validation, the `hjc check` command, robustness.
hjc_add_gtest(test_grammar_cases LABELS unit grammar
  SOURCES test_grammar_cases.cpp LIBS hjc::grammar taocpp::pegtl)
hjc_add_gtest(test_grammar_files LABELS unit error grammar
  SOURCES test_grammar_files.cpp LIBS hjc::grammar)
hjc_add_gtest(test_grammar_golden LABELS golden grammar
  SOURCES test_grammar_golden.cpp LIBS hjc::grammar)
hjc_add_gtest(test_validate LABELS error grammar
  SOURCES test_validate.cpp LIBS hjc::compiler)
hjc_add_gtest(test_check_cli LABELS e2e grammar
  SOURCES test_check_cli.cpp LIBS hjc::grammar)

# Robustness: the fast part runs by default; GrammarRobustnessSlow.* is
# labelled `slow` (scripts/sanitize.sh runs it under ASan + UBSan).
add_executable(test_grammar_robustness test_grammar_robustness.cpp)
target_link_libraries(test_grammar_robustness PRIVATE hjc::compiler GTest::gtest GTest::gtest_main)
target_compile_definitions(test_grammar_robustness PRIVATE
  HJC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HJC_BINARY_DIR="${PROJECT_BINARY_DIR}" HJC_EXE="$<TARGET_FILE:hjc>")
add_dependencies(test_grammar_robustness hjc)
hjc_set_warnings(test_grammar_robustness)
gtest_discover_tests(test_grammar_robustness TEST_FILTER "GrammarRobustness.*"
  PROPERTIES LABELS "robustness;grammar" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_grammar_robustness TEST_FILTER "GrammarRobustnessSlow.*" TEST_SUFFIX ".slow"
  PROPERTIES LABELS "slow;robustness;grammar" TIMEOUT 3600 DISCOVERY_TIMEOUT 60)
