#include "grammar/source.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

namespace hjc {

SourceFile::SourceFile(std::string name, std::string text)
    : name_(std::move(name)), text_(std::move(text)) {
  line_starts_.push_back(0);
  for (std::size_t i = 0; i < text_.size(); ++i) {
    if (text_[i] == '\n') line_starts_.push_back(i + 1);
  }
}

std::shared_ptr<const SourceFile> SourceFile::read(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error(fmt::format("'{}' is a directory, not a spec file", path));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot open '{}' for reading", path));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::runtime_error(fmt::format("error while reading '{}'", path));
  return std::make_shared<const SourceFile>(path, buffer.str());
}

std::size_t SourceFile::line_of(std::size_t offset) const noexcept {
  auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), offset);
  return static_cast<std::size_t>(it - line_starts_.begin());
}

std::size_t SourceFile::column_of(std::size_t offset) const noexcept {
  return offset - line_starts_[line_of(offset) - 1] + 1;
}

std::string_view SourceFile::line_text(std::size_t line) const noexcept {
  if (line == 0 || line > line_starts_.size()) return {};
  std::size_t begin = line_starts_[line - 1];
  std::size_t end = line < line_starts_.size() ? line_starts_[line] - 1 : text_.size();
  std::string_view view(text_.data() + begin, end - begin);
  if (!view.empty() && view.back() == '\r') view.remove_suffix(1);
  return view;
}

SourceSpan SourceSpan::merge(const SourceSpan& a, const SourceSpan& b) noexcept {
  if (!a.valid()) return b;
  if (!b.valid()) return a;
  const SourceSpan& first = a.begin <= b.begin ? a : b;
  SourceSpan out = first;
  out.end = std::max(a.end, b.end);
  return out;
}

const char* severity_name(Severity s) {
  switch (s) {
    case Severity::error: return "error";
    case Severity::warning: return "warning";
    case Severity::note: return "note";
  }
  return "error";
}

namespace {

/// Text safe to print on a terminal, and how many columns each input byte
/// takes there (0 for the continuation bytes of a UTF-8 character).
struct Printable {
  std::string text;
  std::vector<std::size_t> width;
};

/// The length of the valid UTF-8 sequence starting at s[i] (0: not one).
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = static_cast<unsigned char>(s[i]);
  const std::size_t n = b >= 0xf0 && b <= 0xf4 ? 4 : b >= 0xe0 ? 3 : b >= 0xc2 && b < 0xe0 ? 2 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return 0;
  return n;
}

Printable printable(std::string_view s) {
  Printable p;
  p.width.assign(s.size(), 1);
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    if (b >= 0x80) {
      if (std::size_t n = utf8_length(s, i)) {
        p.text.append(s.substr(i, n));
        for (std::size_t k = 1; k < n; ++k) p.width[i + k] = 0;
        i += n;
        continue;
      }
    }
    if ((b < 0x20 && b != '\t') || b >= 0x7f) {
      p.text += fmt::format("\\x{:02x}", b);
      p.width[i] = 4;
    } else {
      p.text += s[i];
    }
    ++i;
  }
  return p;
}

void render_one(std::string& out, const std::string& file, const SourceSpan& span,
                Severity severity, const std::string& raw_message, const SourceFile* source) {
  const std::string message = printable(raw_message).text;
  const std::string name = printable(file).text;
  if (span.valid()) {
    out += fmt::format("{}:{}:{}: {}: {}\n", name, span.line, span.column, severity_name(severity), message);
  } else {
    out += fmt::format("{}: {}: {}\n", name, severity_name(severity), message);
  }
  if (source == nullptr || !span.valid()) return;
  std::string_view line = source->line_text(span.line);
  std::size_t col = span.column == 0 ? 0 : span.column - 1;
  // A very long line shows a window around the column, marked with "...".
  constexpr std::size_t kWindow = 80;
  std::string prefix = "  ";
  if (line.size() > 2 * kWindow) {
    std::size_t from = std::min(col > kWindow ? col - kWindow : 0, line.size());
    std::size_t to = std::max(from, std::min(line.size(), col + kWindow));
    if (from > 0) prefix += "...";
    col -= from;
    line = line.substr(from, to - from);
  }
  // Tabs are kept so that the caret lines up under them; valid UTF-8 is
  // kept; control bytes and bytes that are not UTF-8 (a binary file given
  // as a spec) print as \xNN, and the caret moves with them.
  const Printable shown = printable(line);
  out += prefix + shown.text + '\n';
  out.append(prefix.size(), ' ');
  for (std::size_t i = 0; i < col && i < line.size(); ++i)
    out += line[i] == '\t' ? std::string("\t") : std::string(shown.width[i], ' ');
  out += '^';
  // Underline the rest of the span on this line.
  std::size_t width = span.end > span.begin ? span.end - span.begin : 1;
  std::size_t room = line.size() > col ? line.size() - col : 1;
  for (std::size_t i = 1; i < std::min(width, room); ++i) out += '~';
  out += '\n';
}

}  // namespace

std::string render(const Diagnostic& d, const SourceFile* source) {
  std::string out;
  render_one(out, d.file, d.span, d.severity, d.message, source);
  for (const auto& note : d.notes) render_one(out, d.file, note.span, Severity::note, note.message, source);
  return out;
}

std::string render(const std::vector<Diagnostic>& ds, const SourceFile* source) {
  std::string out;
  for (const auto& d : ds) out += render(d, source);
  return out;
}

namespace {
std::string first_message(const std::vector<Diagnostic>& ds) {
  return ds.empty() ? std::string("(no diagnostics)") : ds.front().message;
}
}  // namespace

DiagnosticError::DiagnosticError(std::vector<Diagnostic> diagnostics, std::shared_ptr<const SourceFile> source)
    : std::runtime_error(first_message(diagnostics)), diagnostics_(std::move(diagnostics)), source_(std::move(source)) {}

std::string DiagnosticError::render() const { return hjc::render(diagnostics_, source_.get()); }

}  // namespace hjc
