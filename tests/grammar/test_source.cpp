#include "grammar/source.hpp"

#include <gtest/gtest.h>

using hjc::Diagnostic;
using hjc::SourceFile;
using hjc::SourceSpan;

TEST(SourceFile, LinesAndColumns) {
  SourceFile f("a.stl", "ab\ncde\n\nf");
  EXPECT_EQ(f.line_of(0), 1u);
  EXPECT_EQ(f.column_of(1), 2u);
  EXPECT_EQ(f.line_of(3), 2u);
  EXPECT_EQ(f.column_of(5), 3u);
  EXPECT_EQ(f.line_of(8), 4u);
  EXPECT_EQ(f.line_text(2), "cde");
  EXPECT_EQ(f.line_text(3), "");
  EXPECT_EQ(f.line_text(4), "f");
  EXPECT_EQ(f.line_text(5), "");
}

TEST(Diagnostic, RendersCaretUnderSpan) {
  SourceFile f("a.stl", "spec s = G[0,1 p\n");
  Diagnostic d;
  d.file = f.name();
  d.span = SourceSpan{15, 16, 1, 16};
  d.message = "expected ']'";
  d.notes.push_back({SourceSpan{10, 11, 1, 11}, "interval opened here"});
  EXPECT_EQ(hjc::render(d, &f),
            "a.stl:1:16: error: expected ']'\n"
            "  spec s = G[0,1 p\n"
            "                 ^\n"
            "a.stl:1:11: note: interval opened here\n"
            "  spec s = G[0,1 p\n"
            "            ^\n");
}

TEST(Diagnostic, MergeSpans) {
  SourceSpan a{4, 6, 1, 5}, b{10, 14, 2, 3};
  auto m = SourceSpan::merge(b, a);
  EXPECT_EQ(m.begin, 4u);
  EXPECT_EQ(m.end, 14u);
  EXPECT_EQ(m.line, 1u);
  EXPECT_EQ(SourceSpan::merge(SourceSpan{}, a), a);
}
