// Trace CSV: round trip, and every malformed input refused with file:line.
#include "behaviour/trace.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

namespace {

using hjc::Trace;
using hjc::TraceError;

std::string error_of(const std::string& text) {
  try {
    hjc::parse_trace_csv(text, "tr.csv");
  } catch (const TraceError& e) {
    return e.what();
  }
  return "";
}

TEST(Trace, ParsesNamedColumns) {
  auto tr = hjc::parse_trace_csv("# a comment\nt, x ,u[0]\n0,1.5,-1\n0.5,2,inf\n\n1,2.5e0,nan\n", "tr.csv");
  ASSERT_EQ(tr.columns(), (std::vector<std::string>{"t", "x", "u[0]"}));
  ASSERT_EQ(tr.samples(), 3u);
  EXPECT_EQ(tr.column("x")[2], 2.5);
  EXPECT_TRUE(std::isinf(tr.column("u[0]")[1]));
  EXPECT_EQ(tr.time()[1], 0.5);
}

TEST(Trace, RoundTripsExactly) {
  Trace tr({"t", "x", "V"});
  tr.append({0.0, 0.1, -1.0 / 3.0});
  tr.append({0.1, 0.2 + 1e-17, 2.0 / 3.0});
  auto back = hjc::parse_trace_csv(hjc::to_csv(tr), "x");
  for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(back.column(c), tr.column(c));
}

TEST(Trace, RefusesMalformedInputWithTheLine) {
  EXPECT_EQ(error_of(""), "tr.csv: empty trace (no header row)");
  EXPECT_EQ(error_of("x,t\n1,0\n"), "tr.csv:1: the first column must be 't' (the time), not 'x'");
  EXPECT_EQ(error_of("t,x,x\n"), "tr.csv:1: column 'x' is given twice");
  EXPECT_EQ(error_of("t,x\n0,1\n1\n"), "tr.csv:3: 1 values, but the header has 2 columns");
  EXPECT_EQ(error_of("t,x\n0,abc\n"), "tr.csv:2: column 'x': 'abc' is not a number");
  EXPECT_EQ(error_of("t,x\n0,1\n0,2\n"), "tr.csv:3: times must increase: t = 0 follows t = 0");
  EXPECT_EQ(error_of("t,x\n"), "tr.csv: the trace has a header but no samples");
  EXPECT_EQ(error_of("t,x\n0,\n"), "tr.csv:2: column 'x': '' is not a number");
}

// What spreadsheets and stray bytes bring: a UTF-8 byte order mark is not
// part of the header; a NUL inside a cell makes it not a number; bytes
// that are not printable reach a message as \xNN, never raw; a header of
// 200,000 columns is checked in linear time (it took 34 s pairwise).
TEST(Trace, ByteOrderMarksNulsBinaryAndWideHeaders) {
  auto tr = hjc::parse_trace_csv("\xEF\xBB\xBFt,x\n0,1\n", "tr.csv");
  EXPECT_EQ(tr.columns(), (std::vector<std::string>{"t", "x"}));
  EXPECT_EQ(error_of(std::string("t,x\n0,0.5\0\n", 11)), "tr.csv:2: column 'x': '0.5\\x00' is not a number");
  EXPECT_EQ(error_of("t,x\n0,\x1b[31mred\x7f\n"), "tr.csv:2: column 'x': '\\x1b[31mred\\x7f' is not a number");
  EXPECT_EQ(error_of("\x89PNG\x01,x\n"), "tr.csv:1: the first column must be 't' (the time), not '\\x89PNG\\x01'");
  std::string wide = "t";
  for (int i = 0; i < 200000; ++i) wide += ",c" + std::to_string(i);
  EXPECT_EQ(error_of(wide + ",c7\n"), "tr.csv:1: column 'c7' is given twice");  // the duplicate still found
}

TEST(Trace, MissingColumnNamesTheColumns) {
  auto tr = hjc::parse_trace_csv("t,x\n0,1\n", "tr.csv");
  try {
    tr.column("y");
    FAIL();
  } catch (const TraceError& e) {
    EXPECT_STREQ(e.what(), "tr.csv: no column 'y' (the columns are t, x)");
  }
}

TEST(Trace, WriteLeavesNoFileWhenTheDirectoryIsMissing) {
  Trace tr({"t"});
  tr.append({0.0});
  EXPECT_THROW(hjc::write_trace_csv("/nonexistent-dir/x.csv", tr), TraceError);
  auto dir = std::filesystem::temp_directory_path() / "hjc_trace_test";
  std::filesystem::create_directories(dir);
  auto path = (dir / "ok.csv").string();
  hjc::write_trace_csv(path, tr);
  EXPECT_EQ(hjc::read_trace_csv(path).samples(), 1u);
  std::size_t files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);  // no temporary left behind
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST(Trace, WhatIsNotAFileIsNamedWithoutOpeningIt) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("hjc_trace_paths_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto message = [](const fs::path& p) {
    try {
      (void)hjc::read_trace_csv(p.string());
    } catch (const hjc::TraceError& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  EXPECT_EQ(message(dir), dir.string() + ": cannot read the trace: a directory, not a trace CSV");
  EXPECT_EQ(message(dir / "none.csv"), (dir / "none.csv").string() + ": cannot read the trace: no such file");
  fs::create_symlink("b", dir / "a");
  fs::create_symlink("a", dir / "b");
  EXPECT_EQ(message(dir / "a"), (dir / "a").string() + ": cannot read the trace: a loop of symbolic links");
  const fs::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(message(fifo), fifo.string() + ": cannot read the trace: not a regular file (a FIFO, a device or a socket)");
  fs::remove_all(dir);
}
