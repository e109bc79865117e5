#include "runtime/io/value_file.hpp"

// Reading the layout of value_file.hpp and checking it, once, for every
// command and for Python: a regular file (a FIFO would block), the format
// attribute, the grid (named, finite, ascending axes whose node counts
// multiply without overflow), every value array's type and shape against
// the grid and its memory against the machine's before it is read, finite
// values, and stage slices and snapshot times in order.

#include "runtime/io/h5.hpp"
#include "runtime/io/value_file_layout.hpp"
#include "runtime/io/input_path.hpp"

#include <fmt/core.h>

#include "runtime/memory.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>
#include <sys/stat.h>

namespace hjc::rt {

using namespace h5;

namespace {

/// The axes of the group "grid".
void read_grid(const Context& cx, hid_t f, ValueFile& vf) {
  H5Id grid(cx.check(H5Gopen2(f, "grid", H5P_DEFAULT), "no group 'grid'"), H5Gclose);
  auto lower = read_vector<double>(cx, grid, "lower", H5T_NATIVE_DOUBLE);
  auto upper = read_vector<double>(cx, grid, "upper", H5T_NATIVE_DOUBLE);
  auto nodes = read_vector<std::int64_t>(cx, grid, "nodes", H5T_NATIVE_INT64);
  auto periodic = read_vector<std::int8_t>(cx, grid, "periodic", H5T_NATIVE_INT8);
  std::vector<std::string> names;
  {
    H5Id ds = open_dataset(cx, grid, "names");
    std::size_t count = 1;
    for (auto n : dataset_dims(cx, ds, "grid/names")) count *= n;
    if (count == 0 || count > static_cast<std::size_t>(kMaxDims))
      cx.fail(fmt::format("the grid has {} axes (1 to {} expected)", count, kMaxDims));
    H5Id ftype(cx.check(H5Dget_type(ds), "H5Dget_type"), H5Tclose);
    if (H5Tget_class(ftype) != H5T_STRING) cx.fail("grid/names is not a list of strings");
    if (H5Tis_variable_str(ftype) > 0) {  // as files before fixed-length names were written
      H5Id type = string_type(cx);
      std::vector<char*> raw(count, nullptr);
      cx.check(H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()), "reading dataset", "grid/names");
      for (char* p : raw) {
        names.emplace_back(p ? p : "");
        if (p) H5free_memory(p);
      }
    } else {
      const std::size_t width = H5Tget_size(ftype);
      if (width == 0 || width > 4096) cx.fail(fmt::format("grid/names holds strings of {} bytes", width));
      std::vector<char> packed(width * count + 1, '\0');
      cx.check(H5Dread(ds, ftype, H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()), "reading dataset", "grid/names");
      for (std::size_t k = 0; k < count; ++k) names.emplace_back(packed.data() + k * width, strnlen(packed.data() + k * width, width));
    }
  }
  const std::size_t d = names.size();
  if (d == 0 || d > static_cast<std::size_t>(kMaxDims)) cx.fail(fmt::format("the grid has {} axes (1 to {} expected)", d, kMaxDims));
  if (lower.size() != d || upper.size() != d || nodes.size() != d || periodic.size() != d)
    cx.fail("the grid datasets disagree on the number of axes");
  std::size_t total = 1;
  for (std::size_t k = 0; k < d; ++k) {
    if (names[k].empty()) cx.fail(fmt::format("axis {} has an empty name", k));
    for (std::size_t j = 0; j < k; ++j)
      if (names[j] == names[k]) cx.fail(fmt::format("two axes are named '{}'", names[k]));
    if (nodes[k] <= 0) cx.fail(fmt::format("axis {} has {} nodes", names[k], nodes[k]));
    if (!std::isfinite(lower[k]) || !std::isfinite(upper[k]) || !(lower[k] < upper[k]))
      cx.fail(fmt::format("axis {} has bounds [{}, {}] (finite, lower < upper expected)", names[k], lower[k], upper[k]));
    if (__builtin_mul_overflow(total, static_cast<std::size_t>(nodes[k]), &total) ||
        total > (std::numeric_limits<std::size_t>::max() / sizeof(double)))
      cx.fail("the grid's node counts multiply to more nodes than any memory holds");
    vf.axes.push_back({names[k], lower[k], upper[k], static_cast<std::size_t>(nodes[k]), periodic[k] != 0});
  }
}

/// Fails unless dataset `ds` holds floating-point numbers (a value array).
void expect_floats(const Context& cx, hid_t ds, const std::string& name) {
  H5Id type(cx.check(H5Dget_type(ds), fmt::format("the type of dataset '{}'", name)), H5Tclose);
  if (H5Tget_class(type) != H5T_FLOAT) cx.fail(fmt::format("dataset '{}' does not hold floating-point values", name));
}

/// Fails unless every value is a finite number (V is finite at every node).
void expect_finite(const Context& cx, const std::vector<double>& values, const std::string& what) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) cx.fail(fmt::format("{} is {} at node {}: the file is damaged", what, values[i], i));
}

