#pragma once
// HDF5 (C API) helpers of the value files: RAII handles, error context,
// attributes and datasets. Internal to runtime/io (not installed): the
// value-file API (value_file.hpp) shows no HDF5 type.

#include "runtime/io/file_error.hpp"

#include <hdf5.h>

#include <fmt/core.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace hjc::rt::h5 {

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
  /// Forgets the id without closing it (a parallel file that other ranks
  /// may not close with us: H5Fclose is collective).
  void release() noexcept { id_ = H5I_INVALID_HID; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

/// The lock every use of HDF5 in hjc holds: Debian's HDF5 (the parallel
/// flavour always) is built without thread safety, and two threads (two
/// compiles from Python, say) calling it at once fail or crash.
std::recursive_mutex& hdf5_mutex();

/// For the scope: HDF5 to this thread alone (hdf5_mutex), and its automatic
/// error printing off (hjc reports its own). Every entry point of the value
/// files' code holds one while it calls HDF5 (handles are closed within it).
class QuietHdf5 {
 public:
  QuietHdf5() : lock_(hdf5_mutex()) {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  std::lock_guard<std::recursive_mutex> lock_;
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// The innermost HDF5 error message of the current stack ("" when none).
std::string hdf5_detail();

/// The file named to the user, and the checks of HDF5 results that throw
/// ValueFileError ("<path>: <what> (<HDF5's innermost message>)").
struct Context {
  std::string path;  // the file named to the user
  [[noreturn]] void fail(const std::string& what) const;
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }
  void check(herr_t rc, const char* what, const std::string& name) const {
    if (rc < 0) fail(fmt::format("{} '{}' failed", what, name));
  }
};

/// Attributes an object keeps in its object header (H5Pset_attr_phase_change)
/// before they move to dense storage, whose heap blocks HDF5 does not checksum.
inline constexpr unsigned kCompactAttributes = 64;

/// The variable-length UTF-8 string type.
H5Id string_type(const Context& cx);
/// Fixed-length UTF-8 strings of `size` bytes, NUL-terminated (what the
/// writer uses: they live in the object header, never the global heap).
H5Id fixed_string_type(const Context& cx, std::size_t size);

// ---- writing ---------------------------------------------------------------

/// A scalar string attribute.
void write_attr(const Context& cx, hid_t obj, const char* name, const std::string& value);

/// A scalar number attribute: float64 for a floating-point T, else int64.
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

H5Id make_group(const Context& cx, hid_t parent, const std::string& name);

/// A dataset of the given shape; `file_type` describes the elements, `dcpl`
/// its creation properties (chunks and filters; default: one chunk with
/// HDF5's Fletcher-32 checksum, contiguous when empty).
H5Id make_dataset(const Context& cx, hid_t parent, const std::string& name, hid_t file_type,
                  const std::vector<hsize_t>& dims, hid_t dcpl = H5P_DEFAULT);

/// A float64 dataset of the given shape, from `data`.
void write_doubles(const Context& cx, hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                   const double* data);

// ---- reading ---------------------------------------------------------------

bool has_attr(hid_t obj, const char* name);

/// A string attribute (variable or fixed length); "" when absent.
std::string read_attr_string(const Context& cx, hid_t obj, const char* name);

/// A number attribute as double; `fallback` when absent.
double read_attr_double(const Context& cx, hid_t obj, const char* name, double fallback = 0.0);

std::vector<hsize_t> dataset_dims(const Context& cx, hid_t ds, const std::string& name);

/// The dataset `name` of `parent`; fails with "no dataset" when there is none.
H5Id open_dataset(const Context& cx, hid_t parent, const std::string& name);

/// The whole dataset `name` of `parent`, flat, read as `mem_type`.
template <class T>
std::vector<T> read_vector(const Context& cx, hid_t parent, const std::string& name, hid_t mem_type) {
  H5Id ds = open_dataset(cx, parent, name);
  std::size_t count = 1;
  for (auto n : dataset_dims(cx, ds, name)) count *= n;
  std::vector<T> v(count);
  if (count > 0) cx.check(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "reading dataset", name);
  return v;
}

}  // namespace hjc::rt::h5
