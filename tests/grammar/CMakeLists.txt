# Front-end tests: grammar tables, files, golden ASTs and round trips,
# the `hjc check` command, robustness; source files and diagnostics, the
# messages' wordings.
#
# grammar_gtest() is hjc_add_gtest() with every test here also labelled
# `grammar` (ctest -L grammar runs them all).
function(grammar_gtest name)
  cmake_parse_arguments(ARG "" "FILTER;SUFFIX" "LABELS;SOURCES;LIBS;PROPERTIES" ${ARGN})
  set(forward)
  foreach(key FILTER SUFFIX SOURCES LIBS PROPERTIES)
    if(DEFINED ARG_${key})
      list(APPEND forward ${key} ${ARG_${key}})
    endif()
  endforeach()
  hjc_add_gtest(${name} LABELS ${ARG_LABELS} grammar ${forward})
endfunction()

# Source files, line maps and the rendering of diagnostics; one wording per
# message (the table of grammar/messages.hpp against the grammar, compiler
# and cli sources). Labelled `unit` only, as they always were (not
# `grammar`: test_messages reads the compiler's and the CLI's sources too).
hjc_add_gtest(test_source LABELS unit SOURCES test_source.cpp LIBS hjc::grammar)
hjc_add_gtest(test_messages LABELS unit SOURCES test_messages.cpp)

grammar_gtest(test_grammar_cases LABELS unit SOURCES test_grammar_cases.cpp LIBS hjc::grammar taocpp::pegtl)
grammar_gtest(test_grammar_files LABELS unit error SOURCES test_grammar_files.cpp LIBS hjc::grammar)
grammar_gtest(test_grammar_golden LABELS golden SOURCES test_grammar_golden.cpp LIBS hjc::grammar)
grammar_gtest(test_check_cli LABELS e2e SOURCES test_check_cli.cpp LIBS hjc::grammar)

# Robustness: the fast part runs by default; GrammarRobustnessSlow.* is
# labelled `slow` (excluded by default; scripts/sanitize.sh runs it under
# AddressSanitizer + UBSan).
grammar_gtest(test_grammar_robustness LABELS robustness FILTER "GrammarRobustness.*"
  SOURCES test_grammar_robustness.cpp LIBS hjc::compiler)
grammar_gtest(test_grammar_robustness LABELS slow robustness FILTER "GrammarRobustnessSlow.*" SUFFIX ".slow"
  PROPERTIES TIMEOUT 3600)
