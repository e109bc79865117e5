#include "runtime/io_hdf5.hpp"

#include "runtime/parallel.hpp"

#include <hdf5.h>
#include <zlib.h>

#include <fmt/core.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <system_error>
#include <thread>
#include <unistd.h>
#include <fcntl.h>
#include <sys/stat.h>

namespace hjc::rt {

const char* const value_file_axis_order =
    "row-major (C order): axis 0 slowest, the last axis unit-stride; h5py gives V[i_0, ..., i_{d-1}] with i_k "
    "indexing /grid/points/<names[k]>. MATLAB h5read reverses the dimensions: use permute(V, ndims(V):-1:1).";

std::vector<double> ValueFile::times() const {
  std::vector<double> ts;
  for (const auto& st : stages)
    for (const auto& sn : st.snapshots) ts.push_back(sn.time);
  std::sort(ts.begin(), ts.end());
  ts.erase(std::unique(ts.begin(), ts.end(), [](double a, double b) { return std::abs(a - b) <= 1e-9; }), ts.end());
  return ts;
}

const std::vector<double>* ValueFile::values_at(double t) const {
  constexpr double tol = 1e-9;
  if (std::abs(t - answer.time) <= tol && !answer.values.empty()) return &answer.values;
  // At a slice boundary two chain stages hold t (one at its t1, the next at
  // its t0): the earlier slice's value is the answer's there.
  const std::vector<double>* best = nullptr;
  double best_t0 = 0;
  for (const auto& st : stages) {
    if (!st.answer_chain) continue;
    for (const auto& sn : st.snapshots)
      if (std::abs(sn.time - t) <= tol && !sn.values.empty() && (!best || st.t0 < best_t0)) {
        best = &sn.values;
        best_t0 = st.t0;
      }
  }
  return best;
}

namespace {

/// An HDF5 identifier closed on destruction.
class H5Id {
 public:
  H5Id() = default;
  H5Id(hid_t id, herr_t (*closer)(hid_t)) : id_(id), close_(closer) {}
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  H5Id(H5Id&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  H5Id& operator=(H5Id&& o) noexcept {
    std::swap(id_, o.id_);
    std::swap(close_, o.close_);
    return *this;
  }
  ~H5Id() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t get() const noexcept { return id_; }
  /// Closes now and returns the close's result. The id is given up only
  /// when it is closed (a failed close leaves it to the destructor, never
  /// open and forgotten).
  herr_t close() {
    if (id_ < 0 || !close_) return 0;
    const herr_t rc = close_(id_);
    if (rc >= 0 || H5Iis_valid(id_) <= 0) id_ = H5I_INVALID_HID;
    return rc;
  }
  operator hid_t() const noexcept { return id_; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

/// Turns HDF5's automatic error printing off for the scope (hjc reports its own).
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// The innermost HDF5 error message of the current stack ("" when none).
std::string hdf5_detail() {
  std::string msg;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
        if (n == 0 && e->desc) *static_cast<std::string*>(out) = e->desc;
        return 0;
      },
      &msg);
  return msg;
}

struct Context {
  std::string path;  // the file named to the user
  [[noreturn]] void fail(const std::string& what) const {
    std::string detail = hdf5_detail();
    throw ValueFileError(detail.empty() ? fmt::format("{}: {}", path, what)
                                        : fmt::format("{}: {} ({})", path, what, detail));
  }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }
  void check(herr_t rc, const char* what, const std::string& name) const {
    if (rc < 0) fail(fmt::format("{} '{}' failed", what, name));
  }
};

H5Id string_type(const Context& cx) {
  H5Id t(cx.check(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
  cx.check(H5Tset_size(t, H5T_VARIABLE), "H5Tset_size", "string");
  cx.check(H5Tset_cset(t, H5T_CSET_UTF8), "H5Tset_cset", "string");
  return t;
}

// ---- writing ---------------------------------------------------------------

void write_attr(const Context& cx, hid_t obj, const char* name, const std::string& value) {
  H5Id type = string_type(cx);
  H5Id space(cx.check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
  H5Id attr(cx.check(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), fmt::format("cannot create attribute '{}'", name)), H5Aclose);
  const char* p = value.c_str();
  cx.check(H5Awrite(attr, type, &p), "writing attribute", name);
}

template <class T>
void write_attr_num(const Context& cx, hid_t obj, const char* name, T value) {
  hid_t file_type = std::is_floating_point_v<T> ? H5T_IEEE_F64LE : H5T_STD_I64LE;
  hid_t mem_type = std::is_floating_point_v<T> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
  H5Id space(cx.check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
  H5Id attr(cx.check(H5Acreate2(obj, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), fmt::format("cannot create attribute '{}'", name)), H5Aclose);
  if constexpr (std::is_floating_point_v<T>) {
    double v = value;
    cx.check(H5Awrite(attr, mem_type, &v), "writing attribute", name);
  } else {
    std::int64_t v = static_cast<std::int64_t>(value);
    cx.check(H5Awrite(attr, mem_type, &v), "writing attribute", name);
  }
}

H5Id make_group(const Context& cx, hid_t parent, const std::string& name) {
  return H5Id(cx.check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       fmt::format("cannot create group '{}'", name)),
              H5Gclose);
}

/// A dataset of the given shape; `file_type`/`mem_type` describe the elements.
H5Id make_dataset(const Context& cx, hid_t parent, const std::string& name, hid_t file_type,
                  const std::vector<hsize_t>& dims) {
  H5Id space(cx.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "H5Screate_simple"),
             H5Sclose);
  return H5Id(cx.check(H5Dcreate2(parent, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       fmt::format("cannot create dataset '{}'", name)),
              H5Dclose);
}

void write_doubles(const Context& cx, hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                   const double* data) {
  H5Id ds = make_dataset(cx, parent, name, H5T_IEEE_F64LE, dims);
  cx.check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "writing dataset", name);
}

// ---- value arrays: chunked, shuffled and deflated --------------------------
//
// Every value array (/value and each /stages/<i>/values) is a chunked dataset
// with the standard shuffle and deflate filters (any HDF5 reader, h5py and
// MATLAB included, reads it without plugins). A chunk is one snapshot, cut
// along axis 0 when larger than kChunkBytes. The chunks are filtered here, on
// `write_threads` threads, and handed to HDF5 whole (H5Dwrite_chunk): the
// same bytes HDF5's own filters would store, without their single thread.

constexpr std::size_t kChunkBytes = std::size_t{8} << 20;
// zlib level 1 with run-length matching only (Z_RLE): a standard deflate
// stream (any inflate reads it) at about twice the speed of level 1's
// default strategy, for a file 1% (Air3D) to 35% (the drone at 121^2, which
// has long equal runs) larger on the example value functions. Byte planes
// whose sample does not shrink are stored (deflate's stored blocks, in the
// same stream): on the drone at 201^2 the file is 8% larger (83% of the raw
// doubles instead of 76%) and `hjc compile` 70 ms (8.5%) cheaper in CPU.
constexpr int kDeflateLevel = 1;
constexpr int kDeflateStrategy = Z_RLE;

/// A byte buffer that grows without zero-filling (the bytes are all written before they are read).
struct Bytes {
  std::unique_ptr<unsigned char[]> data;
  std::size_t size = 0, capacity = 0;
  void resize(std::size_t n) {
    if (n > capacity) {
      data.reset(new unsigned char[n]);
      capacity = n;
    }
    size = n;
  }
};

/// Where one chunk comes from: array `array`, layers [layer, layer + layers) of axis 0.
struct ChunkTask {
  std::size_t array = 0;
  std::size_t layer = 0;
  std::size_t layers = 0;
};

/// Whether deflating a byte plane pays: a sample of its first 4 KiB must
/// shrink to 80% or less (the low mantissa bytes of doubles shrink to about
/// 90%, at the full cost of deflate; the exponent bytes to a few percent).
bool plane_deflates(const unsigned char* plane, std::size_t n) {
  constexpr std::size_t kSample = 4096;
  const std::size_t m = std::min(n, kSample);
  if (m < 64) return true;
  struct Stream {  // one per thread, reset per sample
    z_stream zs{};
    bool ready = false;
    Stream() { ready = deflateInit2(&zs, kDeflateLevel, Z_DEFLATED, 15, 8, kDeflateStrategy) == Z_OK; }
    ~Stream() {
      if (ready) deflateEnd(&zs);
    }
  };
  thread_local Stream stream;
  if (!stream.ready) return true;
  z_stream& zs = stream.zs;
  deflateReset(&zs);
  unsigned char sample_out[kSample + 256];
  zs.next_in = const_cast<unsigned char*>(plane);
  zs.avail_in = static_cast<uInt>(m);
  zs.next_out = sample_out;
  zs.avail_out = static_cast<uInt>(sizeof sample_out);
  if (deflate(&zs, Z_FINISH) != Z_STREAM_END) return false;  // did not even fit: incompressible
  return zs.total_out * 5 <= m * 4;
}

/// Shuffle (byte planes, as HDF5's shuffle filter) then deflate of `count`
/// values from `src`, padded with zeros to `padded` values, stored as float
/// (single) or double; the result replaces `out` (its capacity is reused).
void filtered_chunk(const double* src, std::size_t count, std::size_t padded, bool single, Bytes& out) {
  thread_local std::vector<float> floats;
  thread_local Bytes shuffled;
  const std::size_t elem = single ? sizeof(float) : sizeof(double);
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(src);
  if (single) {
    floats.resize(count);
    for (std::size_t i = 0; i < count; ++i) floats[i] = static_cast<float>(src[i]);
    bytes = reinterpret_cast<const unsigned char*>(floats.data());
  }
  // byte b of element i goes to b * padded + i (the file types are little-endian, as x86 and ARM are)
  static_assert(std::endian::native == std::endian::little, "the shuffle below writes little-endian bytes");
  shuffled.resize(padded * elem);
  constexpr std::size_t block = 4096;  // elements: a block of the source stays in L1 for all byte planes
  for (std::size_t i0 = 0; i0 < count; i0 += block) {
    const std::size_t i1 = std::min(count, i0 + block);
    for (std::size_t b = 0; b < elem; ++b) {
      unsigned char* plane = shuffled.data.get() + b * padded;
      for (std::size_t i = i0; i < i1; ++i) plane[i] = bytes[i * elem + b];
    }
  }
  for (std::size_t b = 0; b < elem; ++b)
    std::fill(shuffled.data.get() + b * padded + count, shuffled.data.get() + (b + 1) * padded,
              static_cast<unsigned char>(0));
  // One deflate stream; each byte plane is either deflated or stored, by a
  // sample of it (plane_deflates): the low mantissa bytes of doubles are
  // close to random, and deflating them was most of the time for a few
  // percent of the file.
  const std::size_t plane_bytes = padded;
  z_stream zs{};
  if (deflateInit2(&zs, kDeflateLevel, Z_DEFLATED, 15, 8, kDeflateStrategy) != Z_OK)
    throw std::runtime_error("zlib could not start (out of memory?)");
  // deflateBound covers a stream of stored blocks too (5 bytes per 64 KiB) and
  // the block ends that switching levels adds; the margin is for the latter.
  out.resize(deflateBound(&zs, static_cast<uLong>(shuffled.size)) + 64 * elem + 1024);
  zs.next_out = out.data.get();
  zs.avail_out = static_cast<uInt>(out.size);
  int level = kDeflateLevel, rc = Z_OK;
  // the parts of the stream: each plane's values, then its zero padding (deflated)
  auto feed = [&](unsigned char* begin, std::size_t n, int want, bool last) {
    if (rc != Z_OK || (n == 0 && !last)) return;
    if (want != level) {
      if (deflateParams(&zs, want, kDeflateStrategy) != Z_OK) {
        rc = Z_BUF_ERROR;
        return;
      }
      level = want;
    }
    zs.next_in = begin;
    zs.avail_in = static_cast<uInt>(n);
    rc = deflate(&zs, last ? Z_FINISH : Z_NO_FLUSH);
    if (!last && rc == Z_OK && zs.avail_in != 0) rc = Z_BUF_ERROR;
  };
  for (std::size_t b = 0; b < elem; ++b) {
    unsigned char* plane = shuffled.data.get() + b * plane_bytes;
    const bool last = b + 1 == elem;
    feed(plane, count, plane_deflates(plane, count) ? kDeflateLevel : 0, last && padded == count);
    feed(plane + count, padded - count, kDeflateLevel, last && padded != count);
  }
  out.resize(zs.total_out);
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw std::runtime_error(fmt::format("zlib deflate failed ({})", rc));
}

/// Writes `arrays` (each node_count(grid) values) as the dataset `name`:
/// [m, n_0, ..., n_{d-1}] when `leading`, else the one array [n_0, ...].
void write_value_arrays(const Context& cx, hid_t parent, const std::string& name, const std::vector<hsize_t>& grid,
                        const std::vector<const double*>& arrays, bool leading, bool single, ThreadPool& pool) {
  const hid_t file_type = single ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
  const std::size_t elem = single ? sizeof(float) : sizeof(double);
  std::size_t layer = 1;  // values per layer of axis 0
  for (std::size_t k = 1; k < grid.size(); ++k) layer *= static_cast<std::size_t>(grid[k]);
  const std::size_t n0 = static_cast<std::size_t>(grid[0]);
  const std::size_t per_chunk = std::clamp<std::size_t>(kChunkBytes / std::max<std::size_t>(1, layer * elem), 1, n0);
  if (per_chunk * layer * elem >= (std::size_t{1} << 32))
    cx.fail(fmt::format("dataset '{}': one layer of the grid is over 4 GiB, more than an HDF5 chunk holds", name));

  std::vector<hsize_t> dims, chunk;
  if (leading) {
    dims.push_back(arrays.size());
    chunk.push_back(1);
  }
  dims.insert(dims.end(), grid.begin(), grid.end());
  chunk.push_back(per_chunk);
  chunk.insert(chunk.end(), grid.begin() + 1, grid.end());

  H5Id dcpl(cx.check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
  if (!arrays.empty()) {
    cx.check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), "H5Pset_chunk", name);
    cx.check(H5Pset_shuffle(dcpl), "H5Pset_shuffle", name);
    cx.check(H5Pset_deflate(dcpl, static_cast<unsigned>(kDeflateLevel)), "H5Pset_deflate", name);
    cx.check(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), "H5Pset_fill_time", name);
  }
  H5Id space(cx.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "H5Screate_simple"),
             H5Sclose);
  H5Id ds(cx.check(H5Dcreate2(parent, name.c_str(), file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                   fmt::format("cannot create dataset '{}'", name)),
          H5Dclose);

  std::vector<ChunkTask> tasks;
  for (std::size_t a = 0; a < arrays.size(); ++a)
    for (std::size_t l = 0; l < n0; l += per_chunk) tasks.push_back({a, l, std::min(per_chunk, n0 - l)});
  // Batches of a few chunks per thread: the filtered bytes in flight stay small.
  const std::size_t batch = 2 * pool.size();
  std::vector<Bytes> done(batch);
  for (std::size_t first = 0; first < tasks.size(); first += batch) {
    const std::size_t count = std::min(batch, tasks.size() - first);
    std::mutex mu;
    std::string error;
    pool.run(count, [&](std::size_t i, std::size_t) {
      try {
        const ChunkTask& t = tasks[first + i];
        filtered_chunk(arrays[t.array] + t.layer * layer, t.layers * layer, per_chunk * layer, single, done[i]);
      } catch (const std::exception& e) {
        std::lock_guard lock(mu);
        error = e.what();
      }
    });
    if (!error.empty()) cx.fail(fmt::format("compressing dataset '{}': {}", name, error));
    for (std::size_t i = 0; i < count; ++i) {
      const ChunkTask& t = tasks[first + i];
      std::vector<hsize_t> offset;
      if (leading) offset.push_back(t.array);
      offset.push_back(t.layer);
      offset.resize(dims.size(), 0);
      cx.check(H5Dwrite_chunk(ds, H5P_DEFAULT, 0, offset.data(), done[i].size, done[i].data.get()), "writing dataset",
               name);
    }
  }
}

/// The group "grid": names, bounds, node counts, periodicity and the points of each axis.
void write_grid(const Context& cx, hid_t f, const ValueFile& vf) {
  const std::size_t d = vf.axes.size();
  H5Id grid = make_group(cx, f, "grid");
  std::vector<const char*> names;
  std::vector<double> lower, upper;
  std::vector<std::int64_t> nodes;
  std::vector<std::int8_t> periodic;
  for (const auto& a : vf.axes) {
    names.push_back(a.name.c_str());
    lower.push_back(a.lo);
    upper.push_back(a.hi);
    nodes.push_back(static_cast<std::int64_t>(a.nodes));
    periodic.push_back(a.periodic ? 1 : 0);
  }
  const std::vector<hsize_t> dd{d};
  {
    H5Id type = string_type(cx);
    H5Id ds = make_dataset(cx, grid, "names", type, dd);
    cx.check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, names.data()), "writing dataset", "grid/names");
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
  for (const auto& a : vf.axes) {
    std::vector<double> x(a.nodes);
    for (std::size_t i = 0; i < a.nodes; ++i) x[i] = a.lo + static_cast<double>(i) * (a.periodic ? (a.hi - a.lo) / static_cast<double>(a.nodes) : (a.nodes > 1 ? (a.hi - a.lo) / static_cast<double>(a.nodes - 1) : 0.0));
    write_doubles(cx, points, a.name, {a.nodes}, x.data());
  }
}

