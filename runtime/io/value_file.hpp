#pragma once
// Value-function files (.h5): what `hjc compile` writes and `hjc eval` reads.
//
// A ValueFile is plain data (no compiler types), so the runtime can write it
// and any program can read it back. Layout of the file (HDF5, readable with
// h5py and MATLAB's h5read/h5readatt):
//
//   /                      attributes (variable-length UTF-8 strings unless noted):
//     format               "hjc-value-function"
//     format_version       int, 1
//     hjc_version          "0.1.0"
//     spec_name            the compiled spec (`spec NAME = ...`)
//     spec_source          path of the spec file ("<string>" for strings)
//     spec_text            the whole spec file
//     plan_json            the plan, JSON (docs/plan-schema)
//     settings_json        solver settings, JSON (scheme, rk, cfl, threads, nodes)
//     any_bound            int 0/1: 1 when some stage is a sound bound rather than exact
//     bound_note           why and which way (empty when exact)
//     axis_order           how the value arrays are laid out (the text below)
//     store_precision      "double" (float64 value arrays) or "single" (float32)
//     precision            what V was computed in: "double" or "single" (absent: "double")
//     output_every         double: the step of the snapshot rule `every DT` (0: a list of times)
//     output_rule          how the snapshot times were chosen, in words
//   /grid/names            string[d]   axis (state) names, in axis order
//   /grid/lower, upper     double[d]   axis bounds
//   /grid/nodes            int64[d]    nodes per axis
//   /grid/periodic         int8[d]     1 for a periodic axis (upper node not stored)
//   /grid/points/<name>    double[n_k] node coordinates of axis <name>
//   /value                 float64 or float32 [n_0, ..., n_{d-1}]  the answer V(., t) at t = attribute `time` (0)
//   /times                 double[m]   every time at which some stage has a snapshot
//   /output_times          double[k]   the output times that were asked for
//   /stages                attribute count (int); one group per stage, named 0, 1, ...
//   /stages/<i>            attributes name, t0, t1 (slice), bound (int 0/1),
//                          answer_chain (int 0/1: its values are the answer's V(., t)
//                          on [t0, t1]), description, and for a stage of a memory
//                          construction (docs/memory.md) memory: the set of tasks
//                          achieved, "{a, b}" ("{}" for none); for a stage of
//                          an unbounded window (t1 = inf, its one snapshot V at
//                          every t >= t0) converge_tolerance, converge_window,
//                          converged_after, residual, largest_change,
//                          zero_set_settled_after, converge_band (docs/convergence.md);
//                          a recurrence's stage (docs/recurrence.md) has them too, with
//                          t1 = T finite: its times are the clock, its snapshots V(., c)
//   /stages/<i>/residual   float32 [n_0, ..., n_{d-1}]  such a stage's change of V
//                          over the last window at each node
//   /stages/<i>/times      double[m_i] snapshot times (ascending; t0 included)
//   /stages/<i>/values     float64 or float32 [m_i, n_0, ..., n_{d-1}]
//
// A file compiled with an error estimate (`hjc compile --error-estimate`,
// docs/accuracy.md) also holds, beside every value array, the estimate
// e >= 0 of its error at each node (float32, rounded up), and says so:
//     error_estimate       attribute of /: how e was estimated, in words
//     error_order          attribute of /, double: the order p of e ~ h^p (refinement advice)
//   /error                 float32 [n_0, ..., n_{d-1}]  e of /value; attribute `time`
//   /stages/<i>/errors     float32 [m_i, n_0, ..., n_{d-1}]  e of /stages/<i>/values
// A file without the attribute has no error arrays (and is read as before).
//
// The value arrays (/value, /stages/<i>/values) are chunked, one chunk a
// snapshot (cut along axis 0 above 256 KiB), with HDF5's standard shuffle and
// deflate filters: any HDF5 reader (h5py, MATLAB) reads them without plugins.
// With store_precision "single" they hold float32; readers here convert to
// double.
//
// Axis order: arrays are row-major (C order), axis 0 slowest and the last
// axis unit-stride, so h5py gives V[i_0, ..., i_{d-1}] with i_k indexing
// /grid/points/<names[k]>. MATLAB (column-major) reverses the dimensions:
// h5read gives an array of size [n_{d-1} ... n_0]; use
// permute(V, ndims(V):-1:1) to index it as V(i_0, ..., i_{d-1}) (1-based).
//
// Writing is all or nothing: the file is written under a temporary name in
// the same directory and renamed over `path` only when complete. The disk
// space for an upper bound of its size is reserved first (posix_fallocate),
// so a full disk is an ordinary error before HDF5 writes anything; the file
// is cut to its real size at the end.
//
// No HDF5 type appears here: value_file_write.cpp and value_file_read.cpp
// write and read the layout through h5.hpp (HDF5 handles and helpers,
// internal), and chunk_filter.hpp shuffles and deflates the chunks.

