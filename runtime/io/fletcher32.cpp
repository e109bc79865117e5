#include "runtime/io/fletcher32.hpp"

namespace hjc::rt {

std::uint32_t fletcher32(const unsigned char* data, std::size_t bytes) {
  std::uint32_t sum1 = 0, sum2 = 0;
  std::size_t words = bytes / 2;
  while (words > 0) {
    std::size_t run = words > 360 ? 360 : words;  // the sums cannot overflow within 360 words
    words -= run;
    for (; run > 0; --run, data += 2) {
      sum1 += static_cast<std::uint32_t>(data[0]) << 8 | static_cast<std::uint32_t>(data[1]);
      sum2 += sum1;
    }
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  if (bytes % 2 != 0) {
    sum1 += static_cast<std::uint32_t>(data[0]) << 8;
    sum2 += sum1;
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  sum1 = (sum1 & 0xffff) + (sum1 >> 16);
  sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  return sum2 << 16 | sum1;
}

void append_fletcher32(unsigned char* data, std::size_t bytes) {
  const std::uint32_t f = fletcher32(data, bytes);
  for (int b = 0; b < 4; ++b) data[bytes + static_cast<std::size_t>(b)] = static_cast<unsigned char>(f >> (8 * b));
}

}  // namespace hjc::rt
