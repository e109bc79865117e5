// ControlTableFile (control_table_file.hpp): the layout written when the
// file is made, each time's u and d as a hyperslab of its stage's arrays,
// the file renamed into place at commit().
#include "runtime/io/control_table_file.hpp"

#include "runtime/interpolate.hpp"
#include "runtime/io/h5.hpp"
#include "runtime/io/output_target.hpp"
#include "runtime/io/pending_files.hpp"
#include "runtime/io/reserved_file.hpp"
#include "runtime/io/value_file_layout.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace hjc::rt {

using namespace h5;

namespace {

constexpr std::size_t kChunkBytes = std::size_t{1} << 20;
constexpr int kDeflate = 1;

/// A string[n] dataset of fixed-length strings (as a value file's
/// grid/names: nothing in the global heap, which HDF5 reads unchecked; the
/// dataset itself one chunk with Fletcher-32, make_dataset's default).
void write_strings(const Context& cx, hid_t parent, const std::string& name, const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size() + 1);
  H5Id type = fixed_string_type(cx, width);
  std::vector<char> packed(width * values.size(), '\0');
  for (std::size_t k = 0; k < values.size(); ++k) std::memcpy(packed.data() + k * width, values[k].data(), values[k].size());
  H5Id ds = make_dataset(cx, parent, name, type, {values.size()});
  if (!values.empty())
    cx.check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()), "writing dataset", name);
}

/// [m, n_0, ..., n_{d-1}, c] float64, chunked one time at a time (axis 0 cut
/// to keep a chunk near kChunkBytes) and filtered; contiguous when empty.
H5Id make_table_dataset(const Context& cx, hid_t parent, const std::string& name, const std::vector<Axis>& axes,
                        std::size_t m, std::size_t c) {
  std::vector<hsize_t> dims{m};
  for (const auto& a : axes) dims.push_back(a.nodes);
  dims.push_back(c);
  const bool empty = std::find(dims.begin(), dims.end(), hsize_t{0}) != dims.end();
  H5Id dcpl(cx.check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
  if (!empty) {
    std::size_t layer = c * sizeof(double);
    for (std::size_t k = 1; k < axes.size(); ++k) layer *= axes[k].nodes;
    if (layer >= (std::size_t{1} << 32))
      cx.fail(fmt::format("dataset '{}': one layer of the grid is over 4 GiB, more than an HDF5 chunk holds", name));
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;
    chunk[1] = std::clamp<std::size_t>(kChunkBytes / layer, 1, axes[0].nodes);
    cx.check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), "H5Pset_chunk", name);
    cx.check(H5Pset_shuffle(dcpl), "H5Pset_shuffle", name);
    cx.check(H5Pset_deflate(dcpl, kDeflate), "H5Pset_deflate", name);
    // every chunk checksummed, as a value file's: HDF5 verifies it on each read
    cx.check(H5Pset_fletcher32(dcpl), "H5Pset_fletcher32", name);
    cx.check(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), "H5Pset_fill_time", name);
  }
  return make_dataset(cx, parent, name, H5T_IEEE_F64LE, dims, dcpl);
}

/// Row k of `ds` ([m, ...] as made above) from `data`.
void write_row(const Context& cx, hid_t ds, const std::string& name, std::size_t k, const double* data) {
  const std::vector<hsize_t> dims = dataset_dims(cx, ds, name);
  if (std::find(dims.begin() + 1, dims.end(), hsize_t{0}) != dims.end()) return;  // no components
  H5Id file_space(cx.check(H5Dget_space(ds), "H5Dget_space"), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = k;
  count[0] = 1;
  cx.check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
           "H5Sselect_hyperslab", name);
  H5Id mem_space(cx.check(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), "H5Screate_simple"),
                 H5Sclose);
  cx.check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, mem_space, file_space, H5P_DEFAULT, data), "writing dataset", name);
}

}  // namespace