/// The group "stages": each stage's attributes, snapshot times and values (one chunk a snapshot or less).
void write_stages(const Context& cx, hid_t f, const ValueFile& vf, const std::vector<hsize_t>& grid_dims,
                  ThreadPool& pool) {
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
    std::vector<double> ts;
    std::vector<const double*> arrays;
    for (const auto& sn : st.snapshots) {
      ts.push_back(sn.time);
      arrays.push_back(sn.values.data());
    }
    write_doubles(cx, g, "times", {ts.size()}, ts.data());
    write_value_arrays(cx, g, "values", grid_dims, arrays, /*leading=*/true, vf.single_precision, pool);
  }
}

void write_file_contents(const Context& cx, hid_t f, const ValueFile& vf) {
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

  write_grid(cx, f, vf);

  std::vector<hsize_t> grid_dims;
  for (const auto& a : vf.axes) grid_dims.push_back(a.nodes);
  const unsigned threads = vf.write_threads ? vf.write_threads : std::max(1u, std::thread::hardware_concurrency());
  ThreadPool pool(threads);
  write_value_arrays(cx, f, "value", grid_dims, {vf.answer.values.data()}, /*leading=*/false, vf.single_precision,
                     pool);
  {
    H5Id ds(cx.check(H5Dopen2(f, "value", H5P_DEFAULT), "cannot open dataset 'value'"), H5Dclose);
    write_attr_num(cx, ds, "time", vf.answer.time);
  }
  const auto times = vf.times();
  write_doubles(cx, f, "times", {times.size()}, times.data());
  write_doubles(cx, f, "output_times", {vf.output_times.size()}, vf.output_times.data());

  write_stages(cx, f, vf, grid_dims, pool);
}