#include "runtime/grid.hpp"
#include "runtime/io/file_error.hpp"
#include "runtime/interpolate.hpp"
#include "runtime/problem.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace hjc::rt {

class Communicator;  // communicator.hpp

/// A distributed solve's share of the value arrays: every array of the
/// ValueFile holds only the box [start, start + count) of the grid
/// (row-major over the box). write_value_file then writes the file
/// collectively over `comm`, each rank its box (parallel HDF5).
struct ValuePiece {
  std::vector<std::size_t> start, count;
  std::shared_ptr<const Communicator> comm;
  /// How the arrays handed to a ValueFileStream lie in memory: each is a
  /// row-major array of shape `memory_dims` (a rank's part, halos included)
  /// whose box starts at `memory_start`. Empty: the arrays are the box itself.
  std::vector<std::size_t> memory_dims, memory_start;
  std::size_t nodes() const;
};

/// The axis-order note stored in every file (attribute axis_order).
extern const char* const value_file_axis_order;

/// One value array at one time.
struct ValueSnapshot {
  double time = 0.0;
  std::vector<double> values;  // node_count(axes) entries, row-major
  /// The estimate e >= 0 of the values' error at each node (a file with
  /// ValueFile::error), else empty.
  std::vector<double> errors{};
};

/// How a file's error arrays were estimated (attributes error_estimate and error_order).
struct ErrorEstimateInfo {
  std::string method;  // in words: the estimator and the coarser grid it compared with
  double order = 1.0;  // p of e ~ h^p: refining every axis by (e / |V|)^(1/p) settles the sign
};

/// How a stage of an unbounded window [t0, inf) converged (its t1 is +inf,
/// and its one snapshot, at t0, is V at every t >= t0: the problem is
/// time-invariant). Attributes of /stages/<i>.
struct StageConvergence {
  double tolerance = 0;      // converge_tolerance: the largest change of V over one window allowed
  double window = 0;         // converge_window: solve time between the values compared
  double time = 0;           // converged_after: solve time (t1 - t) at which V had converged
  double residual = 0;       // residual: the largest change of V over the last window
  double zero_set_time = 0;  // zero_set_settled_after: solve time after which no node's sign of V changed
  double band = kInf;        // converge_band (absent: inf): the tolerance held where |V| <= band
  double largest_change = 0; // largest_change: the largest change over the last window at any node
};

/// One plan stage's stored values.
struct ValueStage {
  std::string name;
  std::string description;
  double t0 = 0.0;
  double t1 = 0.0;
  bool bound = false;         // a sound bound, not the exact value
  bool answer_chain = false;  // its V(., t) is the answer's on [t0, t1]
  std::vector<ValueSnapshot> snapshots;  // ascending time; the first at t0
  std::string memory;  // memory construction: the achieved set, "{a, b}"; "" for other stages
  std::optional<StageConvergence> converged;  // solved to convergence (t1 = +inf)
  /// A stage solved to convergence (known before the solve: a skeleton's
  /// stage has the dataset): /stages/<i>/residual, float32, the change of V
  /// over the last window at each node (`residual`, node_count values).
  bool converges = false;
  std::vector<double> residual;
};

/// Everything a value-function file holds.
struct ValueFile {
  std::vector<Axis> axes;
  ValueSnapshot answer;  // V(., 0) of the compiled spec
  std::vector<ValueStage> stages;
  std::vector<double> output_times;

  std::string spec_name;
  std::string spec_source;
  std::string spec_text;
  std::string plan_json;
  std::string settings_json;
  std::string hjc_version;
  bool any_bound = false;
  std::string bound_note;
  /// Value arrays stored as float32 (half the size, about 7 significant
  /// digits) instead of float64; read back as double either way.
  bool single_precision = false;
  /// What the solver computed V in (files written before the attribute
  /// existed read as float64, which is what they were computed in).
  Precision precision = Precision::float64;
  /// The snapshot rule, as recorded in the file: the step of `every DT`
  /// (0: none) and the rule in words.
  double output_every = 0;
  std::string output_rule;
  /// Threads that compress the value arrays while writing (0: every
  /// hardware thread). Not stored.
  unsigned write_threads = 0;
  /// Set by a distributed solve: the arrays are this rank's piece. Not stored.
  std::optional<ValuePiece> piece;
  /// Set when every value array has its error array (ValueSnapshot::errors).
  std::optional<ErrorEstimateInfo> error;