/// Fails when `bytes` more of value arrays would not fit in memory.
void expect_memory(const Context& cx, long double bytes, const char* what) {
  const std::uint64_t limit = physical_memory_bytes();
  if (limit != 0 && bytes > static_cast<long double>(limit))
    cx.fail(fmt::format("{} need {} of memory to read, more than this machine's {}", what,
                        format_bytes(static_cast<std::uint64_t>(std::min<long double>(bytes, 1.8e19L))),
                        format_bytes(limit)));
}

/// Fails unless every error estimate is a finite number >= 0.
void expect_errors(const Context& cx, const std::vector<double>& errors, const std::string& what) {
  for (std::size_t i = 0; i < errors.size(); ++i)
    if (!std::isfinite(errors[i]) || errors[i] < 0)
      cx.fail(fmt::format("{} is {} at node {} (an error estimate is a finite number >= 0): the file is damaged", what,
                          errors[i], i));
}

/// Stage `i`'s residual (a stage of an unbounded window): one array of the
/// grid, finite and >= 0.
void read_residual(const Context& cx, hid_t g, std::size_t i, std::size_t n, ValueStage& st) {
  const std::string name = fmt::format("stages/{}/{}", i, kStageResidualDataset);
  H5Id ds = open_dataset(cx, g, kStageResidualDataset);
  expect_floats(cx, ds, name);
  const auto dims = dataset_dims(cx, ds, name);
  std::size_t count = 1;
  for (auto d : dims) count *= d;
  if (count != n) cx.fail(fmt::format("{} does not hold one array of the grid", name));
  st.residual.resize(n);
  cx.check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, st.residual.data()), "reading dataset",
           name);
  expect_errors(cx, st.residual, name);
}

/// The values (or, `errors`, their error estimates: dataset "errors") of
/// stage `i` (group `g`, its snapshot times already in `st`): one snapshot
/// at a time (a chunk each), converted to double whatever the stored
/// precision; `n` nodes a snapshot.
void read_stage_values(const Context& cx, hid_t g, std::size_t i, std::size_t n, ValueStage& st, bool errors = false) {
  const std::size_t m = st.snapshots.size();
  const char* dataset = errors ? "errors" : "values";
  const std::string name = fmt::format("stages/{}/{}", i, dataset);
  H5Id ds = open_dataset(cx, g, dataset);
  expect_floats(cx, ds, name);
  const auto dims = dataset_dims(cx, ds, name);
  std::size_t per = 1;
  for (std::size_t k = 1; k < dims.size(); ++k) per *= dims[k];
  if (dims.empty() || dims[0] != m || per != n)
    cx.fail(fmt::format("{} does not hold {} snapshots of the grid", name, m));
  H5Id file_space(cx.check(H5Dget_space(ds), "H5Dget_space"), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0), one(dims.begin(), dims.end());
  one[0] = 1;
  const hsize_t flat = n;
  H5Id mem_space(cx.check(H5Screate_simple(1, &flat, nullptr), "H5Screate_simple"), H5Sclose);
  for (std::size_t k = 0; k < m; ++k) {
    start[0] = k;
    cx.check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, one.data(), nullptr),
             "selecting snapshot of", name);
    auto& values = errors ? st.snapshots[k].errors : st.snapshots[k].values;
    values.resize(n);
    cx.check(H5Dread(ds, H5T_NATIVE_DOUBLE, mem_space, file_space, H5P_DEFAULT, values.data()), "reading dataset",
             name);
    if (errors)
      expect_errors(cx, values, fmt::format("{} at t = {}", name, st.snapshots[k].time));
    else
      expect_finite(cx, values, fmt::format("{} at t = {}", name, st.snapshots[k].time));
  }
}