void validate(const std::string& path, const ValueFile& vf) {
  auto bad = [&](const std::string& why) { throw ValueFileError(fmt::format("{}: not written: {}", path, why)); };
  if (vf.axes.empty()) bad("the grid has no axes");
  for (const auto& a : vf.axes) {
    if (a.name.empty() || a.name.find('/') != std::string::npos || a.name == "." )
      bad(fmt::format("axis name '{}' is not usable as an HDF5 name", a.name));
    if (!std::isfinite(a.lo) || !std::isfinite(a.hi) || !(a.lo < a.hi))
      bad(fmt::format("axis {} has bounds [{}, {}]", a.name, a.lo, a.hi));
    if (a.nodes == 0) bad(fmt::format("axis {} has no nodes", a.name));
  }
  const std::size_t n = node_count(vf.axes);
  if (vf.answer.values.size() != n)
    bad(fmt::format("the answer has {} values, the grid {} nodes", vf.answer.values.size(), n));
  for (const auto& st : vf.stages)
    for (const auto& sn : st.snapshots)
      if (sn.values.size() != n)
        bad(fmt::format("stage {} at t = {} has {} values, the grid {} nodes", st.name, sn.time, sn.values.size(), n));
}

// ---- reading ---------------------------------------------------------------

bool has_attr(hid_t obj, const char* name) { return H5Aexists(obj, name) > 0; }

