#pragma once
// The temporary files a ValueFileStream is writing, for a signal handler to
// remove: a solve writes its file under a temporary name for as long as it
// runs, and a process stopped by SIGTERM (a batch scheduler, `timeout`,
// mpirun ending a job whose rank died) or SIGINT must not leave it behind.
// remove_pending_files() is async-signal-safe: it only calls unlink() on
// names kept in fixed buffers. temporary_name() gives every writer its own
// name.

#include <filesystem>
#include <string>

namespace hjc::rt {

/// The name a file is written under before it is renamed over `target`:
/// `.NAME.tmp-PID-N` in the same folder, N counting this process's
/// temporary names, so that two threads writing the same target never
/// share one (the file is still created with O_EXCL).
std::filesystem::path temporary_name(const std::filesystem::path& target);

/// Notes `path` as a file being written (at most kMaxPendingFiles at once;
/// beyond that it is not noted, and a signal leaves it).
void register_pending_file(const std::string& path) noexcept;
/// Forgets `path` (done, or removed by its writer).
void unregister_pending_file(const std::string& path) noexcept;
/// Removes every noted file (from a signal handler: async-signal-safe). The
/// writers still hold them open; they are gone from the folder.
void remove_pending_files() noexcept;

inline constexpr int kMaxPendingFiles = 8;

/// register_pending_file for a scope: noted when made, forgotten when
/// destroyed (the writer has renamed or removed the file by then).
class PendingFile {
 public:
  explicit PendingFile(std::string path) : path_(std::move(path)) { register_pending_file(path_); }
  ~PendingFile() { unregister_pending_file(path_); }
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

 private:
  std::string path_;
};

}  // namespace hjc::rt