/// The group "stages" (values only `with_stages`); `n` nodes a snapshot.
void read_stages(const Context& cx, hid_t f, std::size_t n, bool with_stages, ValueFile& vf) {
  if (H5Lexists(f, "stages", H5P_DEFAULT) <= 0) return;
  H5Id stages(cx.check(H5Gopen2(f, "stages", H5P_DEFAULT), "cannot open group 'stages'"), H5Gclose);
  const double declared = read_attr_double(cx, stages, "count");
  H5G_info_t info{};
  cx.check(H5Gget_info(stages, &info), "reading group", "stages");
  if (!(declared >= 0) || declared > static_cast<double>(info.nlinks))
    cx.fail(fmt::format("group 'stages' says it has {} stages but holds {}", declared, info.nlinks));
  const auto count = static_cast<std::size_t>(declared);
  long double arrays = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const std::string gname = std::to_string(i);
    H5Id g(cx.check(H5Gopen2(stages, gname.c_str(), H5P_DEFAULT), fmt::format("no group 'stages/{}'", i)), H5Gclose);
    ValueStage st;
    st.name = read_attr_string(cx, g, "name");
    st.description = read_attr_string(cx, g, "description");
    st.t0 = read_attr_double(cx, g, "t0");
    st.t1 = read_attr_double(cx, g, "t1");
    st.bound = read_attr_double(cx, g, "bound") != 0.0;
    st.answer_chain = read_attr_double(cx, g, "answer_chain") != 0.0;
    st.memory = read_attr_string(cx, g, "memory");
    if (const double after = read_attr_double(cx, g, "converged_after", std::nan("")); !std::isnan(after)) {
      StageConvergence c;
      c.tolerance = read_attr_double(cx, g, "converge_tolerance");
      c.window = read_attr_double(cx, g, "converge_window");
      c.time = after;
      c.residual = read_attr_double(cx, g, "residual");
      c.zero_set_time = read_attr_double(cx, g, "zero_set_settled_after");
      c.largest_change = read_attr_double(cx, g, "largest_change", c.residual);
      c.band = read_attr_double(cx, g, "converge_band", kInf);
      st.converged = c;
    }
    // a stage of an unbounded window is [t0, inf)
    if (!std::isfinite(st.t0) || !(std::isfinite(st.t1) || (st.converged && st.t1 == kInf)) || st.t1 < st.t0)
      cx.fail(fmt::format("stage {} has the slice [{}, {}] (finite, t0 <= t1 expected)", i, st.t0, st.t1));
    auto ts = read_vector<double>(cx, g, "times", H5T_NATIVE_DOUBLE);
    const double tol = 1e-9 * std::max(1.0, std::abs(std::isfinite(st.t1) ? st.t1 : st.t0));
    for (std::size_t k = 0; k < ts.size(); ++k) {
      if (!std::isfinite(ts[k]) || ts[k] < st.t0 - tol || ts[k] > st.t1 + tol)
        cx.fail(fmt::format("stage {} has a snapshot at t = {}, outside its slice [{}, {}]", i, ts[k], st.t0, st.t1));
      if (k > 0 && !(ts[k - 1] < ts[k]))
        cx.fail(fmt::format("stage {}'s snapshot times are not ascending ({} then {})", i, ts[k - 1], ts[k]));
    }
    for (double t : ts) st.snapshots.push_back(ValueSnapshot{t, {}, {}});
    arrays += static_cast<long double>(ts.size()) * (vf.error ? 2 : 1);  // an error array beside each
    if (with_stages) expect_memory(cx, arrays * static_cast<long double>(n) * sizeof(double), "the stages' snapshots");
    if (with_stages && !ts.empty()) read_stage_values(cx, g, i, n, st);
    if (with_stages && !ts.empty() && vf.error) read_stage_values(cx, g, i, n, st, /*errors=*/true);
    if (H5Lexists(g, kStageResidualDataset, H5P_DEFAULT) > 0) {
      st.converges = true;
      if (with_stages) read_residual(cx, g, i, n, st);
    }
    vf.stages.push_back(std::move(st));
  }
}