std::string read_attr_string(const Context& cx, hid_t obj, const char* name) {
  if (!has_attr(obj, name)) return {};
  H5Id attr(cx.check(H5Aopen(obj, name, H5P_DEFAULT), fmt::format("cannot open attribute '{}'", name)), H5Aclose);
  H5Id ftype(cx.check(H5Aget_type(attr), "H5Aget_type"), H5Tclose);
  if (H5Tget_class(ftype) != H5T_STRING) cx.fail(fmt::format("attribute '{}' is not a string", name));
  if (H5Tis_variable_str(ftype) > 0) {
    H5Id type = string_type(cx);
    char* p = nullptr;
    cx.check(H5Aread(attr, type, &p), "reading attribute", name);
    std::string s = p ? p : "";
    if (p) H5free_memory(p);
    return s;
  }
  const std::size_t size = H5Tget_size(ftype);
  std::string s(size, '\0');
  cx.check(H5Aread(attr, ftype, s.data()), "reading attribute", name);
  s.resize(std::strlen(s.c_str()));
  return s;
}

double read_attr_double(const Context& cx, hid_t obj, const char* name, double fallback = 0.0) {
  if (!has_attr(obj, name)) return fallback;
  H5Id attr(cx.check(H5Aopen(obj, name, H5P_DEFAULT), fmt::format("cannot open attribute '{}'", name)), H5Aclose);
  double v = fallback;
  cx.check(H5Aread(attr, H5T_NATIVE_DOUBLE, &v), "reading attribute", name);
  return v;
}

