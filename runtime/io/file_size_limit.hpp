#pragma once
// The process's file size limit (ulimit -f, RLIMIT_FSIZE), which the
// writers keep below (internal to runtime/io): the value files' and the
// controller tables' HDF5 writers reserve no more than it and count their
// chunks against it; the text writer names it when a write fails with EFBIG.
// hjc ignores SIGXFSZ (cli/main.cpp), so a write beyond it fails instead of
// killing the process.

#include <cstdint>
#include <string>

namespace hjc::rt {

/// The limit in bytes; 0: none.
std::uint64_t file_size_limit();

/// The system's words for `err`, and for EFBIG under a limit what the limit
/// is: "File too large: it needs more than the file size limit (ulimit -f)
/// of N bytes".
std::string write_error_reason(int err);

}  // namespace hjc::rt
