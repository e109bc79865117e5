#pragma once
// A text file written all or nothing: under a temporary name beside its
// target (temporary_name), renamed over the target by commit(). Until then
// the temporary file is noted for the signal handlers (pending_files.hpp),
// so SIGINT, SIGTERM or SIGHUP remove it; an AtomicTextFile destroyed
// before commit() (a failed or stopped writer) removes it too, and an
// older file at the target stays as it was. The writer of the text outputs
// (traces, reports, `hjc export`'s CSV), which may be written in pieces
// (append) rather than held in memory whole.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace hjc::rt {

class AtomicTextFile {
 public:
  /// Creates the temporary file for `path` (a symbolic link is written
  /// through; a device or a folder is never replaced: output_target).
  /// Throws std::runtime_error naming `path` and the system's reason
  /// ("PATH: cannot write in DIR: Permission denied").
  explicit AtomicTextFile(const std::string& path);
  ~AtomicTextFile();
  AtomicTextFile(const AtomicTextFile&) = delete;
  AtomicTextFile& operator=(const AtomicTextFile&) = delete;

  /// Appends `text`; throws std::runtime_error ("PATH: cannot write: No
  /// space left on device") when the system refuses it.
  void append(std::string_view text);
  /// Flushes, closes and renames the file into place; throws
  /// std::runtime_error when any of it fails (the temporary file is gone).
  void commit();

 private:
  void discard() noexcept;

  std::string path_;  // as the user named it, for messages
  std::filesystem::path target_, tmp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

}  // namespace hjc::rt
