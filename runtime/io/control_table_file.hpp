#pragma once
// Controller tables (.h5): what `hjc export --controller` writes, the
// optimal control u*(x, t) and the worst disturbance d*(x, t) at every grid
// node for each stored time of the stages a controller follows
// (docs/export.md). Plain data, as value_file.hpp: behaviour/ computes the
// arrays, this writes them. Layout (HDF5, readable with h5py and MATLAB):
//
//   /                     attributes (strings unless noted): format
//                         "hjc-controller-table", format_version (int, 1),
//                         and the layout's own (hjc_version, spec_name,
//                         value_file, what, interpolation, ...)
//   /grid/...             as in a value file: names, lower, upper, nodes,
//                         periodic, points/<name>
//   /control_names        string[nu] the control's components, as the spec names them
//   /disturbance_names    string[nd] the disturbance's
//   /stages               attribute count (int); groups 0, 1, ... in time order
//   /stages/<j>           attributes stage (int, the plan's stage, 1-based as
//                         `hjc plan` prints it), name, acts_from, acts_until
//                         (double: when it acts), clock (how its times read)
//   /stages/<j>/times     double[m_j] its snapshot times, ascending
//   /stages/<j>/u         float64 [m_j, n_0, ..., n_{d-1}, nu]: u*(x, times[k]) at u[k, i_0, ..., i_{d-1}, :]
//   /stages/<j>/d         float64 [m_j, n_0, ..., n_{d-1}, nd]: d*
//
// Arrays are row-major (C order) as in value files; u and d are chunked,
// one chunk a time (cut along axis 0 above 1 MiB), with HDF5's standard
// shuffle, deflate and Fletcher-32 filters. The conventions are a value
// file's: every dataset checksummed (the small ones one chunk with
// Fletcher-32), strings fixed-length, attributes in the checksummed object
// headers (libver bounds V110, reserved_file.hpp). The file is written all
// or nothing, as a value file: under a temporary name beside the target (a
// signal removes it), its disk space reserved first, renamed into place by
// commit(). Under a file size limit (ulimit -f) no more than the limit is
// reserved and each time's arrays are counted (uncompressed) before HDF5
// writes them: a table that would not fit is a clear error, never a failed
// HDF5 write.

#include "runtime/grid.hpp"
#include "runtime/io/file_error.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace hjc::rt {

struct ControlTableStage {
  std::size_t plan_stage = 1;  ///< 1-based, as `hjc plan` prints it
  std::string name;
  double acts_from = 0.0, acts_until = 0.0;
  std::string clock;           ///< how its times read (absolute, or since a hand-over)
  std::vector<double> times;   ///< ascending
};

struct ControlTableLayout {
  std::vector<Axis> axes;
  std::vector<std::string> control_names, disturbance_names;
  std::vector<ControlTableStage> stages;  ///< in time order
  /// String attributes of "/" besides format and format_version.
  std::vector<std::pair<std::string, std::string>> attributes;
};

/// An upper bound of the file's bytes: the arrays uncompressed and room for
/// HDF5's own structures.
std::uint64_t control_table_bytes(const ControlTableLayout& layout);

class ControlTableFile {
 public:
  /// Creates the temporary file with the whole layout (every dataset, no
  /// values yet). Throws ValueFileError naming `path`: the folder cannot be
  /// written in, the disk cannot hold the file, or the target is a folder or
  /// a device (output_target).
  ControlTableFile(const std::string& path, const ControlTableLayout& layout);
  /// Destroyed before commit(): the temporary file is removed.
  ~ControlTableFile();
  ControlTableFile(const ControlTableFile&) = delete;
  ControlTableFile& operator=(const ControlTableFile&) = delete;

  /// Stage j's (time order) arrays at its k-th time: `u` holds node_count x
  /// nu values, node-major (a node's components together, nodes row-major),
  /// `d` node_count x nd. Throws ValueFileError ("File too large: it needs
  /// more than the file size limit (ulimit -f) of N bytes") when they might
  /// not fit under the file size limit.
  void write(std::size_t stage, std::size_t k, const double* u, const double* d);
  /// Closes the file and renames it into place (std::logic_error when some
  /// array was not written).
  void commit();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hjc::rt
