#pragma once
// Printers of the syntax tree.
//
// - to_source(): spec-language text that parses back to the same tree (up to
//   spans). Parentheses are inserted only where precedence or associativity
//   needs them; numbers print in the shortest form that reads back exactly.
// - dump(): an indented tree, one node per line with its kind and (optionally)
//   its line:col span; what `hjc check --emit ast` prints and golden tests
//   compare.

#include "grammar/ast.hpp"

#include <string>

namespace hjc::ast {

std::string to_source(const Expr& e);
std::string to_source(const Formula& f);
std::string to_source(const SpecFile& file);

struct DumpOptions {
  bool spans = true;  // append "@line:col-line:col"... as "@line:col"
};
std::string dump(const Expr& e, const DumpOptions& options = {});
std::string dump(const Formula& f, const DumpOptions& options = {});
std::string dump(const SpecFile& file, const DumpOptions& options = {});

/// Human names of operators, as the printer writes them.
const char* spelling(BinaryOp op);
const char* spelling(CompareOp op);

}  // namespace hjc::ast
