#pragma once
// Writing a controller table (controller_table.hpp) to a file, one time at
// a time (nothing but one time's u* and d* is held): `.h5` through
// rt::ControlTableFile (runtime/io/control_table_file.hpp: per stage its
// times and the arrays u[k, i_0, ..., i_{d-1}, :], d[...], with the grid,
// the names of the components and how to interpolate), or `.csv`: a header
// `t,stage,<states>,<controls>,<disturbances>`, then one row per time and
// node (times ascending within a stage, the stages in the order they act,
// nodes row-major). Both are written under a temporary name and renamed
// into place when complete (docs/export.md).

#include "behaviour/controller_table.hpp"

#include <cstdint>
#include <functional>
#include <string>

namespace hjc {

enum class TableFormat { csv, h5 };

/// The format of `path` by its extension: `.csv`, or `.h5` / `.hdf5`.
/// Throws std::invalid_argument naming the path and the formats.
TableFormat table_format(const std::string& path);

/// How big a table is: its rows (nodes x times, each a CSV row) and an upper
/// bound of the file's bytes (CSV: the control and disturbance values at
/// their widest; .h5: uncompressed).
struct TableSize {
  std::uint64_t rows = 0;
  std::uint64_t bytes = 0;
};
TableSize table_size(const PlanController& controller, const ControllerTable& table, TableFormat format);

/// How `interpolation` reads in the files' words (the .h5 stores it).
extern const char* const table_interpolation_note;

struct TableWriteOptions {
  unsigned threads = 0;          ///< 0: every hardware thread
  std::string source;            ///< the value file exported (stored in the .h5)
  std::function<bool()> stop;    ///< asked between times: true stops (nothing is left)
};

/// Writes the table; false when `stop` stopped it (no file, an older one
/// intact). Throws std::runtime_error (rt::ValueFileError for .h5) naming
/// the path when the file cannot be written.
bool write_controller_table(const std::string& path, TableFormat format, const PlanController& controller,
                            const ControllerTable& table, const TableWriteOptions& options = {});

}  // namespace hjc
