#include "runtime/io/value_file.hpp"

// Writing the layout of value_file.hpp: validation, the reserved temporary
// file renamed into place, the attributes, the grid, the value arrays (their
// chunks filtered by chunk_filter.hpp, written whole) and the stages.

#include "runtime/io/chunk_filter.hpp"
#include "runtime/io/fletcher32.hpp"
#include "runtime/io/h5.hpp"
#include "runtime/io/pending_files.hpp"
#include "runtime/io/reserved_file.hpp"
#include "runtime/io/value_file_layout.hpp"
#include "runtime/parallel.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <system_error>
#include <limits>
#include <map>
#include <thread>
#include <unistd.h>
#include <fcntl.h>
#include <sys/stat.h>

namespace hjc::rt {

using namespace h5;

namespace {

// ---- value arrays: chunked, shuffled and deflated --------------------------
//
// Every value array (/value and each /stages/<i>/values) is a chunked dataset
// with the standard shuffle and deflate filters (any HDF5 reader, h5py and
// MATLAB included, reads it without plugins). A chunk is one snapshot, cut
// along axis 0 when larger than kChunkBytes. The chunks are filtered by
// chunk_filter.hpp, on `write_threads` threads, and handed to HDF5 whole
// (H5Dwrite_chunk): the same bytes HDF5's own filters would store, without
// their single thread. Snapshots are written one at a time as a solve
// computes them (ValueFileStream), so a chunk is at most 256 KiB: a snapshot
// of one MiB still gives every thread chunks to filter (Air3D: +3% wall
// time over filtering all snapshots at the end in one batch, 1% larger files).

constexpr std::size_t kChunkBytes = std::size_t{256} << 10;

/// Where one chunk comes from: array `array` of write `write`, layers [layer, layer + layers) of axis 0.
struct ChunkTask {
  std::size_t write = 0;
  std::size_t array = 0;
  std::size_t layer = 0;
  std::size_t layers = 0;
};

/// The dataset `name` of shape `dims`, chunked as `chunk` with the shuffle
/// and deflate filters (unless `empty`: no chunks to write).
H5Id make_value_dataset(const Context& cx, hid_t parent, const std::string& name, hid_t file_type,
                        const std::vector<hsize_t>& dims, const std::vector<hsize_t>& chunk, bool empty) {
  H5Id dcpl(cx.check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
  if (!empty) {
    cx.check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), "H5Pset_chunk", name);
    cx.check(H5Pset_shuffle(dcpl), "H5Pset_shuffle", name);
    cx.check(H5Pset_deflate(dcpl, static_cast<unsigned>(kDeflateLevel)), "H5Pset_deflate", name);
    // a checksum per chunk, which HDF5 (and h5py) verify on every read:
    // write_value_rows appends it to the filtered bytes (fletcher32.hpp)
    cx.check(H5Pset_fletcher32(dcpl), "H5Pset_fletcher32", name);
    cx.check(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), "H5Pset_fill_time", name);
  }
  return make_dataset(cx, parent, name, file_type, dims, dcpl);
}

/// How a value dataset is cut into chunks: the values of one layer of axis
/// 0, and the layers of a chunk.
struct ChunkShape {
  std::size_t layer = 1, per_chunk = 1, n0 = 1;
};

ChunkShape chunk_shape(const Context& cx, const std::string& name, const std::vector<hsize_t>& grid, bool single) {
  const std::size_t elem = single ? sizeof(float) : sizeof(double);
  ChunkShape c;
  for (std::size_t k = 1; k < grid.size(); ++k) c.layer *= static_cast<std::size_t>(grid[k]);
  c.n0 = static_cast<std::size_t>(grid[0]);
  c.per_chunk = std::clamp<std::size_t>(kChunkBytes / std::max<std::size_t>(1, c.layer * elem), 1, c.n0);
  if (c.per_chunk * c.layer * elem >= (std::size_t{1} << 32))
    cx.fail(fmt::format("dataset '{}': one layer of the grid is over 4 GiB, more than an HDF5 chunk holds", name));
  return c;
}

