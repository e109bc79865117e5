#pragma once
// The temporary files a ValueFileStream is writing, for a signal handler to
// remove: a solve writes its file under a temporary name for as long as it
// runs, and a process stopped by SIGTERM (a batch scheduler, `timeout`,
// mpirun ending a job whose rank died) or SIGINT must not leave it behind.
// remove_pending_files() is async-signal-safe: it only calls unlink() on
// names kept in fixed buffers.

#include <string>

namespace hjc::rt {

/// Notes `path` as a file being written (at most kMaxPendingFiles at once;
/// beyond that it is not noted, and a signal leaves it).
void register_pending_file(const std::string& path) noexcept;
/// Forgets `path` (done, or removed by its writer).
void unregister_pending_file(const std::string& path) noexcept;
/// Removes every noted file (from a signal handler: async-signal-safe). The
/// writers still hold them open; they are gone from the folder.
void remove_pending_files() noexcept;

inline constexpr int kMaxPendingFiles = 8;

}  // namespace hjc::rt