  /// Every snapshot time of every stage, ascending, without duplicates.
  std::vector<double> times() const;
  /// The answer's value array at time t: `answer` at its time, else the
  /// snapshot at t (within 1e-9) of an answer_chain stage (the one with the
  /// smallest t0 at a slice boundary); nullptr if none.
  const std::vector<double>* values_at(double t) const;
  /// The error array of that value array (nullptr if none, or no error estimate).
  const std::vector<double>* errors_at(double t) const;
  /// The snapshot values_at() reads (the answer itself at its time); nullptr if none.
  const ValueSnapshot* snapshot_at(double t) const;
};

/// Writes `file` to `path` atomically (temporary file + rename). With
/// file.piece, every rank of its communicator calls this together: the
/// datasets are written collectively with parallel HDF5, each rank its box
/// (contiguous, uncompressed: parallel HDF5 1.10 writes filtered datasets
/// only through its own single-threaded filters), and rank 0 renames the
/// file once all have closed it. The datasets hold the same values as a
/// one-process file's; errors are thrown on every rank. Throws
/// ValueFileError (nothing is left behind) when the directory is not
/// writable, the data is inconsistent (array sizes vs grid, non-finite
/// coordinates) or HDF5 fails. `stop_requested` (e.g. a SIGINT flag) is asked
/// before the rename: when it says true, the temporary file is removed and
/// ValueFileError("interrupted") is thrown.
void write_value_file(const std::string& path, const ValueFile& file,
                      const std::function<bool()>& stop_requested = {});

/// A value file written while a solve runs: the layout first (attributes,
/// grid, times, every dataset created), each value array when it is
/// computed, and the file in place at commit(). Nothing of it is held in
/// memory but the array being written. The file appears atomically, as
/// write_value_file's does; a stream destroyed before commit() removes its
/// temporary file (an older file at `path` is left intact).
///
/// `skeleton` is the ValueFile without values: its stages' snapshots carry
/// their times (ascending) and empty value arrays; the answer's values are
/// empty too. With skeleton.piece every rank of its communicator makes the
/// stream and calls every member together, in the same order (each write is
/// collective). Throws ValueFileError (on every rank) as write_value_file does.
class ValueFileStream {
 public:
  ValueFileStream(const std::string& path, const ValueFile& skeleton);
  ~ValueFileStream();
  ValueFileStream(const ValueFileStream&) = delete;
  ValueFileStream& operator=(const ValueFileStream&) = delete;

  /// Stage `stage`'s snapshot at `time` (one of its skeleton times, within
  /// 1e-9): node_count values (a piece's: as piece.memory_dims lays them out).
  void write_snapshot(std::size_t stage, double time, const double* values);
  /// The answer V(., answer.time).
  void write_answer(const double* values);
  /// The error arrays of that snapshot and of the answer (a skeleton with
  /// `error` set: every one is written before commit()).
  void write_snapshot_errors(std::size_t stage, double time, const double* errors);
  void write_answer_errors(const double* errors);
  /// A snapshot and its error array at once, and the answer and its: the
  /// same file as write_snapshot() then write_snapshot_errors(), its chunks
  /// compressed on the writer's threads together (faster where one array
  /// alone leaves a thread idle).
  void write_snapshot(std::size_t stage, double time, const double* values, const double* errors);
  void write_answer(const double* values, const double* errors);
  /// A stage of an unbounded window: how it converged (its attributes;
  /// one-process files only).
  void write_convergence(std::size_t stage, const StageConvergence& c);
  /// ... and its residual at each node (a stage with `converges`).
  void write_residual(std::size_t stage, const double* residual);
  /// Whether that snapshot was written already.
  bool written(std::size_t stage, double time) const;
  /// Closes the file and renames it into place. Every array must have been
  /// written (std::logic_error otherwise). `stop_requested` as write_value_file's.
  void commit(const std::function<bool()>& stop_requested = {});

  /// The writer behind the stream (value_file_write.cpp, value_file_parallel.cpp).
  struct Impl;

 private:
  std::size_t row_of(std::size_t stage, double time) const;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::vector<std::vector<double>> times_;      // per stage: the snapshot times
  std::vector<std::vector<bool>> written_;      // per stage: which rows are written
  std::vector<std::vector<bool>> errors_written_;  // per stage: which error rows (an error estimate)
  bool answer_written_ = false;
  bool answer_errors_written_ = false;
  bool with_errors_ = false;
  bool committed_ = false;
};

/// Reads a file written by write_value_file. `with_stages` = false skips the
/// stage snapshots (grid, answer and attributes only).
ValueFile read_value_file(const std::string& path, bool with_stages = true);

/// For a program's main, before any HDF5 call: HDF5 is not shut down at
/// exit. (Its shutdown loops, printing "infinite loop closing library",
/// after a read met a damaged object header; every file hjc opens is closed
/// before exit anyway.)
void skip_hdf5_shutdown_at_exit();

}  // namespace hjc::rt