/// The dataset `name` for `rows` value arrays over `grid`: [rows, n_0, ...,
/// n_{d-1}] when `leading`, else [n_0, ...]; no data yet.
H5Id create_value_arrays(const Context& cx, hid_t parent, const std::string& name, const std::vector<hsize_t>& grid,
                         std::size_t rows, bool leading, bool single) {
  const ChunkShape c = chunk_shape(cx, name, grid, single);
  std::vector<hsize_t> dims, chunk;
  if (leading) {
    dims.push_back(rows);
    chunk.push_back(1);
  }
  dims.insert(dims.end(), grid.begin(), grid.end());
  chunk.push_back(c.per_chunk);
  chunk.insert(chunk.end(), grid.begin() + 1, grid.end());
  return make_value_dataset(cx, parent, name, single ? H5T_IEEE_F32LE : H5T_IEEE_F64LE, dims, chunk, rows == 0);
}

/// Arrays to write into one dataset: `arrays` (each node_count(grid)
/// values) as rows `rows` of `ds` (the one array of a dataset without a
/// leading axis when `leading` is false), stored as float (`single`) or double.
struct RowsWrite {
  hid_t ds = -1;
  std::string name;
  bool leading = false;
  std::vector<std::size_t> rows;
  std::vector<const double*> arrays;
  bool single = false;
  unsigned stored_planes = 0;
};

/// The error arrays' plane of leading mantissa bits is stored, not deflated.
/// e keeps kStoredBits = 8 significant bits, so its float32 has two zero
/// byte planes (bytes 0 and 1), one of the exponent (byte 3) that shrinks to
/// about 8%, and byte 2, the leading mantissa bits below the exponent's last,
/// which shrinks to about 60% at five times the cost of the other three
/// together (Air3D's snapshot on one thread: 2.0 ms of the error chunks'
/// deflate, against 5-6 ms for V's). Stored, it costs a copy; Air3D's file
/// is 4.8% larger.
constexpr unsigned kErrorStoredPlanes = 1u << 2;

/// Writes each of `writes`, their chunks filtered on `pool` together, two a
/// thread for each write: arrays written together (a snapshot and its error
/// estimate) keep every thread busy where the chunks of one would leave a
/// thread idle (the drone's snapshot is one chunk). The chunks reach HDF5 in
/// the order of `writes`, each write's in its own order.
void write_value_rows(const Context& cx, const std::vector<hsize_t>& grid, const std::vector<RowsWrite>& writes,
                      ThreadPool& pool, const std::function<void(std::size_t)>& before_chunk) {
  std::vector<ChunkTask> tasks;
  std::vector<ChunkSource> sources;
  for (std::size_t w = 0; w < writes.size(); ++w) {
    const RowsWrite& rw = writes[w];
    const ChunkShape c = chunk_shape(cx, rw.name, grid, rw.single);
    for (std::size_t a = 0; a < rw.arrays.size(); ++a)
      for (std::size_t l = 0; l < c.n0; l += c.per_chunk) {
        tasks.push_back({w, a, l, std::min(c.per_chunk, c.n0 - l)});
        sources.push_back({rw.arrays[a] + l * c.layer, tasks.back().layers * c.layer, c.per_chunk * c.layer, rw.single,
                           rw.stored_planes});
      }
  }
  ChunkBytes sealed;  // the filtered bytes and their checksum (the pipeline's last filter)
  std::size_t current = 0;  // the write whose chunk fails, for the message
  try {
    filter_chunks(
        sources, pool,
        [&](std::size_t i, const ChunkBytes& bytes) {
          const ChunkTask& t = tasks[i];
          const RowsWrite& rw = writes[current = t.write];
          std::vector<hsize_t> offset;
          if (rw.leading) offset.push_back(rw.rows[t.array]);
          offset.push_back(t.layer);
          offset.resize(grid.size() + (rw.leading ? 1 : 0), 0);
          sealed.resize(bytes.size + 4);
          std::memcpy(sealed.data.get(), bytes.data.get(), bytes.size);
          append_fletcher32(sealed.data.get(), bytes.size);
          if (before_chunk) before_chunk(sealed.size);
          cx.check(H5Dwrite_chunk(rw.ds, H5P_DEFAULT, 0, offset.data(), sealed.size, sealed.data.get()),
                   "writing dataset", rw.name);
        },
        2 * writes.size());
  } catch (const ChunkFilterError& e) {
    // a batch that fails has not reached the sink: name the datasets it may hold
    std::vector<std::string> names;
    for (std::size_t w = current; w < writes.size(); ++w) names.push_back("'" + writes[w].name + "'");
    cx.fail(fmt::format("compressing dataset {}: {}", fmt::join(names, " or "), e.what()));
  }
}

