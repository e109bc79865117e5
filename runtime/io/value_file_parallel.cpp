// The distributed writer (value_file.hpp: a ValueFileStream, or
// write_value_file, with a piece), in two phases:
//  1. rank 0 alone writes the file's whole layout with the default driver:
//     attributes, grid, times, the stage groups, and every value dataset
//     created contiguous with its space allocated but no data (parallel
//     HDF5 writes no variable-length raw data, which the grid's names are);
//  2. every rank opens the file with MPI-IO and writes its box of each value
//     array into those datasets, collectively, as the arrays come (a
//     solve's snapshots when they are computed).
// Rank 0 reserves the space before phase 1, cuts the file to its size and
// renames it into place once every rank has closed it. A failure anywhere is
// a ValueFileError on every rank (the ranks agree after each phase), and the
// temporary file is removed.

#include "runtime/communicator.hpp"
#include "runtime/io/h5.hpp"
#include "runtime/io/pending_files.hpp"
#include "runtime/io/value_file_layout.hpp"

#include <fmt/core.h>
#include <mpi.h>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <exception>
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
  // a residual is float32 whatever the values' precision, as the one-process writer stores it
  const bool single = vf.single_precision || name == kStageResidualDataset;
  (void)make_dataset(cx, parent, name, single ? H5T_IEEE_F32LE : H5T_IEEE_F64LE, dataset_shape(vf, arrays, leading),
                     dcpl);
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

