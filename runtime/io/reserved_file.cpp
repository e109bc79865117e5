// create_reserved, close_reserved (reserved_file.hpp).
#include "runtime/io/reserved_file.hpp"

#include <fmt/core.h>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>

namespace hjc::rt {

using namespace h5;

H5Id create_reserved(const Context& cx, const std::string& name, int fd, std::uint64_t bytes) {
  H5Id fapl(cx.check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate"), H5Pclose);
  cx.check(H5Pset_fapl_sec2(fapl), "H5Pset_fapl_sec2", name);
  // the 1.8 file format: its superblock, object headers (with the
  // attributes) and indices carry checksums that HDF5 verifies as it reads
  cx.check(H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110), "H5Pset_libver_bounds", name);
  // the root's attributes kept in its object header (whose checksum covers
  // them), not in dense storage: a fractal heap's blocks carry none
  H5Id fcpl(cx.check(H5Pcreate(H5P_FILE_CREATE), "H5Pcreate"), H5Pclose);
  cx.check(H5Pset_attr_phase_change(fcpl, kCompactAttributes, 0), "H5Pset_attr_phase_change", name);
  H5Id f(cx.check(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, fcpl, fapl), "cannot create the file"), H5Fclose);
  const int rc = ::posix_fallocate(fd, 0, static_cast<off_t>(bytes));
  if (rc != 0 && rc != EOPNOTSUPP && rc != EINVAL) {  // a file system without fallocate gets no reservation
    (void)f.close();
    throw std::system_error(rc, std::generic_category(), fmt::format("reserving {} bytes", bytes));
  }
  return f;
}

void close_reserved(const Context& cx, H5Id& f, int fd, const std::string& dir) {
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) cx.fail("cannot flush the file");
  hsize_t size = 0;
  if (H5Fget_filesize(f, &size) < 0) cx.fail("cannot get the file's size");
  if (f.close() < 0) cx.fail("cannot close the file");
  // HDF5 knows the end of what it wrote, not the reservation: cut the
  // reserved space beyond it (unless HDF5 already cut the file shorter)
  struct stat st {};
  if (::fstat(fd, &st) == 0 && static_cast<hsize_t>(st.st_size) > size && ::ftruncate(fd, static_cast<off_t>(size)) != 0)
    throw ValueFileError(
        fmt::format("{}: cannot write the file in {}: cutting it to its size: {}", cx.path, dir, std::strerror(errno)));
}

}  // namespace hjc::rt