/// One write of rows into one dataset.
void write_value_rows(const Context& cx, hid_t ds, const std::string& name, const std::vector<hsize_t>& grid,
                      bool leading, const std::vector<std::size_t>& rows, const std::vector<const double*>& arrays,
                      bool single, ThreadPool& pool, const std::function<void(std::size_t)>& before_chunk) {
  write_value_rows(cx, grid, {RowsWrite{ds, name, leading, rows, arrays, single}}, pool, before_chunk);
}

}  // namespace

/// The group "grid": names, bounds, node counts, periodicity and the points of each axis.
void write_grid(const Context& cx, hid_t f, const std::vector<Axis>& axes) {
  const std::size_t d = axes.size();
  H5Id grid = make_group(cx, f, "grid");
  std::vector<const char*> names;
  std::vector<double> lower, upper;
  std::vector<std::int64_t> nodes;
  std::vector<std::int8_t> periodic;
  for (const auto& a : axes) {
    names.push_back(a.name.c_str());
    lower.push_back(a.lo);
    upper.push_back(a.hi);
    nodes.push_back(static_cast<std::int64_t>(a.nodes));
    periodic.push_back(a.periodic ? 1 : 0);
  }
  const std::vector<hsize_t> dd{d};
  {  // fixed-length strings: nothing in the global heap, which HDF5 reads unchecked
    std::size_t width = 1;
    for (const auto& a : axes) width = std::max(width, a.name.size() + 1);
    H5Id type = fixed_string_type(cx, width);
    std::vector<char> packed(width * d, '\0');
    for (std::size_t k = 0; k < d; ++k) std::memcpy(packed.data() + k * width, axes[k].name.data(), axes[k].name.size());
    H5Id ds = make_dataset(cx, grid, "names", type, dd);
    cx.check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()), "writing dataset", "grid/names");
  }
  write_doubles(cx, grid, "lower", dd, lower.data());
  write_doubles(cx, grid, "upper", dd, upper.data());
  {
    H5Id ds = make_dataset(cx, grid, "nodes", H5T_STD_I64LE, dd);
    cx.check(H5Dwrite(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, nodes.data()), "writing dataset",
             "grid/nodes");
  }
  {
    H5Id ds = make_dataset(cx, grid, "periodic", H5T_STD_I8LE, dd);
    cx.check(H5Dwrite(ds, H5T_NATIVE_INT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, periodic.data()), "writing dataset",
             "grid/periodic");
  }
  H5Id points = make_group(cx, grid, "points");
  for (const auto& a : axes) {
    const std::vector<double> x = a.points();
    write_doubles(cx, points, a.name, {a.nodes}, x.data());
  }
}

void write_convergence_attrs(const Context& cx, hid_t stage_group, const StageConvergence& c) {
  // created with the layout's placeholders (write_stages), written over in place after the solve
  const auto put = [&](const char* name, double v) {
    if (!has_attr(stage_group, name)) {
      write_attr_num(cx, stage_group, name, v);
      return;
    }
    H5Id attr(cx.check(H5Aopen(stage_group, name, H5P_DEFAULT), fmt::format("cannot open attribute '{}'", name)),
              H5Aclose);
    cx.check(H5Awrite(attr, H5T_NATIVE_DOUBLE, &v), "writing attribute", name);
  };
  put("converge_tolerance", c.tolerance);
  put("converge_window", c.window);
  put("converged_after", c.time);
  put("residual", c.residual);
  put("zero_set_settled_after", c.zero_set_time);
  put("largest_change", c.largest_change);
  put("converge_band", c.band);  // inf: every node
}