/// Phase 2 on every rank: the file opened with MPI-IO, each write of a
/// value array collective; rank 0 cuts the file to its size and renames it
/// once every rank has closed it.
class ParallelStream final : public ValueFileStream::Impl {
 public:
  ParallelStream(const std::string& path, const ValueFile& skeleton)
      : cx_{path}, comm_(skeleton.piece->comm), piece_(*skeleton.piece), target_(path) {
    namespace fs = std::filesystem;
    const MPI_Comm mpi = *static_cast<const MPI_Comm*>(comm_->native());
    root_ = comm_->rank() == 0;
    dir_ = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
    tmp_ = temporary_name(target_).string();
    comm_->broadcast(tmp_, 0);  // rank 0's name (its process id) for every rank
    std::string failed;
    // phase 1, rank 0: create the file (a clear message when the directory is unusable) and its layout
    if (root_) {
      fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
      if (fd_ < 0) {
        failed = fmt::format("{}: cannot write in {}: {}", path, dir_.string(), std::strerror(errno));
      } else {
        register_pending_file(tmp_);  // a signal's handler removes it (pending_files.hpp)
        try {
          QuietHdf5 quiet;
          size_ = write_layout(cx_, tmp_, fd_, skeleton);
        } catch (const std::system_error& e) {
          failed = fmt::format("{}: cannot write the file in {}: {}", path, dir_.string(), e.code().message());
        } catch (const std::exception& e) {
          failed = e.what();
        }
      }
    }
    try {
      agree_or_throw(failed);
      try {
        QuietHdf5 quiet;
        H5Id fapl(cx_.check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate"), H5Pclose);
        cx_.check(H5Pset_fapl_mpio(fapl, mpi, MPI_INFO_NULL), "H5Pset_fapl_mpio", tmp_);
        f_ = H5Id(cx_.check(H5Fopen(tmp_.c_str(), H5F_ACC_RDWR, fapl), "cannot open the file for the parallel write"),
                  H5Fclose);
        dxpl_ = H5Id(cx_.check(H5Pcreate(H5P_DATASET_XFER), "H5Pcreate"), H5Pclose);
        cx_.check(H5Pset_dxpl_mpio(dxpl_, H5FD_MPIO_COLLECTIVE), "H5Pset_dxpl_mpio", tmp_);
        answer_ = open_value_dataset("value");
        for (std::size_t i = 0; i < skeleton.stages.size(); ++i)
          stages_.push_back(open_value_dataset(fmt::format("stages/{}/values", i)));
      } catch (const std::exception& e) {
        failed = e.what();
      }
      agree_or_throw(failed);
    } catch (...) {
      discard();
      throw;
    }
  }

  ~ParallelStream() override { discard(); }

  void write(std::size_t stage, const std::vector<std::size_t>& rows, const std::vector<const double*>& arrays) override {
    const bool answer = stage == kAnswerDataset;
    const std::string name = answer ? std::string("value") : fmt::format("stages/{}/values", stage);
    std::string failed;
    try {
      QuietHdf5 quiet;
      for (std::size_t a = 0; a < arrays.size(); ++a)
        write_box(answer ? answer_.get() : stages_.at(stage).get(), name, answer, rows[a], arrays[a]);
    } catch (const std::exception& e) {
      failed = e.what();
    }
    agree_or_throw(failed);
  }

  void commit(const std::function<bool()>& stop_requested) override {
    namespace fs = std::filesystem;
    std::string failed;
    {
      QuietHdf5 quiet;
      answer_.reset();
      stages_.clear();
      dxpl_.reset();
      if (f_.close() < 0) failed = fmt::format("{}: cannot close the file", cx_.path);
    }
    if (root_ && failed.empty()) {
      struct stat st {};
      if (::fstat(fd_, &st) == 0 && static_cast<hsize_t>(st.st_size) > size_ && ::ftruncate(fd_, static_cast<off_t>(size_)) != 0)
        failed = fmt::format("{}: cutting the file to its size: {}", cx_.path, std::strerror(errno));
    }
    agree_or_throw(failed);
    if (comm_->any(stop_requested && stop_requested()))
      throw ValueFileError(fmt::format("{}: interrupted; not written", cx_.path));
    if (root_) {
      const int rc = ::close(fd_);
      fd_ = -1;
      std::error_code ec;
      if (rc != 0) failed = fmt::format("{}: cannot write the file in {}: {}", cx_.path, dir_.string(), std::strerror(errno));
      else fs::rename(tmp_, target_, ec);
      if (ec) failed = fmt::format("{}: cannot rename the finished file into place: {}", cx_.path, ec.message());
      else unregister_pending_file(tmp_);
    }
    agree_or_throw(failed);
    committed_ = true;
  }

  /// A stage of an unbounded window: its attributes, collectively (every
  /// rank holds the same figures: the solver reduced them over the ranks).
  void write_convergence(std::size_t stage, const StageConvergence& c) override {
    QuietHdf5 quiet;
    const std::string name = fmt::format("stages/{}", stage);
    H5Id g(cx_.check(H5Gopen2(f_, name.c_str(), H5P_DEFAULT), fmt::format("no group '{}'", name)), H5Gclose);
    write_convergence_attrs(cx_, g, c);
  }

  /// ... and its residual, each rank its box.
  void write_residual(std::size_t stage, const double* residual) override {
    QuietHdf5 quiet;
    const std::string name = fmt::format("stages/{}/{}", stage, kStageResidualDataset);
    H5Id ds = open_value_dataset(name);
    write_box(ds, name, /*answer=*/true, 0, residual);
  }

 private:
  void agree_or_throw(const std::string& failed) const {
    if (std::string why = agree(*comm_, failed); !why.empty()) throw ValueFileError(why);
  }

  H5Id open_value_dataset(const std::string& name) const {
    return H5Id(cx_.check(H5Dopen2(f_, name.c_str(), H5P_DEFAULT), fmt::format("cannot open dataset '{}'", name)),
                H5Dclose);
  }

  /// This rank's box of `values` (laid out as the piece's memory_dims, or
  /// the box itself) into row `row` of `ds` (the one array of /value when
  /// `answer`), collectively.
  void write_box(hid_t ds, const std::string& name, bool answer, std::size_t row, const double* values) const {
    std::vector<hsize_t> start, count;
    if (!answer) {
      start.push_back(row);
      count.push_back(1);
    }
    start.insert(start.end(), piece_.start.begin(), piece_.start.end());
    count.insert(count.end(), piece_.count.begin(), piece_.count.end());
    H5Id file_space(cx_.check(H5Dget_space(ds), "H5Dget_space"), H5Sclose);
    cx_.check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
              "H5Sselect_hyperslab", name);
    const std::vector<hsize_t> box(piece_.count.begin(), piece_.count.end());
    H5Id mem_space;
    if (piece_.memory_dims.empty()) {
      mem_space = H5Id(cx_.check(H5Screate_simple(static_cast<int>(box.size()), box.data(), nullptr), "H5Screate_simple"),
                       H5Sclose);
    } else {
      const std::vector<hsize_t> dims(piece_.memory_dims.begin(), piece_.memory_dims.end());
      const std::vector<hsize_t> at(piece_.memory_start.begin(), piece_.memory_start.end());
      mem_space = H5Id(cx_.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "H5Screate_simple"),
                       H5Sclose);
      cx_.check(H5Sselect_hyperslab(mem_space, H5S_SELECT_SET, at.data(), nullptr, box.data(), nullptr),
                "H5Sselect_hyperslab", name);
    }
    cx_.check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, mem_space, file_space, dxpl_, values), "writing dataset", name);
  }

  /// Closes what is open and, on rank 0, removes the temporary file unless
  /// committed. Closing the file is collective: while an exception unwinds
  /// (which may be this rank's alone, the others still solving) the handles
  /// are given up instead, and HDF5 closes them when MPI finalizes, or the
  /// job is aborted (cli/launch.hpp).
  void discard() noexcept {
    QuietHdf5 quiet;
    if (std::uncaught_exceptions() > 0) {
      answer_.release();
      for (auto& s : stages_) s.release();
      dxpl_.release();
      f_.release();
    }
    answer_.reset();
    stages_.clear();
    dxpl_.reset();
    f_.reset();
    if (!root_) return;
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    if (!committed_) {
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
      unregister_pending_file(tmp_);
    }
  }

  Context cx_;
  std::shared_ptr<const Communicator> comm_;
  ValuePiece piece_;
  std::filesystem::path target_, dir_;
  std::string tmp_;
  bool root_ = false;
  int fd_ = -1;
  hsize_t size_ = 0;
  H5Id f_, dxpl_, answer_;
  std::vector<H5Id> stages_;
  bool committed_ = false;
};

}  // namespace

std::unique_ptr<ValueFileStream::Impl> open_parallel_stream(const std::string& path, const ValueFile& skeleton) {
  return std::make_unique<ParallelStream>(path, skeleton);
}

}  // namespace hjc::rt
