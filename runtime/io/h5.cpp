#include "runtime/io/h5.hpp"

#include <algorithm>
#include <cstring>

namespace hjc::rt::h5 {

std::recursive_mutex& hdf5_mutex() {
  static std::recursive_mutex m;
  return m;
}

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

void Context::fail(const std::string& what) const {
  std::string detail = hdf5_detail();
  throw ValueFileError(detail.empty() ? fmt::format("{}: {}", path, what)
                                      : fmt::format("{}: {} ({})", path, what, detail));
}

H5Id string_type(const Context& cx) {
  H5Id t(cx.check(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
  cx.check(H5Tset_size(t, H5T_VARIABLE), "H5Tset_size", "string");
  cx.check(H5Tset_cset(t, H5T_CSET_UTF8), "H5Tset_cset", "string");
  return t;
}

// ---- writing ---------------------------------------------------------------

H5Id fixed_string_type(const Context& cx, std::size_t size) {
  H5Id t(cx.check(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
  cx.check(H5Tset_size(t, std::max<std::size_t>(size, 1)), "H5Tset_size", "string");
  cx.check(H5Tset_strpad(t, H5T_STR_NULLTERM), "H5Tset_strpad", "string");
  cx.check(H5Tset_cset(t, H5T_CSET_UTF8), "H5Tset_cset", "string");
  return t;
}

void write_attr(const Context& cx, hid_t obj, const char* name, const std::string& value) {
  // fixed length, in the (checksummed) object header: a variable-length
  // string lives in the global heap, which HDF5 reads without a check
  H5Id type = fixed_string_type(cx, value.size() + 1);
  H5Id space(cx.check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
  H5Id acpl(cx.check(H5Pcreate(H5P_ATTRIBUTE_CREATE), "H5Pcreate"), H5Pclose);
  H5Id attr(cx.check(H5Acreate2(obj, name, type, space, acpl, H5P_DEFAULT), fmt::format("cannot create attribute '{}'", name)), H5Aclose);
  cx.check(H5Awrite(attr, type, value.c_str()), "writing attribute", name);
}

H5Id make_group(const Context& cx, hid_t parent, const std::string& name) {
  // attributes in the (checksummed) object header, as the root's (create_reserved)
  H5Id gcpl(cx.check(H5Pcreate(H5P_GROUP_CREATE), "H5Pcreate"), H5Pclose);
  cx.check(H5Pset_attr_phase_change(gcpl, kCompactAttributes, 0), "H5Pset_attr_phase_change", name);
  return H5Id(cx.check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT),
                       fmt::format("cannot create group '{}'", name)),
              H5Gclose);
}

H5Id make_dataset(const Context& cx, hid_t parent, const std::string& name, hid_t file_type,
                  const std::vector<hsize_t>& dims, hid_t dcpl) {
  H5Id space(cx.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "H5Screate_simple"),
             H5Sclose);
  // the default: one chunk with HDF5's Fletcher-32, so that a small dataset
  // (grid, times) is checked on every read as the value arrays are
  H5Id checked;
  if (dcpl == H5P_DEFAULT && !dims.empty() &&
      std::all_of(dims.begin(), dims.end(), [](hsize_t n) { return n > 0; })) {
    checked = H5Id(cx.check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
    cx.check(H5Pset_chunk(checked, static_cast<int>(dims.size()), dims.data()), "H5Pset_chunk", name);
    cx.check(H5Pset_fletcher32(checked), "H5Pset_fletcher32", name);
    dcpl = checked;
  }
  return H5Id(cx.check(H5Dcreate2(parent, name.c_str(), file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                       fmt::format("cannot create dataset '{}'", name)),
              H5Dclose);
}

void write_doubles(const Context& cx, hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                   const double* data) {
  H5Id ds = make_dataset(cx, parent, name, H5T_IEEE_F64LE, dims);
  cx.check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "writing dataset", name);
}

// ---- reading ---------------------------------------------------------------

bool has_attr(hid_t obj, const char* name) { return H5Aexists(obj, name) > 0; }

namespace {
/// Whether obj has the attribute; a header HDF5 cannot read (its checksum
/// fails) is the file's damage, not a missing attribute.
bool attr_exists(const Context& cx, hid_t obj, const char* name) {
  const htri_t e = H5Aexists(obj, name);
  if (e < 0) cx.fail(fmt::format("cannot read attribute '{}': the file is damaged", name));
  return e > 0;
}
}  // namespace

std::string read_attr_string(const Context& cx, hid_t obj, const char* name) {
  if (!attr_exists(cx, obj, name)) return {};
  H5Id attr(cx.check(H5Aopen(obj, name, H5P_DEFAULT), fmt::format("cannot open attribute '{}'", name)), H5Aclose);
  H5Id ftype(cx.check(H5Aget_type(attr), "H5Aget_type"), H5Tclose);
  if (H5Tget_class(ftype) != H5T_STRING) cx.fail(fmt::format("attribute '{}' is not a string", name));
  {  // one string, before anything is read (a damaged count or size is refused, not followed)
    H5Id space(cx.check(H5Aget_space(attr), "H5Aget_space"), H5Sclose);
    if (H5Sget_simple_extent_npoints(space) != 1) cx.fail(fmt::format("attribute '{}' is not one string", name));
  }
  if (H5Tis_variable_str(ftype) > 0) {  // as older files wrote them
    H5Id type = string_type(cx);
    char* p = nullptr;
    cx.check(H5Aread(attr, type, &p), "reading attribute", name);
    std::string s = p ? p : "";
    if (p) H5free_memory(p);
    return s;
  }
  const std::size_t size = H5Tget_size(ftype);
  if (size == 0 || size > (std::size_t{256} << 20))
    cx.fail(fmt::format("attribute '{}' claims a string of {} bytes", name, size));
  std::string s(size, '\0');
  cx.check(H5Aread(attr, ftype, s.data()), "reading attribute", name);
  s.resize(std::strlen(s.c_str()));
  return s;
}

double read_attr_double(const Context& cx, hid_t obj, const char* name, double fallback) {
  if (!attr_exists(cx, obj, name)) return fallback;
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

}  // namespace hjc::rt::h5
