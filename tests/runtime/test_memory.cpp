#include "runtime/memory.hpp"

#include <gtest/gtest.h>

using hjc::rt::format_bytes;
using hjc::rt::parse_byte_size;

TEST(ByteSize, Parses) {
  EXPECT_EQ(parse_byte_size("123"), 123u);
  EXPECT_EQ(parse_byte_size("512M"), 512ull << 20);
  EXPECT_EQ(parse_byte_size("8G"), 8ull << 30);
  EXPECT_EQ(parse_byte_size("8gib"), 8ull << 30);
  EXPECT_EQ(parse_byte_size("1.5K"), 1536u);
  EXPECT_EQ(parse_byte_size(" 2 MB "), 2ull << 20);
}

TEST(ByteSize, Rejects) {
  EXPECT_FALSE(parse_byte_size(""));
  EXPECT_FALSE(parse_byte_size("G"));
  EXPECT_FALSE(parse_byte_size("-1G"));
  EXPECT_FALSE(parse_byte_size("12X"));
  EXPECT_FALSE(parse_byte_size("1e30"));
  EXPECT_FALSE(parse_byte_size("99999999999T"));
}

TEST(ByteSize, Formats) {
  EXPECT_EQ(format_bytes(900), "900 B");
  EXPECT_EQ(format_bytes(1536), "1.50 KiB");
  EXPECT_EQ(format_bytes(3ull << 30), "3.00 GiB");
}
