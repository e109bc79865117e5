#include "behaviour/trace.hpp"

#include "runtime/io/atomic_file.hpp"
#include "runtime/io/input_path.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <unordered_set>
#include <string_view>
#include <sstream>

namespace hjc {

namespace {

/// `s` as a message may show it: printable ASCII as is, other bytes as
/// \xNN (a binary file's bytes never reach the terminal raw), cut after
/// 40 characters.
std::string shown(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size() && out.size() < 40; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) out += static_cast<char>(c);
    else out += fmt::format("\\x{:02x}", c);
  }
  if (out.size() >= 40 && s.size() > 40) out += "...";
  return out;
}

}  // namespace

Trace::Trace(std::vector<std::string> columns) {
  if (columns.empty() || columns.front() != "t") columns.insert(columns.begin(), "t");
  std::unordered_set<std::string> seen;  // a 200,000-column header took 34 s pairwise
  for (const auto& c : columns)
    if (!seen.insert(c).second) throw TraceError(fmt::format("column '{}' is given twice", shown(c)));
  columns_ = std::move(columns);
  data_.assign(columns_.size(), {});
}

std::optional<std::size_t> Trace::find(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  return std::nullopt;
}

const std::vector<double>& Trace::column(const std::string& name) const {
  if (auto i = find(name)) return data_[*i];
  throw TraceError(fmt::format("{}no column '{}' (the columns are {})", origin.empty() ? "" : origin + ": ", name,
                               fmt::join(columns_, ", ")));
}

void Trace::append(const std::vector<double>& row) {
  if (row.size() != columns_.size())
    throw TraceError(fmt::format("a sample has {} values for {} columns", row.size(), columns_.size()));
  const double t = row[0];
  if (!std::isfinite(t)) throw TraceError(fmt::format("time {} is not a finite number", t));
  if (samples() > 0 && !(t > data_[0].back()))
    throw TraceError(fmt::format("times must increase: t = {} follows t = {}", t, data_[0].back()));
  for (std::size_t c = 0; c < row.size(); ++c) data_[c].push_back(row[c]);
}

namespace {

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    auto b = cell.find_first_not_of(" \t\r");
    auto e = cell.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

Trace parse_trace_csv(const std::string& text_in, const std::string& origin) {
  // a UTF-8 byte order mark (spreadsheets write one) is not part of the header
  const std::string_view bom = "\xEF\xBB\xBF";
  const std::string text = text_in.rfind(bom, 0) == 0 ? text_in.substr(bom.size()) : text_in;
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  auto where = [&] { return fmt::format("{}:{}", origin, line_no); };
  // The header: the first line that is neither empty nor a # comment.
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t\r")] == '#') continue;
    header = split_cells(line);
    break;
  }
  if (header.empty()) throw TraceError(fmt::format("{}: empty trace (no header row)", origin));
  for (const auto& h : header)
    if (h.empty()) throw TraceError(fmt::format("{}: an empty column name in the header", where()));
  if (header.front() != "t")
    throw TraceError(fmt::format("{}: the first column must be 't' (the time), not '{}'", where(), shown(header.front())));
  Trace trace;
  try {
    trace = Trace(header);
  } catch (const TraceError& e) {
    throw TraceError(fmt::format("{}: {}", where(), e.what()));
  }
  trace.origin = origin;
  std::vector<double> row(header.size());
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto cells = split_cells(line);
    if (cells.size() != header.size())
      throw TraceError(fmt::format("{}: {} values, but the header has {} columns", where(), cells.size(), header.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const char* s = cells[c].c_str();
      char* end = nullptr;
      errno = 0;
      double v = std::strtod(s, &end);
      // the whole cell: '0.5\0' (a NUL inside the cell) is not 0.5
      if (cells[c].empty() || end == s || end != s + cells[c].size())
        throw TraceError(fmt::format("{}: column '{}': '{}' is not a number", where(), shown(header[c]), shown(cells[c])));
      row[c] = v;
    }
    try {
      trace.append(row);
    } catch (const TraceError& e) {
      throw TraceError(fmt::format("{}: {}", where(), e.what()));
    }
  }
  if (trace.samples() == 0) throw TraceError(fmt::format("{}: the trace has a header but no samples", origin));
  return trace;
}

Trace read_trace_csv(const std::string& path) {
  // what is at the path, before it is opened (a FIFO would block, a folder reads as nothing)
  if (const auto problem = rt::input_path_problem(path, "a trace CSV"))
    throw TraceError(fmt::format("{}: cannot read the trace: {}", path, *problem));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TraceError(fmt::format("{}: cannot read the trace: {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_trace_csv(text.str(), path);
}

std::string to_csv(const Trace& trace) {
  std::string out = fmt::format("{}\n", fmt::join(trace.columns(), ","));
  for (std::size_t i = 0; i < trace.samples(); ++i) {
    for (std::size_t c = 0; c < trace.columns().size(); ++c) {
      if (c > 0) out += ',';
      out += fmt::format("{:.17g}", trace.column(c)[i]);
    }
    out += '\n';
  }
  return out;
}

void write_text_file_atomically(const std::string& path, const std::string& text) {
  rt::AtomicTextFile out(path);
  out.append(text);
  out.commit();
}

void write_trace_csv(const std::string& path, const Trace& trace) {
  try {
    write_text_file_atomically(path, to_csv(trace));
  } catch (const std::runtime_error& e) {
    throw TraceError(e.what());
  }
}

}  // namespace hjc
