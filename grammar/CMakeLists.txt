# hjc::grammar: spec text -> ast::SpecFile (PEGTL grammar, AST, diagnostics).
add_library(hjc_grammar
  arguments.cpp
  build_ast.cpp
  parse.cpp
  printer.cpp
  source.cpp
  suggest.cpp
)
add_library(hjc::grammar ALIAS hjc_grammar)
target_include_directories(hjc_grammar PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hjc>)
target_link_libraries(hjc_grammar PUBLIC fmt::fmt PRIVATE taocpp::pegtl)
hjc_set_warnings(hjc_grammar)
