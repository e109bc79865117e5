#pragma once
// Source text, positions in it, and the one user-facing error type.
//
// A SourceFile owns the text of one spec (a file or a string) and knows where
// its lines start. A SourceSpan is a half-open byte range [begin, end) into it
// with the 1-based line and column of `begin`; every AST node, formula IR node
// and plan stage carries one so that later passes still report errors at the
// spec text. A Diagnostic is what every front-half pass reports.

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace hjc {

/// The text of one spec, with its name (a path, or "<string>").
class SourceFile {
 public:
  SourceFile(std::string name, std::string text);

  /// Reads `path`; throws std::runtime_error with a readable message when the
  /// file cannot be read.
  static std::shared_ptr<const SourceFile> read(const std::string& path);

  const std::string& name() const noexcept { return name_; }
  const std::string& text() const noexcept { return text_; }

  /// 1-based line and column (in bytes) of byte `offset`.
  std::size_t line_of(std::size_t offset) const noexcept;
  std::size_t column_of(std::size_t offset) const noexcept;
  /// The text of 1-based line `line`, without its newline.
  std::string_view line_text(std::size_t line) const noexcept;

 private:
  std::string name_;
  std::string text_;
  std::vector<std::size_t> line_starts_;  // byte offset of each line's start
};

/// A half-open byte range [begin, end) of a source, with the 1-based line and
/// column of `begin`. A default span (line 0) means "no position".
struct SourceSpan {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::size_t line = 0;
  std::size_t column = 0;

  bool valid() const noexcept { return line != 0; }
  /// The smallest span covering both.
  static SourceSpan merge(const SourceSpan& a, const SourceSpan& b) noexcept;
  friend bool operator==(const SourceSpan&, const SourceSpan&) = default;
};

enum class Severity { error, warning, note };

/// "error", "warning", "note": as diagnostics print it.
const char* severity_name(Severity s);

/// One message about the spec text: where, how bad, what, and notes
/// (further explanation, suggestions, related places).
struct Diagnostic {
  struct Note {
    SourceSpan span;  // may be invalid: a note without a position
    std::string message;
  };

  Severity severity = Severity::error;
  std::string file;  // the SourceFile's name
  SourceSpan span;
  std::string message;
  std::vector<Note> notes;
};

/// Renders `d` as
///   file:line:col: error: message
///     <the source line>
///         ^~~~
///   file:line:col: note: ...
/// `source` may be null (then only the first line is printed).
std::string render(const Diagnostic& d, const SourceFile* source);

/// Renders every diagnostic, in order, separated by nothing (each ends in '\n').
std::string render(const std::vector<Diagnostic>& ds, const SourceFile* source);

/// Thrown by passes that stop at the first batch of user errors; carries them.
/// `source`, when given, is the text the diagnostics point into (render()
/// then shows the lines and carets).
class DiagnosticError : public std::runtime_error {
 public:
  explicit DiagnosticError(std::vector<Diagnostic> diagnostics, std::shared_ptr<const SourceFile> source = nullptr);
  const std::vector<Diagnostic>& diagnostics() const noexcept { return diagnostics_; }
  const std::shared_ptr<const SourceFile>& source() const noexcept { return source_; }
  /// Every diagnostic rendered against source() (see render()).
  std::string render() const;

 private:
  std::vector<Diagnostic> diagnostics_;
  std::shared_ptr<const SourceFile> source_;
};

}  // namespace hjc
