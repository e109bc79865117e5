#pragma once
// The value file's layout as the two writers share it (internal to
// runtime/io): the one-process writer (value_file_write.cpp: chunked,
// filtered arrays) and the distributed one (value_file_parallel.cpp: each
// rank its box, collectively). Both write the same attributes, grid, times
// and stages through write_file_contents; only the value arrays differ.

#include "runtime/io/h5.hpp"
#include "runtime/io/pending_files.hpp"  // temporary_name
#include "runtime/io/value_file.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hjc::rt {

/// Writes the value arrays `arrays` as the dataset `name` under `parent`:
/// [m, n_0, ..., n_{d-1}] when `leading` (m = arrays.size()), else [n_0, ...].
using ArrayWriter =
    std::function<void(hid_t parent, const std::string& name, const std::vector<const double*>& arrays, bool leading)>;

/// The group "grid": names, bounds, node counts, periodicity and the
/// points of each axis (value files and controller tables alike).
void write_grid(const h5::Context& cx, hid_t f, const std::vector<Axis>& axes);
/// Attributes, grid, the answer, times, output times and stages.
void write_file_contents(const h5::Context& cx, hid_t f, const ValueFile& vf, const ArrayWriter& arrays_out);
/// Throws ValueFileError when the file's data is inconsistent (the grid, and
/// the arrays' sizes: the piece's box when there is one).
void validate_value_file(const std::string& path, const ValueFile& vf);
/// An upper bound on the file's bytes (uncompressed arrays and room for HDF5's own).
std::uint64_t file_size_bound(const ValueFile& vf);
/// The file `name` (created empty, open as `fd`) made an HDF5 file with the
/// default driver, the disk space for file_size_bound(vf) reserved first
/// (std::system_error when the disk or a file size limit refuses it).
/// `budgeted`: the caller keeps its writes below the process's file size
/// limit (ulimit -f) itself, so the reservation stops there; otherwise the
/// whole bound is reserved, and a limit below it is the error at once.
h5::H5Id create_reserved(const h5::Context& cx, const std::string& name, int fd, const ValueFile& vf,
                         bool budgeted = false);

/// What a ValueFileStream writes through: the file's layout is written
/// when the Impl is made; `write` stores value arrays into it (stage npos:
/// the answer's dataset /value, else rows of /stages/<stage>/values),
/// `write_errors` their error arrays (/error, /stages/<stage>/errors: a
/// file with an error estimate, which only the one-process writer makes),
/// and `commit` puts the finished file in place. Destroyed uncommitted, an
/// Impl removes its temporary file.
struct ValueFileStream::Impl {
  virtual ~Impl() = default;
  virtual void write(std::size_t stage, const std::vector<std::size_t>& rows,
                     const std::vector<const double*>& arrays) = 0;
  virtual void write_errors(std::size_t stage, const std::vector<std::size_t>& rows,
                            const std::vector<const double*>& arrays);
  /// write() and write_errors() of the same rows, their chunks compressed together where the writer can.
  virtual void write_with_errors(std::size_t stage, const std::vector<std::size_t>& rows,
                                 const std::vector<const double*>& arrays, const std::vector<const double*>& errors);
  virtual void write_convergence(std::size_t stage, const StageConvergence& c);
  virtual void write_residual(std::size_t stage, const double* residual);
  virtual void commit(const std::function<bool()>& stop_requested) = 0;
};

/// A stage group's convergence attributes (StageConvergence).
void write_convergence_attrs(const h5::Context& cx, hid_t stage_group, const StageConvergence& c);

inline constexpr std::size_t kAnswerDataset = static_cast<std::size_t>(-1);

/// The error arrays' dataset names (a file with an error estimate): the
/// answer's beside /value, a stage's beside its values. Always float32.
inline constexpr const char* kAnswerErrorDataset = "error";
inline constexpr const char* kStageErrorDataset = "errors";
/// A stage of an unbounded window: its change over the last window at each node. Float32.
inline constexpr const char* kStageResidualDataset = "residual";

/// The one-process writer (chunked, filtered arrays; value_file_write.cpp).
std::unique_ptr<ValueFileStream::Impl> open_serial_stream(const std::string& path, const ValueFile& skeleton);

#ifdef HJC_WITH_MPI
/// The distributed writer (skeleton.piece set; every rank calls it; value_file_parallel.cpp).
std::unique_ptr<ValueFileStream::Impl> open_parallel_stream(const std::string& path, const ValueFile& skeleton);
#endif

/// Throws ValueFileError when the skeleton's grid cannot be written (axis
/// names, bounds, node counts).
void validate_axes(const std::string& path, const ValueFile& vf);

}  // namespace hjc::rt