std::vector<hsize_t> dataset_dims(const Context& cx, hid_t ds, const std::string& name) {
  H5Id space(cx.check(H5Dget_space(ds), "H5Dget_space"), H5Sclose);
  int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) cx.fail(fmt::format("cannot read the shape of '{}'", name));
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

H5Id open_dataset(const Context& cx, hid_t parent, const std::string& name) {
  if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) <= 0) cx.fail(fmt::format("no dataset '{}'", name));
  return H5Id(cx.check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), fmt::format("cannot open dataset '{}'", name)),
              H5Dclose);
}

template <class T>
std::vector<T> read_vector(const Context& cx, hid_t parent, const std::string& name, hid_t mem_type) {
  H5Id ds = open_dataset(cx, parent, name);
  std::size_t count = 1;
  for (auto n : dataset_dims(cx, ds, name)) count *= n;
  std::vector<T> v(count);
  if (count > 0) cx.check(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "reading dataset", name);
  return v;
}

}  // namespace

namespace {

/// An upper bound on the bytes of the file: every value array raw (deflate
/// never expands a chunk by more than deflateBound's margin, about 0.1%, and
/// the stored planes by 5 bytes per 64 KiB), the attributes' text, and room
/// for HDF5's own structures (superblock, object headers, chunk indices).
std::uint64_t file_size_bound(const ValueFile& vf) {
  const std::uint64_t nodes = node_count(vf.axes);
  const std::uint64_t elem = vf.single_precision ? sizeof(float) : sizeof(double);
  std::uint64_t arrays = 1;
  for (const auto& st : vf.stages) arrays += st.snapshots.size();
  const std::uint64_t raw = arrays * nodes * elem;
  const std::uint64_t chunks = arrays * (1 + nodes * elem / kChunkBytes);
  std::uint64_t text = 0;
  for (const std::string* t : {&vf.hjc_version, &vf.spec_name, &vf.spec_source, &vf.spec_text, &vf.plan_json,
                               &vf.settings_json, &vf.bound_note, &vf.output_rule})
    text += t->size();
  std::uint64_t grid = 0;
  for (const auto& a : vf.axes) grid += a.nodes * sizeof(double) + a.name.size() + 64;
  return raw + raw / 500 + chunks * 4096 + 2 * text + 8 * arrays * sizeof(double) + grid + (std::uint64_t{1} << 20);
}

/// Writes the file at `name` (already created, empty, open as `fd`) with
/// HDF5's default driver. The disk space for the whole file is reserved
/// first (posix_fallocate of file_size_bound), so that a full disk or a file
/// size limit is a clear error before HDF5 writes anything: HDF5 itself never
/// meets a failed write (which once left a file it could neither flush nor
/// close, and crashed the library's shutdown at exit). The reserved space
/// beyond HDF5's end of file is cut off after it closes the file. (A file
/// system that cannot reserve space gets none; a full disk there is an HDF5
/// write error, reported as such.)
void write_direct(const Context& cx, const std::string& name, int fd, const ValueFile& vf) {
  H5Id fapl(cx.check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate"), H5Pclose);
  cx.check(H5Pset_fapl_sec2(fapl), "H5Pset_fapl_sec2", name);
  H5Id f(cx.check(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "cannot create the file"), H5Fclose);
  const std::uint64_t bound = file_size_bound(vf);
  const int rc = ::posix_fallocate(fd, 0, static_cast<off_t>(bound));
  if (rc != 0 && rc != EOPNOTSUPP && rc != EINVAL) {  // a file system without fallocate gets no reservation
    (void)f.close();
    throw std::system_error(rc, std::generic_category(), fmt::format("reserving {} bytes", bound));
  }
  write_file_contents(cx, f, vf);
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) cx.fail("cannot flush the file");
  hsize_t size = 0;
  if (H5Fget_filesize(f, &size) < 0) cx.fail("cannot get the file's size");
  if (f.close() < 0) cx.fail("cannot close the file");
  // HDF5 knows the end of what it wrote, not the reservation: cut the
  // reserved space beyond it (unless HDF5 already cut the file shorter)
  struct stat st {};
  if (::fstat(fd, &st) == 0 && static_cast<hsize_t>(st.st_size) > size && ::ftruncate(fd, static_cast<off_t>(size)) != 0)
    throw std::system_error(errno, std::generic_category(), "cutting the file to its size");
}

}  // namespace