void ValueFileStream::Impl::write_convergence(std::size_t, const StageConvergence&) {
  throw std::logic_error("a distributed value file holds no stage solved to convergence");
}

void ValueFileStream::Impl::write_residual(std::size_t, const double*) {
  throw std::logic_error("a distributed value file holds no stage solved to convergence");
}

/// The group "stages": each stage's attributes, snapshot times and values (one chunk a snapshot or less).
void write_stages(const Context& cx, hid_t f, const ValueFile& vf, const ArrayWriter& arrays_out) {
  H5Id stages = make_group(cx, f, "stages");
  write_attr_num(cx, stages, "count", vf.stages.size());
  for (std::size_t i = 0; i < vf.stages.size(); ++i) {
    const auto& st = vf.stages[i];
    H5Id g = make_group(cx, stages, std::to_string(i));
    write_attr(cx, g, "name", st.name);
    write_attr(cx, g, "description", st.description);
    write_attr_num(cx, g, "t0", st.t0);
    write_attr_num(cx, g, "t1", st.t1);
    write_attr_num(cx, g, "bound", st.bound ? 1 : 0);
    write_attr_num(cx, g, "answer_chain", st.answer_chain ? 1 : 0);
    if (!st.memory.empty()) write_attr(cx, g, "memory", st.memory);
    // a stage that converges during a streamed solve gets its attributes in
    // the layout, NaN until then: overwritten in place, they never grow the
    // file past the layout's size (which a distributed writer cuts it to)
    if (st.converged || st.converges) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      write_convergence_attrs(cx, g, st.converged.value_or(StageConvergence{nan, nan, nan, nan, nan, nan, nan}));
    }
    std::vector<double> ts;
    std::vector<const double*> arrays;
    for (const auto& sn : st.snapshots) {
      ts.push_back(sn.time);
      arrays.push_back(sn.values.data());
    }
    write_doubles(cx, g, "times", {ts.size()}, ts.data());
    arrays_out(g, "values", arrays, /*leading=*/true);
    if (vf.error) {
      std::vector<const double*> errors;
      for (const auto& sn : st.snapshots) errors.push_back(sn.errors.data());
      arrays_out(g, kStageErrorDataset, errors, /*leading=*/true);
    }
    if (st.converges) arrays_out(g, kStageResidualDataset, {st.residual.data()}, /*leading=*/false);
  }
}

void write_file_contents(const Context& cx, hid_t f, const ValueFile& vf, const ArrayWriter& arrays_out) {
  write_attr(cx, f, "format", "hjc-value-function");
  write_attr_num(cx, f, "format_version", 1);
  write_attr(cx, f, "hjc_version", vf.hjc_version);
  write_attr(cx, f, "spec_name", vf.spec_name);
  write_attr(cx, f, "spec_source", vf.spec_source);
  write_attr(cx, f, "spec_text", vf.spec_text);
  write_attr(cx, f, "plan_json", vf.plan_json);
  write_attr(cx, f, "settings_json", vf.settings_json);
  write_attr_num(cx, f, "any_bound", vf.any_bound ? 1 : 0);
  write_attr(cx, f, "bound_note", vf.bound_note);
  write_attr(cx, f, "axis_order", value_file_axis_order);
  write_attr(cx, f, "store_precision", vf.single_precision ? "single" : "double");
  write_attr(cx, f, "precision", to_string(vf.precision));
  write_attr_num(cx, f, "output_every", vf.output_every);
  write_attr(cx, f, "output_rule", vf.output_rule);
  if (vf.error) {
    write_attr(cx, f, "error_estimate", vf.error->method);
    write_attr_num(cx, f, "error_order", vf.error->order);
  }

  write_grid(cx, f, vf.axes);

  arrays_out(f, "value", {vf.answer.values.data()}, /*leading=*/false);
  {
    H5Id ds(cx.check(H5Dopen2(f, "value", H5P_DEFAULT), "cannot open dataset 'value'"), H5Dclose);
    write_attr_num(cx, ds, "time", vf.answer.time);
  }
  if (vf.error) {
    arrays_out(f, kAnswerErrorDataset, {vf.answer.errors.data()}, /*leading=*/false);
    H5Id ds(cx.check(H5Dopen2(f, kAnswerErrorDataset, H5P_DEFAULT), "cannot open dataset 'error'"), H5Dclose);
    write_attr_num(cx, ds, "time", vf.answer.time);
  }
  const auto times = vf.times();
  write_doubles(cx, f, "times", {times.size()}, times.data());
  write_doubles(cx, f, "output_times", {vf.output_times.size()}, vf.output_times.data());

  write_stages(cx, f, vf, arrays_out);
}

