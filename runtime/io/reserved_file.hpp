#pragma once
// An HDF5 file whose disk space is reserved before HDF5 writes anything
// (internal to runtime/io): a full disk or a file size limit is then an
// ordinary error of the reservation, never a failed HDF5 write (which once
// left a file HDF5 could neither flush nor close, and crashed the library's
// shutdown at exit). The writers of value files (value_file_write.cpp) and
// of controller tables (control_table_file.cpp) share it.

#include "runtime/io/file_size_limit.hpp"
#include "runtime/io/h5.hpp"

#include <cstdint>
#include <string>

namespace hjc::rt {

/// The file `name` (created empty, open as `fd`) made an HDF5 file with the
/// default driver, `bytes` of disk space reserved first (std::system_error
/// when the disk or a file size limit refuses it; a file system without
/// fallocate gets no reservation). Libver bounds V110: the superblock,
/// object headers and chunk indices carry checksums that HDF5 verifies as it
/// reads; the root's attributes stay in its object header (kCompactAttributes).
h5::H5Id create_reserved(const h5::Context& cx, const std::string& name, int fd, std::uint64_t bytes);

/// Flushes and closes `f` (every object of it closed before), then cuts the
/// reserved space beyond the end of what HDF5 wrote; `fd` stays open.
/// Throws ValueFileError naming cx.path (and `dir`, the folder written in).
void close_reserved(const h5::Context& cx, h5::H5Id& f, int fd, const std::string& dir);

}  // namespace hjc::rt
