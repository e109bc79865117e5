// parse(): the one file that instantiates the grammar. Runs it one statement
// at a time so that after a syntax error it can skip to the next top-level
// statement and report further errors in the same run.
#include "grammar/parse.hpp"
#include "grammar/messages.hpp"

#include "grammar/detail/tree.hpp"
#include "grammar/errors.hpp"
#include "grammar/rules.hpp"
#include "grammar/suggest.hpp"

#include <fmt/core.h>
#include <tao/pegtl.hpp>
#include <tao/pegtl/contrib/parse_tree.hpp>

#include <algorithm>
#include <optional>
#include <string_view>
#include <vector>
#include <cctype>
#include <utility>

namespace hjc {

namespace pegtl = tao::pegtl;
using grammar::detail::AstBuilder;
using grammar::detail::BuildError;
using grammar::detail::Node;

namespace {

/// Limits bracket nesting: `primary` is the grammar's only recursion point,
/// so bounding its depth bounds the parser's stack use for any input.
template <typename Rule>
struct action : pegtl::nothing<Rule> {};

struct nesting_guard : pegtl::maybe_nothing {
  template <typename Rule, pegtl::apply_mode A, pegtl::rewind_mode M, template <typename...> class Action,
            template <typename...> class Control, typename ParseInput, typename... States>
  static bool match(ParseInput& in, States&&... st) {
    struct Guard {
      std::size_t& depth;
      explicit Guard(std::size_t& d) : depth(d) { ++depth; }
      ~Guard() { --depth; }
      Guard(const Guard&) = delete;
      Guard& operator=(const Guard&) = delete;
    } guard(in.private_depth);
    if (in.private_depth > grammar::detail::kMaxNesting) {
      throw pegtl::parse_error(
          say<msg::nesting_too_deep_more>(grammar::detail::kMaxNesting), in);
    }
    return pegtl::match<Rule, A, M, Action, Control>(in, st...);
  }
};

template <>
struct action<grammar::rules::primary> : nesting_guard {};
template <>
struct action<grammar::rules::expect_primary> : nesting_guard {};

template <typename Rule>
std::unique_ptr<Node> parse_tree(pegtl::memory_input<>& in) {
  return pegtl::parse_tree::parse<Rule, grammar::detail::selector, action, grammar::control>(in);
}

bool is_ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

/// Whether a top-level keyword (system, let, pred, spec, solve) starts at `p`.
bool starts_statement(const std::string& text, std::size_t p) {
  static constexpr std::string_view kStarts[] = {"system", "let", "pred", "spec", "solve"};
  for (auto kw : kStarts) {
    if (text.compare(p, kw.size(), kw) == 0 && (p + kw.size() == text.size() || !is_ident_char(text[p + kw.size()]))) {
      return true;
    }
  }
  return false;
}

Diagnostic error_at(const SourceFile& source, std::size_t offset, std::string message) {
  Diagnostic d;
  d.file = source.name();
  const std::string& text = source.text();
  offset = std::min(offset, text.size());
  // An error at the end of the input ("expected ...") points just after the
  // last thing written, not at an empty line below it.
  // Likewise when the error is at a top-level keyword on a later line: the
  // statement above was cut short.
  if (offset == text.size() || starts_statement(text, offset)) {
    std::size_t back = offset;
    bool newline = offset == text.size();
    while (back > 0 && std::isspace(static_cast<unsigned char>(text[back - 1])) != 0) {
      newline |= text[back - 1] == '\n';
      --back;
    }
    if (newline && back > 0) offset = back;
  }
  d.span.begin = offset;
  d.span.end = std::min(offset + 1, source.text().size());
  d.span.line = source.line_of(offset);
  d.span.column = source.column_of(offset);
  d.message = std::move(message);
  return d;
}

Diagnostic error_at(const SourceFile& source, const SourceSpan& span, std::string message) {
  Diagnostic d;
  d.file = source.name();
  d.span = span;
  d.message = std::move(message);
  return d;
}

const std::vector<std::string_view>& temporal_operators() {
  static const std::vector<std::string_view> ops = {"always", "eventually", "until", "release", "G", "F", "U", "R"};
  return ops;
}

/// The temporal operator a word was meant as, or "": an operator's name in
/// another case (`Until`, `ALWAYS`; a one-letter `g` only before an
/// interval, `with_interval`), or a typo of a long one before an interval
/// (`eventualy [0, 2]`). `x [0, 1]` is no typo of `U`.
std::string meant_operator(const std::string& word, bool with_interval) {
  const auto& ops = temporal_operators();
  if (std::find(ops.begin(), ops.end(), word) != ops.end()) return {};  // an operator where it does not fit
  std::string best = closest(word, ops);
  if (best.empty() || (word.size() == 1 && !with_interval)) return {};
  const bool case_only = best.size() == word.size() &&
                         std::equal(best.begin(), best.end(), word.begin(), [](char a, char b) {
                           return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
                         });
  if (case_only) return best;
  return with_interval && word.size() > 1 ? best : std::string();
}

/// The diagnostic of a mistyped temporal operator, at the word
/// [begin, end); its suggestion `best`, or "" (then: a name indexed by an
/// interval). The one place these two messages are said.
Diagnostic operator_error(const SourceFile& source, std::size_t begin, std::size_t end, const std::string& best) {
  const std::string word = source.text().substr(begin, end - begin);
  SourceSpan span{begin, end, source.line_of(begin), source.column_of(begin)};
  return error_at(source, span,
                  best.empty() ? say<msg::index_not_interval>(word) : say<msg::unknown_temporal_operator_did>(word, best));
}

/// `Always[0, 2]`, `eventualy[0,2]`, `g[0,2]`: a name "indexed" by an
/// interval was meant as a temporal operator. The grammar stops at the ','
/// with "expected ']' closing the index"; say what was meant instead.
std::optional<Diagnostic> mistyped_operator(const SourceFile& source, std::size_t offset, std::string_view message) {
  if (message != grammar::error_message<grammar::rules::expect_index_close>) return std::nullopt;
  const std::string& text = source.text();
  if (offset >= text.size() || (text[offset] != ',' && text[offset] != ':')) return std::nullopt;
  const std::size_t open = text.rfind('[', offset);
  if (open == std::string::npos) return std::nullopt;
  std::size_t begin = open;
  while (begin > 0 && is_ident_char(text[begin - 1])) --begin;
  if (begin == open) return std::nullopt;
  return operator_error(source, begin, open, closest(text.substr(begin, open - begin), temporal_operators()));
}

/// `p Until[0, 4] q`, `p UNTIL [0, 4] q`, `Eventually [0, 2] p`: the formula
/// ended before the word (or before the '[' after it), and the parse stopped
/// there with a message about what may come next ("expected a statement");
/// say which operator was meant instead.
std::optional<Diagnostic> operator_in_other_case(const SourceFile& source, std::size_t offset,
                                                 std::string_view message) {
  // only where a formula has ended and an operator could have continued it
  using namespace grammar::rules;
  if (message != grammar::error_message<err_expected_statement> && message != grammar::error_message<expect_end> &&
      message != grammar::error_message<expect_rparen>)
    return std::nullopt;
  const std::string& text = source.text();
  if (offset >= text.size()) return std::nullopt;
  std::size_t begin = offset, end = offset;
  if (text[offset] == '[') {  // the word before it
    while (begin > 0 && (text[begin - 1] == ' ' || text[begin - 1] == '\t')) --begin;
    end = begin;
    while (begin > 0 && is_ident_char(text[begin - 1])) --begin;
  } else {
    if (offset > 0 && is_ident_char(text[offset - 1])) return std::nullopt;
    while (end < text.size() && is_ident_char(text[end])) ++end;
  }
  if (begin == end || std::isdigit(static_cast<unsigned char>(text[begin])) != 0) return std::nullopt;
  std::size_t after = end;
  while (after < text.size() && (text[after] == ' ' || text[after] == '\t')) ++after;
  const std::string best = meant_operator(text.substr(begin, end - begin), after < text.size() && text[after] == '[');
  if (best.empty()) return std::nullopt;
  return operator_error(source, begin, end, best);
}

/// `nodes 0.25`: a spacing where the node count belongs.
std::optional<Diagnostic> spacing_for_nodes(const SourceFile& source, std::size_t offset, std::string_view message) {
  if (message != grammar::error_message<grammar::rules::expect_integer>) return std::nullopt;
  const std::string& text = source.text();
  // the integer rule stops after the digits it read (`3` of `3.5`): the number starts before them
  while (offset > 0 && (std::isdigit(static_cast<unsigned char>(text[offset - 1])) != 0 || text[offset - 1] == '.'))
    --offset;
  std::size_t before = offset;
  while (before > 0 && std::isspace(static_cast<unsigned char>(text[before - 1])) != 0) --before;
  constexpr std::string_view kNodes = "nodes";
  if (before < kNodes.size() || text.compare(before - kNodes.size(), kNodes.size(), kNodes) != 0) return std::nullopt;
  std::size_t end = offset;
  while (end < text.size() && (std::isalnum(static_cast<unsigned char>(text[end])) != 0 || text[end] == '.' ||
                               ((text[end] == '-' || text[end] == '+') && end > offset &&
                                (text[end - 1] == 'e' || text[end - 1] == 'E'))))
    ++end;
  const std::string number = text.substr(offset, end - offset);
  if (number.empty() || (std::isdigit(static_cast<unsigned char>(number[0])) == 0 && number[0] != '.') ||
      number.find_first_of(".eE") == std::string::npos)
    return std::nullopt;
  SourceSpan span{offset, end, source.line_of(offset), source.column_of(offset)};
  return error_at(source, span, say<msg::node_count_not_integer>(number));
}

/// Where something missing at `offset` (the first token of a later line)
/// belongs: just after the last thing written on the line above, before a
/// comment there; `offset` when it is on the same line.
std::size_t after_previous_line(const std::string& text, std::size_t offset) {
  std::size_t back = offset;
  bool newline = false;
  while (back > 0 && std::isspace(static_cast<unsigned char>(text[back - 1])) != 0) {
    newline |= text[back - 1] == '\n';
    --back;
  }
  if (!newline || back == 0) return offset;
  // a comment at the end of that line: before it
  const std::size_t line = text.rfind('\n', back - 1) == std::string::npos ? 0 : text.rfind('\n', back - 1) + 1;
  bool quoted = false;
  for (std::size_t i = line; i < back; ++i) {
    if (text[i] == '"') quoted = !quoted;
    if (!quoted && (text[i] == '#' || text.compare(i, 2, "//") == 0)) {
      back = i;
      while (back > line && (text[back - 1] == ' ' || text[back - 1] == '\t')) --back;
      break;
    }
  }
  return back;
}

/// The diagnostic of a syntax error at `offset`.
Diagnostic syntax_error(const SourceFile& source, std::size_t offset, std::string message) {
  if (auto d = mistyped_operator(source, offset, message)) return *d;
  if (auto d = operator_in_other_case(source, offset, message)) return *d;
  if (auto d = spacing_for_nodes(source, offset, message)) return *d;
  const std::string& text = source.text();
  if (offset < text.size() && text[offset] == '%') return error_at(source, offset, say<msg::percent_not_comment>());
  if (message == grammar::error_message<grammar::rules::expect_nodes>) {
    // `x in [-1, 1]` and nothing more: the line that lacks 'nodes', not the next one
    const std::size_t at = after_previous_line(text, offset);
    if (at != offset) {
      Diagnostic d = error_at(source, at, std::move(message));
      d.span.end = d.span.begin;
      return d;
    }
  }
  return error_at(source, offset, std::move(message));
}

/// The start of the first line after `offset` that begins (after blanks) with
/// a top-level keyword; npos when there is none.
std::size_t recovery_point(const std::string& text, std::size_t offset) {
  std::size_t pos = text.find('\n', offset);
  while (pos != std::string::npos) {
    std::size_t line = pos + 1;
    std::size_t p = line;
    while (p < text.size() && (text[p] == ' ' || text[p] == '\t' || text[p] == '\r')) ++p;
    if (starts_statement(text, p)) return line;
    pos = text.find('\n', line);
  }
  return std::string::npos;
}

/// Parses statements from `start` until the end or the first error; returns
/// the offset of the error, or npos at a clean end.
std::size_t parse_from(const SourceFile& source, std::size_t start, ast::SpecFile& out,
                       std::vector<Diagnostic>& diagnostics) {
  const std::string& text = source.text();
  pegtl::memory_input<> in(text.data() + start, text.data() + text.size(), source.name(), start,
                           source.line_of(start), source.column_of(start));
  AstBuilder builder(out);
  try {
    for (;;) {
      (void)pegtl::parse<grammar::rules::sep>(in);
      if (in.empty()) return std::string::npos;
      std::unique_ptr<Node> root = parse_tree<grammar::rules::one_statement>(in);
      if (!root || root->children.empty()) {  // cannot happen: a statement either matches or raises
        diagnostics.push_back(error_at(source, in.byte(), "internal error: statement not recognised"));
        return in.byte();
      }
      try {
        builder.statement(*root->children.front());
      } catch (const BuildError& e) {
        diagnostics.push_back(error_at(source, e.span, e.message));
      }
    }
  } catch (const pegtl::parse_error& e) {
    std::size_t offset = e.positions().empty() ? in.byte() : e.positions().front().byte;
    diagnostics.push_back(syntax_error(source, offset, std::string(e.message())));
    return offset;
  }
}

}  // namespace

ast::SpecFile ParseResult::take() && {
  if (!file) throw DiagnosticError(std::move(diagnostics), source);
  return std::move(*file);
}

ParseResult parse(std::shared_ptr<const SourceFile> source) {
  ParseResult result;
  result.source = source;
  ast::SpecFile file;
  file.source = source;
  std::size_t start = 0;
  for (;;) {
    std::size_t error = parse_from(*source, start, file, result.diagnostics);
    if (error == std::string::npos) break;
    // Resume at the statement the error ran into, or at the next line that
    // starts one.
    start = error > start && starts_statement(source->text(), error) ? error : recovery_point(source->text(), error);
    if (start == std::string::npos) break;
  }
  bool has_error = std::any_of(result.diagnostics.begin(), result.diagnostics.end(),
                               [](const Diagnostic& d) { return d.severity == Severity::error; });
  if (!has_error) result.file = std::move(file);
  return result;
}

ParseResult parse_string(std::string_view text, std::string name) {
  return parse(std::make_shared<const SourceFile>(std::move(name), std::string(text)));
}

ParseResult parse_file(const std::string& path) {
  std::shared_ptr<const SourceFile> source;
  try {
    source = SourceFile::read(path);
  } catch (const std::exception& e) {
    ParseResult result;
    result.source = std::make_shared<const SourceFile>(path, std::string());
    Diagnostic d;
    d.file = path;
    d.message = e.what();
    result.diagnostics.push_back(std::move(d));
    return result;
  }
  return parse(std::move(source));
}

namespace {

template <typename Result, typename Convert>
Result parse_fragment(std::string_view text, std::string name, Convert convert) {
  Result result;
  result.source = std::make_shared<const SourceFile>(std::move(name), std::string(text));
  const SourceFile& source = *result.source;
  pegtl::memory_input<> in(source.text(), source.name());
  try {
    std::unique_ptr<Node> root = parse_tree<grammar::rules::formula_only>(in);
    if (!root || root->children.empty()) {
      result.diagnostics.push_back(error_at(source, in.byte(), "expected a formula"));
      return result;
    }
    convert(result, *root->children.front());
  } catch (const pegtl::parse_error& e) {
    std::size_t offset = e.positions().empty() ? in.byte() : e.positions().front().byte;
    result.diagnostics.push_back(syntax_error(source, offset, std::string(e.message())));
  } catch (const BuildError& e) {
    result.diagnostics.push_back(error_at(source, e.span, e.message));
  }
  return result;
}

}  // namespace

FormulaParseResult parse_formula(std::string_view text, std::string name) {
  return parse_fragment<FormulaParseResult>(text, std::move(name), [](FormulaParseResult& r, const Node& n) {
    ast::SpecFile scratch;
    r.formula = AstBuilder(scratch).formula(n);
  });
}

ExprParseResult parse_expr(std::string_view text, std::string name) {
  return parse_fragment<ExprParseResult>(text, std::move(name), [](ExprParseResult& r, const Node& n) {
    ast::SpecFile scratch;
    r.expr = AstBuilder(scratch).expr(n);
  });
}

}  // namespace hjc
