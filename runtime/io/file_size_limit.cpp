// file_size_limit, write_error_reason (file_size_limit.hpp).
#include "runtime/io/file_size_limit.hpp"

#include <fmt/core.h>

#include <cerrno>
#include <cstring>
#include <sys/resource.h>

namespace hjc::rt {

std::uint64_t file_size_limit() {
  struct rlimit r {};
  if (::getrlimit(RLIMIT_FSIZE, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return 0;
  return static_cast<std::uint64_t>(r.rlim_cur);
}

std::string write_error_reason(int err) {
  if (const std::uint64_t limit = file_size_limit(); err == EFBIG && limit != 0)
    return fmt::format("{}: it needs more than the file size limit (ulimit -f) of {} bytes", std::strerror(err), limit);
  return std::strerror(err);
}

}  // namespace hjc::rt
