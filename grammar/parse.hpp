#pragma once
// parse: spec text -> ast::SpecFile.
//
// Never throws for bad input: syntax errors come back as Diagnostics (several
// per file where recovery is sensible: after an error the parser skips to the
// next top-level statement). `file` is set only when there are no errors.
// ParseResult::take() turns the result into the throwing style
// (DiagnosticError).

#include "grammar/ast.hpp"
#include "grammar/source.hpp"

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hjc {

struct ParseResult {
  std::optional<ast::SpecFile> file;       // set iff no error diagnostics
  std::vector<Diagnostic> diagnostics;     // in source order
  std::shared_ptr<const SourceFile> source;  // always set (may be empty text)

  bool ok() const noexcept { return file.has_value(); }
  /// The SpecFile; throws DiagnosticError carrying `diagnostics` when !ok().
  ast::SpecFile take() &&;
  /// The same as take(), so that `SpecFile f = parse_file(path);` reads as
  /// the library's tour writes it (throws DiagnosticError on errors).
  operator ast::SpecFile() && { return std::move(*this).take(); }  // NOLINT(google-explicit-constructor)
};

/// Parses the whole text of `source`.
ParseResult parse(std::shared_ptr<const SourceFile> source);
/// Parses `text`, naming it `name` in diagnostics.
ParseResult parse_string(std::string_view text, std::string name = "<string>");
/// Reads and parses `path`; an unreadable file is one diagnostic without a
/// position.
ParseResult parse_file(const std::string& path);

/// Parses one formula (the right-hand side of `spec name =`), for tests and
/// tools. On success `formula` is set; `diagnostics` otherwise.
struct FormulaParseResult {
  std::optional<ast::Formula> formula;
  std::vector<Diagnostic> diagnostics;
  std::shared_ptr<const SourceFile> source;
};
FormulaParseResult parse_formula(std::string_view text, std::string name = "<formula>");

/// Parses one expression (the right-hand side of `pred name =`).
struct ExprParseResult {
  std::optional<ast::Expr> expr;
  std::vector<Diagnostic> diagnostics;
  std::shared_ptr<const SourceFile> source;
};
ExprParseResult parse_expr(std::string_view text, std::string name = "<expr>");

}  // namespace hjc