void validate_axes(const std::string& path, const ValueFile& vf) {
  auto bad = [&](const std::string& why) { throw ValueFileError(fmt::format("{}: not written: {}", path, why)); };
  if (vf.axes.empty()) bad("the grid has no axes");
  for (const auto& a : vf.axes) {
    if (a.name.empty() || a.name.find('/') != std::string::npos || a.name == "." )
      bad(fmt::format("axis name '{}' is not usable as an HDF5 name", a.name));
    if (!std::isfinite(a.lo) || !std::isfinite(a.hi) || !(a.lo < a.hi))
      bad(fmt::format("axis {} has bounds [{}, {}]", a.name, a.lo, a.hi));
    if (a.nodes == 0) bad(fmt::format("axis {} has no nodes", a.name));
  }
}

void validate_value_file(const std::string& path, const ValueFile& vf) {
  validate_axes(path, vf);
  auto bad = [&](const std::string& why) { throw ValueFileError(fmt::format("{}: not written: {}", path, why)); };
  const std::size_t n = vf.piece ? vf.piece->nodes() : node_count(vf.axes);
  if (vf.answer.values.size() != n)
    bad(fmt::format("the answer has {} values, the grid {} nodes", vf.answer.values.size(), n));
  for (const auto& st : vf.stages) {
    for (const auto& sn : st.snapshots)
      if (sn.values.size() != n)
        bad(fmt::format("stage {} at t = {} has {} values, the grid {} nodes", st.name, sn.time, sn.values.size(), n));
    if (st.converges && st.residual.size() != n)
      bad(fmt::format("stage {}'s residual has {} values, the grid {} nodes", st.name, st.residual.size(), n));
  }
  if (!vf.error) return;
  if (vf.piece) bad("a distributed solve's file holds no error estimate");
  const auto check_errors = [&](const std::vector<double>& e, const std::string& what) {
    if (e.size() != n) bad(fmt::format("the error estimate of {} has {} values, the grid {} nodes", what, e.size(), n));
    for (double x : e)
      if (!(x >= 0) || !std::isfinite(x)) bad(fmt::format("the error estimate of {} is {} at a node", what, x));
  };
  check_errors(vf.answer.errors, "the answer");
  for (const auto& st : vf.stages)
    for (const auto& sn : st.snapshots) check_errors(sn.errors, fmt::format("stage {} at t = {}", st.name, sn.time));
}

namespace {

/// The value arrays of a file: how many, and their bytes raw (an error
/// estimate: one float32 array beside every value array).
struct ArrayBytes {
  std::uint64_t arrays = 1, raw = 0, nodes = 0, elem = 0;
};

ArrayBytes array_bytes(const ValueFile& vf) {
  ArrayBytes a;
  a.nodes = node_count(vf.axes);
  a.elem = vf.single_precision ? sizeof(float) : sizeof(double);
  for (const auto& st : vf.stages) a.arrays += st.snapshots.size() + (st.converges ? 1 : 0);
  a.raw = a.arrays * a.nodes * (a.elem + (vf.error ? sizeof(float) : 0));
  return a;
}

}  // namespace