namespace {

/// The bytes of one time's u and d, uncompressed.
std::uint64_t row_bytes(const ControlTableLayout& layout) {
  return node_count(layout.axes) * (layout.control_names.size() + layout.disturbance_names.size()) * sizeof(double);
}

/// Of control_table_bytes, what is not the arrays' chunks: HDF5's
/// structures, the attributes and the small datasets.
std::uint64_t control_table_metadata_bytes(const ControlTableLayout& layout) {
  std::uint64_t times = 0, text = 0;
  for (const auto& st : layout.stages) times += st.times.size();
  for (const auto& [k, v] : layout.attributes) text += k.size() + v.size();
  for (const auto* names : {&layout.control_names, &layout.disturbance_names})
    for (const auto& n : *names) text += n.size() + 1;
  std::uint64_t grid = 0;
  for (const auto& a : layout.axes) grid += a.nodes * sizeof(double) + a.name.size() + 64;
  const std::uint64_t chunks = 2 * times * (1 + row_bytes(layout) / kChunkBytes);
  return chunks * 4096 + 2 * text + times * 16 + grid + (std::uint64_t{1} << 20);
}

}  // namespace

std::uint64_t control_table_bytes(const ControlTableLayout& layout) {
  std::uint64_t times = 0;
  for (const auto& st : layout.stages) times += st.times.size();
  const std::uint64_t raw = times * row_bytes(layout);
  return raw + raw / 500 + control_table_metadata_bytes(layout);
}

struct ControlTableFile::Impl {
  Context cx;
  std::filesystem::path target, dir, tmp;
  int fd = -1;
  H5Id f;
  std::vector<std::pair<H5Id, H5Id>> arrays;  // each stage's u and d
  std::vector<std::vector<bool>> written;
  bool committed = false;
  // under a file size limit (ulimit -f): each time's arrays counted before
  // HDF5 writes them (budget), with room kept for HDF5's structures
  std::uint64_t limit = 0, row = 0, metadata = 0;

  /// Throws ValueFileError when the next time's arrays might not fit under
  /// the file size limit: HDF5 then never meets a failed write (EFBIG).
  void budget() {
    if (limit == 0) return;
    // the chunks written so far on disk (HDF5 may cache them), and the next
    // time's at most uncompressed
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) cx.fail("cannot flush the file");
    hsize_t size = 0;
    if (H5Fget_filesize(f, &size) < 0) cx.fail("cannot get the file's size");
    if (size + row + row / 500 + metadata > limit)
      throw ValueFileError(fmt::format("{}: cannot write the file in {}: File too large: it needs more than the "
                                       "file size limit (ulimit -f) of {} bytes",
                                       cx.path, dir.string(), limit));
  }

  void discard() noexcept {
    {
      QuietHdf5 quiet;
      arrays.clear();
      f.reset();
    }
    if (fd >= 0) ::close(fd);
    fd = -1;
    if (!committed && !tmp.empty()) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      unregister_pending_file(tmp.string());
    }
  }
};

