// The distributed writer (value_file.hpp, write_value_file with a piece),
// in two phases:
//  1. rank 0 alone writes the file's whole layout with the default driver:
//     attributes, grid, times, the stage groups, and every value dataset
//     created contiguous with its space allocated but no data (parallel
//     HDF5 writes no variable-length raw data, which the grid's names are);
//  2. every rank opens the file with MPI-IO and writes its box of each value
//     array into those datasets, collectively.
// Rank 0 reserves the space before phase 1, cuts the file to its size and
// renames it into place once every rank has closed it. A failure anywhere is
// a ValueFileError on every rank (the ranks agree after each phase), and the
// temporary file is removed.

#include "runtime/communicator.hpp"
#include "runtime/io/h5.hpp"
#include "runtime/io/value_file_layout.hpp"

#include <fmt/core.h>
#include <mpi.h>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace hjc::rt {

using namespace h5;

namespace {

/// Every rank's verdict on a phase: "" when all went well, else the first
/// failing rank's message (by rank), on every rank.
std::string agree(const Communicator& comm, const std::string& mine) {
  double first = mine.empty() ? static_cast<double>(comm.size()) : static_cast<double>(comm.rank());
  comm.min(std::span<double>(&first, 1));  // the smallest failing rank, or size() when none failed
  if (first >= comm.size()) return {};
  std::string text = mine;
  comm.broadcast(text, static_cast<int>(first));
  return text;
}

/// The dataset's dimensions: [m, n_0, ..., n_{d-1}] when `leading`, else [n_0, ...].
std::vector<hsize_t> dataset_shape(const ValueFile& vf, std::size_t arrays, bool leading) {
  std::vector<hsize_t> dims;
  if (leading) dims.push_back(arrays);
  for (const auto& a : vf.axes) dims.push_back(a.nodes);
  return dims;
}

/// Phase 1: the value dataset `name`, contiguous, its space allocated, no data.
void create_value_dataset(const Context& cx, hid_t parent, const std::string& name, const ValueFile& vf,
                          std::size_t arrays, bool leading) {
  H5Id dcpl(cx.check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
  cx.check(H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY), "H5Pset_alloc_time", name);
  cx.check(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), "H5Pset_fill_time", name);
  (void)make_dataset(cx, parent, name, vf.single_precision ? H5T_IEEE_F32LE : H5T_IEEE_F64LE,
                     dataset_shape(vf, arrays, leading), dcpl);
}

/// Phase 2: this rank's box of `arrays` into the dataset `name`, collectively.
void write_boxes(const Context& cx, hid_t f, const std::string& name, const ValueFile& vf,
                 const std::vector<const double*>& arrays, bool leading, hid_t dxpl) {
  const ValuePiece& p = *vf.piece;
  std::vector<hsize_t> start, count;
  if (leading) {
    start.push_back(0);
    count.push_back(1);
  }
  start.insert(start.end(), p.start.begin(), p.start.end());
  count.insert(count.end(), p.count.begin(), p.count.end());
  H5Id ds(cx.check(H5Dopen2(f, name.c_str(), H5P_DEFAULT), fmt::format("cannot open dataset '{}'", name)), H5Dclose);
  H5Id file_space(cx.check(H5Dget_space(ds), "H5Dget_space"), H5Sclose);
  std::vector<hsize_t> box(count.begin() + (leading ? 1 : 0), count.end());
  H5Id mem_space(cx.check(H5Screate_simple(static_cast<int>(box.size()), box.data(), nullptr), "H5Screate_simple"),
                 H5Sclose);
  for (std::size_t a = 0; a < arrays.size(); ++a) {
    if (leading) start[0] = a;
    cx.check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
             "H5Sselect_hyperslab", name);
    cx.check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, mem_space, file_space, dxpl, arrays[a]), "writing dataset", name);
  }
}

/// Phase 1 on rank 0: the layout, with the disk space reserved first.
/// Returns the file's size: every dataset's space is allocated already, so
/// phase 2 writes within it.
hsize_t write_layout(const Context& cx, const std::string& tmp, int fd, const ValueFile& vf) {
  H5Id f = create_reserved(cx, tmp, fd, vf);
  write_file_contents(cx, f, vf, [&](hid_t parent, const std::string& dataset,
                                     const std::vector<const double*>& arrays, bool leading) {
    create_value_dataset(cx, parent, dataset, vf, arrays.size(), leading);
  });
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) cx.fail("cannot flush the file");
  hsize_t size = 0;
  if (H5Fget_filesize(f, &size) < 0) cx.fail("cannot get the file's size");
  if (f.close() < 0) cx.fail("cannot close the file");
  return size;
}