/// An upper bound on the bytes of the file: every value array raw (deflate
/// never expands a chunk by more than deflateBound's margin, about 0.1%, and
/// the stored planes by 5 bytes per 64 KiB), the attributes' text, and room
/// for HDF5's own structures (superblock, object headers, chunk indices).
std::uint64_t file_size_bound(const ValueFile& vf) {
  const ArrayBytes a = array_bytes(vf);
  const std::uint64_t chunks = a.arrays * (1 + a.nodes * a.elem / kChunkBytes) * (vf.error ? 2 : 1);
  std::uint64_t text = 0;
  for (const std::string* t : {&vf.hjc_version, &vf.spec_name, &vf.spec_source, &vf.spec_text, &vf.plan_json,
                               &vf.settings_json, &vf.bound_note, &vf.output_rule})
    text += t->size();
  if (vf.error) text += vf.error->method.size();
  std::uint64_t grid = 0;
  for (const auto& ax : vf.axes) grid += ax.nodes * sizeof(double) + ax.name.size() + 64;
  return a.raw + a.raw / 500 + chunks * 4096 + 2 * text + 8 * a.arrays * sizeof(double) + grid +
         (std::uint64_t{1} << 20);
}

/// Of file_size_bound, what is not the arrays' chunks: HDF5's structures
/// and the attributes, room kept for them to the end.
std::uint64_t file_metadata_bound(const ValueFile& vf) {
  const ArrayBytes a = array_bytes(vf);
  return file_size_bound(vf) - a.raw - a.raw / 500;
}

H5Id create_reserved(const Context& cx, const std::string& name, int fd, const ValueFile& vf, bool budgeted) {
  // `budgeted` (the writes keep below a file size limit themselves:
  // SerialStream's budget): no more than the limit, so that a file that
  // fits once compressed is not refused for its uncompressed bound
  std::uint64_t bound = file_size_bound(vf);
  if (const std::uint64_t limit = file_size_limit(); budgeted && limit != 0) bound = std::min(bound, limit);
  return create_reserved(cx, name, fd, bound);
}


void ValueFileStream::Impl::write_errors(std::size_t, const std::vector<std::size_t>&,
                                         const std::vector<const double*>&) {
  throw std::logic_error("this value-file writer stores no error estimate");
}

void ValueFileStream::Impl::write_with_errors(std::size_t stage, const std::vector<std::size_t>& rows,
                                              const std::vector<const double*>& arrays,
                                              const std::vector<const double*>& errors) {
  write(stage, rows, arrays);
  write_errors(stage, rows, errors);
}

namespace {

/// The one-process stream: the file is created under its temporary name
/// with HDF5's default driver, the disk space for the whole file reserved
/// first (posix_fallocate of file_size_bound), so that a full disk or a file
/// size limit is a clear error before HDF5 writes anything: HDF5 itself never
/// meets a failed write (which once left a file it could neither flush nor
/// close, and crashed the library's shutdown at exit). The reserved space
/// beyond HDF5's end of file is cut off after it closes the file. (A file
/// system that cannot reserve space gets none; a full disk there is an HDF5
/// write error, reported as such.)
class SerialStream final : public ValueFileStream::Impl {
 public:
  SerialStream(const std::string& path, const ValueFile& skeleton)
      : cx_{path},
        target_(path),
        single_(skeleton.single_precision),
        pool_(skeleton.write_threads ? skeleton.write_threads : std::max(1u, std::thread::hardware_concurrency())) {
    namespace fs = std::filesystem;
    dir_ = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
    if (target_.filename().empty()) throw ValueFileError(fmt::format("{}: not a file name", path));
    for (const auto& a : skeleton.axes) grid_.push_back(a.nodes);
    tmp_ = temporary_name(target_);
    // Create the temporary file ourselves first: a clear message ("Permission
    // denied", "No such file or directory") when the directory is unusable.
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd_ < 0) {
      const int err = errno;
      throw ValueFileError(fmt::format("{}: cannot write in {}: {}", path, dir_.string(), std::strerror(err)));
    }
    register_pending_file(tmp_.string());  // a signal's handler removes it (pending_files.hpp)
    try {
      QuietHdf5 quiet;
      try {
        f_ = create_reserved(cx_, tmp_.string(), fd_, skeleton, /*budgeted=*/true);
        write_file_contents(cx_, f_, skeleton, [&](hid_t parent, const std::string& name,
                                                   const std::vector<const double*>& arrays, bool leading) {
          const bool error = name == kAnswerErrorDataset || name == kStageErrorDataset;
          const bool residual = name == kStageResidualDataset;  // of the stage whose values came last
          H5Id ds = create_value_arrays(cx_, parent, name, grid_, arrays.size(), leading, single_ || error || residual);
          if (residual) residuals_[stages_.size() - 1] = std::move(ds);
          else if (error && !leading) answer_errors_ = std::move(ds);
          else if (error) stage_errors_.push_back(std::move(ds));
          else if (!leading) answer_ = std::move(ds);
          else stages_.push_back(std::move(ds));
        });
        if ((limit_ = file_size_limit()) != 0) {
          hsize_t size = 0;
          if (H5Fget_filesize(f_, &size) < 0) cx_.fail("cannot get the file's size");
          used_ = size;
          metadata_ = file_metadata_bound(skeleton);
        }
      } catch (const std::system_error& e) {
        throw ValueFileError(fmt::format("{}: cannot write the file in {}: {}", path, dir_.string(), e.code().message()));
      }
    } catch (...) {
      discard();
      throw;
    }
  }