void write_value_file(const std::string& path, const ValueFile& file, const std::function<bool()>& stop_requested) {
  validate(path, file);
  namespace fs = std::filesystem;
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (target.filename().empty()) throw ValueFileError(fmt::format("{}: not a file name", path));
  const fs::path tmp = dir / fmt::format(".{}.tmp-{}", target.filename().string(), ::getpid());

  // Create the temporary file ourselves first: a clear message ("Permission
  // denied", "No such file or directory") when the directory is unusable.
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    int err = errno;
    throw ValueFileError(fmt::format("{}: cannot write in {}: {}", path, dir.string(), std::strerror(err)));
  }

  const Context cx{path};
  try {
    try {
      QuietHdf5 quiet;
      write_direct(cx, tmp.string(), fd, file);
    } catch (const std::system_error& e) {
      throw ValueFileError(fmt::format("{}: cannot write the file in {}: {}", path, dir.string(), e.code().message()));
    }
    if (stop_requested && stop_requested()) throw ValueFileError(fmt::format("{}: interrupted; not written", path));
    const int rc = ::close(fd);
    fd = -1;
    if (rc != 0) {
      const int err = errno;
      throw ValueFileError(fmt::format("{}: cannot write the file in {}: {}", path, dir.string(), std::strerror(err)));
    }
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) throw ValueFileError(fmt::format("{}: cannot rename the finished file into place: {}", path, ec.message()));
  } catch (...) {
    if (fd >= 0) ::close(fd);
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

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
    H5Id type = string_type(cx);
    std::vector<char*> raw(count, nullptr);
    cx.check(H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()), "reading dataset", "grid/names");
    for (char* p : raw) {
      names.emplace_back(p ? p : "");
      if (p) H5free_memory(p);
    }
  }
  const std::size_t d = names.size();
  if (lower.size() != d || upper.size() != d || nodes.size() != d || periodic.size() != d)
    cx.fail("the grid datasets disagree on the number of axes");
  for (std::size_t k = 0; k < d; ++k) {
    if (nodes[k] <= 0) cx.fail(fmt::format("axis {} has {} nodes", names[k], nodes[k]));
    vf.axes.push_back({names[k], lower[k], upper[k], static_cast<std::size_t>(nodes[k]), periodic[k] != 0});
  }
}

