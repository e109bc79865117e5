#pragma once
// Where a file hjc writes (a value file, a picture, a trace) goes, checked
// before anything is computed. hjc writes a temporary file beside the
// target and renames it over the target at the end, which replaces
// whatever sits at that name; so:
//  - nothing there: the file is made;
//  - a symbolic link: hjc writes through it, to the file it points to (at
//    any depth; a dangling link's target is made) and the link stays;
//  - a regular file: it is replaced, unless it is read-only (no write
//    permission bit), which is replaced only when asked (`force`);
//  - anything else (a directory, a device such as /dev/null, a FIFO, a
//    socket) is never replaced.

#include <stdexcept>
#include <string>

namespace hjc::rt {

class OutputTargetError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The path to write (the symbolic links resolved), or OutputTargetError
/// naming `path` and what it is.
std::string output_target(const std::string& path, bool force);

}  // namespace hjc::rt
