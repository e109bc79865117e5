// A user's program: includes the one public header and checks a value.
#include <hjc/hjc.hpp>

#include <cstdio>
#include <string>

int main() {
  std::printf("hjc %s\n", hjc::version_string());
  return std::string(hjc::version_string()).empty() ? 1 : 0;
}