/// Phase 2 on every rank: the boxes of the answer and of every stage's snapshots.
void write_all_boxes(const Context& cx, const std::string& tmp, MPI_Comm mpi, const ValueFile& vf) {
  H5Id fapl(cx.check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate"), H5Pclose);
  cx.check(H5Pset_fapl_mpio(fapl, mpi, MPI_INFO_NULL), "H5Pset_fapl_mpio", tmp);
  H5Id f(cx.check(H5Fopen(tmp.c_str(), H5F_ACC_RDWR, fapl), "cannot open the file for the parallel write"), H5Fclose);
  H5Id dxpl(cx.check(H5Pcreate(H5P_DATASET_XFER), "H5Pcreate"), H5Pclose);
  cx.check(H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE), "H5Pset_dxpl_mpio", tmp);
  write_boxes(cx, f, "value", vf, {vf.answer.values.data()}, false, dxpl);
  for (std::size_t i = 0; i < vf.stages.size(); ++i) {
    std::vector<const double*> arrays;
    for (const auto& sn : vf.stages[i].snapshots) arrays.push_back(sn.values.data());
    write_boxes(cx, f, fmt::format("stages/{}/values", i), vf, arrays, true, dxpl);
  }
  if (f.close() < 0) cx.fail("cannot close the file");
}

}  // namespace

void write_value_file_parallel(const std::string& path, const ValueFile& file,
                               const std::function<bool()>& stop_requested) {
  namespace fs = std::filesystem;
  const Communicator& comm = *file.piece->comm;
  const MPI_Comm mpi = *static_cast<const MPI_Comm*>(comm.native());
  const bool root = comm.rank() == 0;
  const fs::path target(path);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::string tmp = temporary_name(target).string();
  comm.broadcast(tmp, 0);  // rank 0's name (its process id) for every rank

  const Context cx{path};
  int fd = -1;
  hsize_t size = 0;
  std::string failed;
  // phase 1, rank 0: create the file (a clear message when the directory is unusable) and its layout
  if (root) {
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) {
      failed = fmt::format("{}: cannot write in {}: {}", path, dir.string(), std::strerror(errno));
    } else {
      try {
        QuietHdf5 quiet;
        size = write_layout(cx, tmp, fd, file);
      } catch (const std::system_error& e) {
        failed = fmt::format("{}: cannot write the file in {}: {}", path, dir.string(), e.code().message());
      } catch (const std::exception& e) {
        failed = e.what();
      }
    }
  }
  auto remove_tmp = [&] {
    if (!root) return;
    if (fd >= 0) ::close(fd);
    fd = -1;
    std::error_code ec;
    fs::remove(tmp, ec);
  };
  try {
    if (std::string why = agree(comm, failed); !why.empty()) throw ValueFileError(why);
    // phase 2, every rank: its boxes
    try {
      QuietHdf5 quiet;
      write_all_boxes(cx, tmp, mpi, file);
    } catch (const std::exception& e) {
      failed = e.what();
    }
    if (root && failed.empty()) {
      struct stat st {};
      if (::fstat(fd, &st) == 0 && static_cast<hsize_t>(st.st_size) > size && ::ftruncate(fd, static_cast<off_t>(size)) != 0)
        failed = fmt::format("{}: cutting the file to its size: {}", path, std::strerror(errno));
    }
    if (std::string why = agree(comm, failed); !why.empty()) throw ValueFileError(why);
    if (comm.any(stop_requested && stop_requested())) throw ValueFileError(fmt::format("{}: interrupted; not written", path));
    if (root) {
      const int rc = ::close(fd);
      fd = -1;
      std::error_code ec;
      if (rc != 0) failed = fmt::format("{}: cannot write the file in {}: {}", path, dir.string(), std::strerror(errno));
      else fs::rename(tmp, target, ec);
      if (ec) failed = fmt::format("{}: cannot rename the finished file into place: {}", path, ec.message());
    }
    if (std::string why = agree(comm, failed); !why.empty()) throw ValueFileError(why);
  } catch (...) {
    remove_tmp();
    throw;
  }
}

}  // namespace hjc::rt