/// The group "stages" (values only `with_stages`); `n` nodes a snapshot.
void read_stages(const Context& cx, hid_t f, std::size_t n, bool with_stages, ValueFile& vf) {
  if (H5Lexists(f, "stages", H5P_DEFAULT) <= 0) return;
  H5Id stages(cx.check(H5Gopen2(f, "stages", H5P_DEFAULT), "cannot open group 'stages'"), H5Gclose);
  const auto count = static_cast<std::size_t>(read_attr_double(cx, stages, "count"));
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
    auto ts = read_vector<double>(cx, g, "times", H5T_NATIVE_DOUBLE);
    for (double t : ts) st.snapshots.push_back(ValueSnapshot{t, {}});
    if (with_stages && !ts.empty()) {
      // one snapshot at a time (a chunk each), converted to double whatever the stored precision
      const std::string name = fmt::format("stages/{}/values", i);
      H5Id ds = open_dataset(cx, g, "values");
      const auto dims = dataset_dims(cx, ds, name);
      std::size_t per = 1;
      for (std::size_t k = 1; k < dims.size(); ++k) per *= dims[k];
      if (dims.empty() || dims[0] != ts.size() || per != n)
        cx.fail(fmt::format("{} does not hold {} snapshots of the grid", name, ts.size()));
      H5Id file_space(cx.check(H5Dget_space(ds), "H5Dget_space"), H5Sclose);
      std::vector<hsize_t> start(dims.size(), 0), one(dims.begin(), dims.end());
      one[0] = 1;
      const hsize_t flat = n;
      H5Id mem_space(cx.check(H5Screate_simple(1, &flat, nullptr), "H5Screate_simple"), H5Sclose);
      for (std::size_t k = 0; k < ts.size(); ++k) {
        start[0] = k;
        cx.check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, one.data(), nullptr),
                 "selecting snapshot of", name);
        auto& values = st.snapshots[k].values;
        values.resize(n);
        cx.check(H5Dread(ds, H5T_NATIVE_DOUBLE, mem_space, file_space, H5P_DEFAULT, values.data()), "reading dataset",
                 name);
      }
    }
    vf.stages.push_back(std::move(st));
  }
}

}  // namespace