ControlTableFile::ControlTableFile(const std::string& path, const ControlTableLayout& layout)
    : impl_(std::make_unique<Impl>()) {
  namespace fs = std::filesystem;
  Impl& m = *impl_;
  m.cx = Context{path};
  try {
    m.target = output_target(path, /*force=*/true);  // never a device or a folder; through a link to its file
  } catch (const OutputTargetError& e) {
    throw ValueFileError(fmt::format("{}; not written", e.what()));
  }
  if (m.target.filename().empty()) throw ValueFileError(fmt::format("{}: not a file name", path));
  for (const auto& a : layout.axes)
    if (a.name.empty() || a.name.find('/') != std::string::npos || a.name == "." || a.nodes == 0)
      throw ValueFileError(fmt::format("{}: not written: axis '{}' is not usable as an HDF5 name", path, a.name));
  m.dir = m.target.parent_path().empty() ? fs::path(".") : m.target.parent_path();
  m.tmp = temporary_name(m.target);
  m.fd = ::open(m.tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (m.fd < 0) {
    const int err = errno;
    m.tmp.clear();
    throw ValueFileError(fmt::format("{}: cannot write in {}: {}", path, m.dir.string(), std::strerror(err)));
  }
  register_pending_file(m.tmp.string());  // a signal's handler removes it (pending_files.hpp)
  try {
    QuietHdf5 quiet;
    try {
      // under a file size limit, no more than the limit is reserved (budget
      // keeps the writes below it): a table that fits once compressed is
      // written, as a value file is
      std::uint64_t bound = control_table_bytes(layout);
      if ((m.limit = file_size_limit()) != 0) {
        bound = std::min(bound, m.limit);
        m.row = row_bytes(layout);
        m.metadata = control_table_metadata_bytes(layout);
      }
      m.f = create_reserved(m.cx, m.tmp.string(), m.fd, bound);
    } catch (const std::system_error& e) {
      throw ValueFileError(fmt::format("{}: cannot write the file in {}: {}", path, m.dir.string(), e.code().message()));
    }
    const Context& cx = m.cx;
    write_attr(cx, m.f, "format", "hjc-controller-table");
    write_attr_num(cx, m.f, "format_version", 1);
    for (const auto& [key, value] : layout.attributes) write_attr(cx, m.f, key.c_str(), value);
    write_grid(cx, m.f, layout.axes);
    write_strings(cx, m.f, "control_names", layout.control_names);
    write_strings(cx, m.f, "disturbance_names", layout.disturbance_names);
    H5Id stages = make_group(cx, m.f, "stages");
    write_attr_num(cx, stages, "count", layout.stages.size());
    for (std::size_t j = 0; j < layout.stages.size(); ++j) {
      const auto& st = layout.stages[j];
      H5Id g = make_group(cx, stages, std::to_string(j));
      write_attr_num(cx, g, "stage", st.plan_stage);
      write_attr(cx, g, "name", st.name);
      write_attr_num(cx, g, "acts_from", st.acts_from);
      write_attr_num(cx, g, "acts_until", st.acts_until);
      write_attr(cx, g, "clock", st.clock);
      write_doubles(cx, g, "times", {st.times.size()}, st.times.data());
      m.arrays.emplace_back(make_table_dataset(cx, g, "u", layout.axes, st.times.size(), layout.control_names.size()),
                            make_table_dataset(cx, g, "d", layout.axes, st.times.size(), layout.disturbance_names.size()));
      m.written.emplace_back(st.times.size(), false);
    }
  } catch (...) {
    m.discard();
    throw;
  }
}

ControlTableFile::~ControlTableFile() { impl_->discard(); }

void ControlTableFile::write(std::size_t stage, std::size_t k, const double* u, const double* d) {
  Impl& m = *impl_;
  if (stage >= m.arrays.size() || k >= m.written[stage].size())
    throw std::logic_error(fmt::format("{}: no time {} of stage {} in the table's layout", m.cx.path, k, stage));
  QuietHdf5 quiet;
  m.budget();
  write_row(m.cx, m.arrays[stage].first, fmt::format("stages/{}/u", stage), k, u);
  write_row(m.cx, m.arrays[stage].second, fmt::format("stages/{}/d", stage), k, d);
  m.written[stage][k] = true;
}

void ControlTableFile::commit() {
  Impl& m = *impl_;
  if (m.committed || m.fd < 0) throw std::logic_error(fmt::format("{}: committed twice", m.cx.path));
  for (std::size_t j = 0; j < m.written.size(); ++j)
    for (std::size_t k = 0; k < m.written[j].size(); ++k)
      if (!m.written[j][k]) throw std::logic_error(fmt::format("{}: time {} of stage {} was not written", m.cx.path, k, j));
  {
    QuietHdf5 quiet;
    m.arrays.clear();
    close_reserved(m.cx, m.f, m.fd, m.dir.string());
  }
  const int rc = ::close(m.fd);
  m.fd = -1;
  if (rc != 0) {
    const int err = errno;
    throw ValueFileError(
        fmt::format("{}: cannot write the file in {}: {}", m.cx.path, m.dir.string(), std::strerror(err)));
  }
  std::error_code ec;
  std::filesystem::rename(m.tmp, m.target, ec);
  if (ec)
    throw ValueFileError(fmt::format("{}: cannot rename the finished file into place: {}", m.cx.path, ec.message()));
  m.committed = true;
  unregister_pending_file(m.tmp.string());
}

}  // namespace hjc::rt
