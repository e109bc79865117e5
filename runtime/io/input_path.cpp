#include "runtime/io/input_path.hpp"

#include <cerrno>
#include <cstring>

#include <sys/stat.h>

namespace hjc::rt {

std::optional<std::string> input_path_problem(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT) return "no such file";
    if (err == ELOOP) return "a loop of symbolic links";
    return std::string(std::strerror(err));
  }
  if (S_ISDIR(st.st_mode)) return "a directory, not " + what;
  if (!S_ISREG(st.st_mode)) return "not a regular file (a FIFO, a device or a socket)";
  return std::nullopt;
}

}  // namespace hjc::rt