  ~SerialStream() override { discard(); }

  void write(std::size_t stage, const std::vector<std::size_t>& rows, const std::vector<const double*>& arrays) override {
    QuietHdf5 quiet;
    const bool answer = stage == kAnswerDataset;
    const std::string name = answer ? std::string("value") : fmt::format("stages/{}/values", stage);
    write_value_rows(cx_, answer ? answer_.get() : stages_.at(stage).get(), name, grid_, !answer, rows, arrays,
                     single_, pool_, budget());
  }

  void write_errors(std::size_t stage, const std::vector<std::size_t>& rows,
                    const std::vector<const double*>& arrays) override {
    QuietHdf5 quiet;
    write_value_rows(cx_, grid_, {errors_write(stage, rows, arrays)}, pool_, budget());
  }

  void write_with_errors(std::size_t stage, const std::vector<std::size_t>& rows,
                         const std::vector<const double*>& arrays,
                         const std::vector<const double*>& errors) override {
    QuietHdf5 quiet;
    const bool answer = stage == kAnswerDataset;
    RowsWrite values{answer ? answer_.get() : stages_.at(stage).get(),
                     answer ? std::string("value") : fmt::format("stages/{}/values", stage),
                     !answer,
                     rows,
                     arrays,
                     single_};
    write_value_rows(cx_, grid_, {std::move(values), errors_write(stage, rows, errors)}, pool_, budget());
  }

  void write_residual(std::size_t stage, const double* residual) override {
    QuietHdf5 quiet;
    auto it = residuals_.find(stage);
    if (it == residuals_.end())
      throw std::logic_error(fmt::format("{}: stage {} has no residual dataset", cx_.path, stage));
    write_value_rows(cx_, it->second.get(), fmt::format("stages/{}/{}", stage, kStageResidualDataset), grid_,
                     /*leading=*/false, {0}, {residual}, /*single=*/true, pool_, budget());
  }

  void write_convergence(std::size_t stage, const StageConvergence& c) override {
    QuietHdf5 quiet;
    const std::string name = fmt::format("stages/{}", stage);
    H5Id g(cx_.check(H5Gopen2(f_, name.c_str(), H5P_DEFAULT), fmt::format("no group '{}'", name)), H5Gclose);
    write_convergence_attrs(cx_, g, c);
  }