/// The root's attributes (all but format and axis_order).
void read_attributes(const Context& cx, hid_t f, ValueFile& vf) {
  vf.hjc_version = read_attr_string(cx, f, "hjc_version");
  vf.spec_name = read_attr_string(cx, f, "spec_name");
  vf.spec_source = read_attr_string(cx, f, "spec_source");
  vf.spec_text = read_attr_string(cx, f, "spec_text");
  vf.plan_json = read_attr_string(cx, f, "plan_json");
  vf.settings_json = read_attr_string(cx, f, "settings_json");
  vf.any_bound = read_attr_double(cx, f, "any_bound") != 0.0;
  vf.bound_note = read_attr_string(cx, f, "bound_note");
  vf.single_precision = read_attr_string(cx, f, "store_precision") == "single";
  vf.precision = read_attr_string(cx, f, "precision") == "single" ? Precision::float32 : Precision::float64;
  vf.output_every = read_attr_double(cx, f, "output_every");
  vf.output_rule = read_attr_string(cx, f, "output_rule");
  // an error estimate (files without the attribute, older ones included, have none)
  if (has_attr(f, "error_estimate")) {
    vf.error = ErrorEstimateInfo{read_attr_string(cx, f, "error_estimate"), read_attr_double(cx, f, "error_order", 1.0)};
    if (!(vf.error->order > 0) || !std::isfinite(vf.error->order))
      cx.fail(fmt::format("attribute 'error_order' is {} (a number > 0 expected)", vf.error->order));
  }
}

/// The dataset "value" (one dimension per axis, the grid's node counts) and its time; `n` nodes.
void read_answer(const Context& cx, hid_t f, std::size_t n, ValueFile& vf) {
  H5Id ds = open_dataset(cx, f, "value");
  expect_floats(cx, ds, "value");
  auto dims = dataset_dims(cx, ds, "value");
  if (dims.size() != vf.axes.size()) cx.fail("dataset 'value' does not have one dimension per axis");
  for (std::size_t k = 0; k < dims.size(); ++k)
    if (dims[k] != vf.axes[k].nodes) cx.fail(fmt::format("dataset 'value' has {} entries along axis {}, the grid {}", dims[k], vf.axes[k].name, vf.axes[k].nodes));
  vf.answer.time = read_attr_double(cx, ds, "time");
  if (!std::isfinite(vf.answer.time)) cx.fail(fmt::format("dataset 'value' is at t = {}", vf.answer.time));
  expect_memory(cx, static_cast<long double>(n) * sizeof(double), "the value V(., 0) would");
  vf.answer.values.resize(n);
  cx.check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vf.answer.values.data()), "reading dataset",
           "value");
  expect_finite(cx, vf.answer.values, "V(., 0)");
}

/// The dataset "error" (the answer's error estimate, a file with vf.error): the answer's shape; `n` nodes.
void read_answer_errors(const Context& cx, hid_t f, std::size_t n, ValueFile& vf) {
  H5Id ds = open_dataset(cx, f, "error");
  expect_floats(cx, ds, "error");
  const auto dims = dataset_dims(cx, ds, "error");
  std::size_t count = 1;
  for (auto d : dims) count *= d;
  if (dims.size() != vf.axes.size() || count != n) cx.fail("dataset 'error' does not have the shape of dataset 'value'");
  expect_memory(cx, 2.0L * static_cast<long double>(n) * sizeof(double), "V(., 0) and its error estimate");
  vf.answer.errors.resize(n);
  cx.check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vf.answer.errors.data()), "reading dataset",
           "error");
  expect_errors(cx, vf.answer.errors, "the error estimate of V(., 0)");
}

}  // namespace

ValueFile read_value_file(const std::string& path, bool with_stages) {
  const Context cx{path};
  // what is at the path, before HDF5 opens it (a FIFO would block every reader)
  if (const auto problem = input_path_problem(path, "a value file"))
    throw ValueFileError(fmt::format("{}: {}", path, *problem));
  QuietHdf5 quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) throw ValueFileError(fmt::format("{}: not an HDF5 file", path));
  // closing the file closes whatever a failed read left open: a damaged
  // file must not keep HDF5 from shutting down
  H5Id fapl(cx.check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate"), H5Pclose);
  cx.check(H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG), "H5Pset_fclose_degree", path);
  H5Id f(cx.check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl), "cannot open the file"), H5Fclose);
  if (read_attr_string(cx, f, "format") != "hjc-value-function")
    throw ValueFileError(fmt::format("{}: not an hjc value-function file (no format = \"hjc-value-function\")", path));

  ValueFile vf;
  read_attributes(cx, f, vf);
  read_grid(cx, f, vf);
  const std::size_t n = node_count(vf.axes);
  read_answer(cx, f, n, vf);
  if (vf.error) read_answer_errors(cx, f, n, vf);
  if (H5Lexists(f, "output_times", H5P_DEFAULT) > 0)
    vf.output_times = read_vector<double>(cx, f, "output_times", H5T_NATIVE_DOUBLE);
  read_stages(cx, f, n, with_stages, vf);
  return vf;
}

void skip_hdf5_shutdown_at_exit() { H5dont_atexit(); }

}  // namespace hjc::rt