ValueFile read_value_file(const std::string& path, bool with_stages) {
  const Context cx{path};
  QuietHdf5 quiet;
  {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw ValueFileError(fmt::format("{}: no such file", path));
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) throw ValueFileError(fmt::format("{}: not an HDF5 file", path));
  H5Id f(cx.check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "cannot open the file"), H5Fclose);
  if (read_attr_string(cx, f, "format") != "hjc-value-function")
    throw ValueFileError(fmt::format("{}: not an hjc value-function file (no format = \"hjc-value-function\")", path));

  ValueFile vf;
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

  read_grid(cx, f, vf);
  const std::size_t n = node_count(vf.axes);

  {
    H5Id ds = open_dataset(cx, f, "value");
    auto dims = dataset_dims(cx, ds, "value");
    if (dims.size() != vf.axes.size()) cx.fail("dataset 'value' does not have one dimension per axis");
    for (std::size_t k = 0; k < dims.size(); ++k)
      if (dims[k] != vf.axes[k].nodes) cx.fail(fmt::format("dataset 'value' has {} entries along axis {}, the grid {}", dims[k], vf.axes[k].name, vf.axes[k].nodes));
    vf.answer.time = read_attr_double(cx, ds, "time");
    vf.answer.values.resize(n);
    cx.check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vf.answer.values.data()), "reading dataset",
             "value");
  }
  if (H5Lexists(f, "output_times", H5P_DEFAULT) > 0)
    vf.output_times = read_vector<double>(cx, f, "output_times", H5T_NATIVE_DOUBLE);

  read_stages(cx, f, n, with_stages, vf);
  return vf;
}

}  // namespace hjc::rt