  void commit(const std::function<bool()>& stop_requested) override {
    namespace fs = std::filesystem;
    {
      QuietHdf5 quiet;
      answer_.reset();
      stages_.clear();
      answer_errors_.reset();
      stage_errors_.clear();
      residuals_.clear();
      close_reserved(cx_, f_, fd_, dir_.string());
    }
    if (stop_requested && stop_requested()) throw ValueFileError(fmt::format("{}: interrupted; not written", cx_.path));
    const int rc = ::close(fd_);
    fd_ = -1;
    if (rc != 0) {
      const int err = errno;
      throw ValueFileError(fmt::format("{}: cannot write the file in {}: {}", cx_.path, dir_.string(), std::strerror(err)));
    }
    std::error_code ec;
    fs::rename(tmp_, target_, ec);
    if (ec) throw ValueFileError(fmt::format("{}: cannot rename the finished file into place: {}", cx_.path, ec.message()));
    committed_ = true;
    unregister_pending_file(tmp_.string());
  }

 private:
  /// Closes what is open and removes the temporary file (unless committed).
  void discard() noexcept {
    QuietHdf5 quiet;
    answer_.reset();
    stages_.clear();
    answer_errors_.reset();
    stage_errors_.clear();
    f_.reset();
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    if (!committed_) {
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
      unregister_pending_file(tmp_.string());
    }
  }

  /// The write of `arrays` as the error rows `rows` of stage `stage` (or of the answer).
  RowsWrite errors_write(std::size_t stage, const std::vector<std::size_t>& rows,
                         const std::vector<const double*>& arrays) const {
    const bool answer = stage == kAnswerDataset;
    if (answer ? answer_errors_.get() < 0 : stage >= stage_errors_.size())
      throw std::logic_error(fmt::format("{}: the file's layout has no error arrays", cx_.path));
    return RowsWrite{answer ? answer_errors_.get() : stage_errors_[stage].get(),
                     answer ? std::string(kAnswerErrorDataset) : fmt::format("stages/{}/{}", stage, kStageErrorDataset),
                     !answer,
                     rows,
                     arrays,
                     /*single=*/true,
                     kErrorStoredPlanes};
  }

  /// Under a file size limit: each chunk is counted before HDF5 writes it,
  /// with room kept for HDF5's structures, so that no write meets EFBIG
  /// (HDF5 never meets a failed write); a file that will not fit is then a
  /// clear error while nothing has failed.
  std::function<void(std::size_t)> budget() {
    if (limit_ == 0) return {};
    return [this](std::size_t bytes) {
      if (used_ + bytes + metadata_ > limit_)
        throw ValueFileError(fmt::format("{}: cannot write the file in {}: File too large: it needs more than the "
                                         "file size limit (ulimit -f) of {} bytes",
                                         cx_.path, dir_.string(), limit_));
      used_ += bytes;
    };
  }

  Context cx_;
  std::filesystem::path target_, dir_, tmp_;
  std::uint64_t limit_ = 0, used_ = 0, metadata_ = 0;  // budget()
  bool single_ = false;
  std::vector<hsize_t> grid_;
  ThreadPool pool_;
  int fd_ = -1;
  H5Id f_, answer_, answer_errors_;
  std::vector<H5Id> stages_, stage_errors_;
  std::map<std::size_t, H5Id> residuals_;  // stage -> its residual dataset (stages of unbounded windows)
  bool committed_ = false;
};

}  // namespace

std::unique_ptr<ValueFileStream::Impl> open_serial_stream(const std::string& path, const ValueFile& skeleton) {
  return std::make_unique<SerialStream>(path, skeleton);
}

void write_value_file(const std::string& path, const ValueFile& file, const std::function<bool()>& stop_requested) {
  validate_value_file(path, file);
  ValueFileStream out(path, file);
  if (file.error) out.write_answer(file.answer.values.data(), file.answer.errors.data());
  else out.write_answer(file.answer.values.data());
  for (std::size_t i = 0; i < file.stages.size(); ++i) {
    for (const auto& sn : file.stages[i].snapshots) {
      if (file.error) out.write_snapshot(i, sn.time, sn.values.data(), sn.errors.data());
      else out.write_snapshot(i, sn.time, sn.values.data());
    }
    if (file.stages[i].converges) out.write_residual(i, file.stages[i].residual.data());
  }
  out.commit(stop_requested);
}

}  // namespace hjc::rt
