// output_target (output_target.hpp): what sits at an output path.
#include "runtime/io/output_target.hpp"

#include <fmt/core.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <sys/stat.h>

namespace hjc::rt {

namespace {

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

std::string output_target(const std::string& path, bool force) {
  namespace fs = std::filesystem;
  if (path.empty()) throw OutputTargetError("an empty path names no file");
  std::string target = path;
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    std::error_code ec;
    const fs::path resolved = fs::weakly_canonical(fs::path(path), ec);
    if (ec) throw OutputTargetError(fmt::format("{}: a symbolic link that cannot be followed: {}", path, ec.message()));
    target = resolved.string();
  }
  if (::stat(target.c_str(), &st) != 0) {
    if (errno == ENOENT) return target;  // a new file (through a dangling link: its target)
    if (errno == ELOOP) throw OutputTargetError(fmt::format("{}: a loop of symbolic links", path));
    return target;  // the folder's own problems are reported when the file is made
  }
  const std::string shown = target == path ? path : fmt::format("{} (a link to {})", path, target);
  if (!S_ISREG(st.st_mode))
    throw OutputTargetError(fmt::format("{} is {}: it is not replaced; write to a file name", shown, kind_of(st.st_mode)));
  if ((st.st_mode & (S_IWUSR | S_IWGRP | S_IWOTH)) == 0 && !force)
    throw OutputTargetError(fmt::format("{} is read-only: it is not replaced (--force replaces it)", shown));
  return target;
}

}  // namespace hjc::rt
