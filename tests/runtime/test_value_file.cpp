// runtime/io (value_file.hpp): value files round-trip, are readable from h5py, and are
// written all or nothing.
#include "runtime/io/pending_files.hpp"
#include "runtime/io/value_file.hpp"
#include "runtime/io/fletcher32.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <sys/stat.h>

namespace fs = std::filesystem;
using namespace hjc::rt;

namespace {

fs::path scratch(const std::string& name) {
  fs::path dir = fs::path(HJC_BINARY_DIR) / "tests" / "scratch" / "value_file" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<double> field(double offset) {
  std::vector<double> v;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) v.push_back(offset + 10 * i + j);
  return v;
}

ValueFile example() {
  ValueFile vf;
  vf.axes = {{"x", -1.0, 1.0, 5, false}, {"psi", 0.0, 2.0, 4, true}};
  vf.answer = {0.0, field(0)};
  ValueStage late{"until_late", "GRA(r=R2, q=Sq) on [2, 3]", 2.0, 3.0, true, true,
                  {{2.0, field(500)}, {3.0, field(1000)}}, "{a, b}", {}, false, {}};
  ValueStage early{"until_early", "GRA(r=max(R1,R2), q=Sq, l=V1(., 2)) on [0, 2]", 0.0, 2.0, false, true,
                   {{0.0, field(0)}}, "", {}, false, {}};
  vf.stages = {early, late};
  vf.output_times = {3.0};
  vf.spec_name = "gra";
  vf.spec_source = "specs/line.stl";
  vf.spec_text = "spec gra = F[0,4] target | F[4,4] terminal\n";
  vf.plan_json = R"({"stages": 2})";
  vf.settings_json = R"({"scheme": "weno5", "rk": 3, "cfl": 0.75})";
  vf.hjc_version = "9.9.9";
  vf.any_bound = true;
  vf.bound_note = "stage until_late is an under-approximation";
  return vf;
}

}  // namespace

TEST(ValueFile, RoundTrips) {
  auto path = (scratch("roundtrip") / "out.h5").string();
  write_value_file(path, example());
  ValueFile back = read_value_file(path);
  ASSERT_EQ(back.axes.size(), 2u);
  EXPECT_EQ(back.axes[1].name, "psi");
  EXPECT_TRUE(back.axes[1].periodic);
  EXPECT_EQ(back.axes[0].nodes, 5u);
  EXPECT_EQ(back.answer.values, field(0));
  ASSERT_EQ(back.stages.size(), 2u);
  EXPECT_EQ(back.stages[1].name, "until_late");
  EXPECT_TRUE(back.stages[1].bound);
  EXPECT_EQ(back.stages[1].memory, "{a, b}");  // a memory state's label (docs/memory.md)
  EXPECT_EQ(back.stages[0].memory, "");        // not a memory stage: no attribute
  ASSERT_EQ(back.stages[1].snapshots.size(), 2u);
  EXPECT_EQ(back.stages[1].snapshots[1].values, field(1000));
  EXPECT_EQ(back.spec_text, example().spec_text);
  EXPECT_EQ(back.plan_json, example().plan_json);
  EXPECT_EQ(back.bound_note, example().bound_note);
  EXPECT_TRUE(back.any_bound);
  EXPECT_EQ(back.output_times, std::vector<double>{3.0});
  ASSERT_NE(back.values_at(3.0), nullptr);
  EXPECT_EQ(*back.values_at(3.0), field(1000));
  EXPECT_EQ(back.values_at(1.5), nullptr);

  ValueFile header = read_value_file(path, /*with_stages=*/false);
  EXPECT_EQ(header.answer.values, field(0));
  EXPECT_TRUE(header.stages[1].snapshots[0].values.empty());
  // Nothing but the file itself is left in the directory.
  EXPECT_EQ(std::distance(fs::directory_iterator(fs::path(path).parent_path()), fs::directory_iterator{}), 1);
}

// Two threads (a Python program compiling twice, say) writing the same
// path at once each get their own temporary file: both writes succeed and
// the file is one of them, whole. The names differ within one process.
TEST(ValueFile, ConcurrentWritersOfOnePathEachGetTheirOwnTemporaryFile) {
  const fs::path dir = scratch("concurrent");
  const auto path = (dir / "out.h5").string();
  EXPECT_NE(temporary_name(path), temporary_name(path));
  EXPECT_EQ(temporary_name(path).parent_path(), dir);
  ValueFile a = example(), b = example();
  b.answer.values = field(7);
  for (int round = 0; round < 5; ++round) {
    std::string error_a, error_b;
    std::thread ta([&] {
      try {
        write_value_file(path, a);
      } catch (const std::exception& e) {
        error_a = e.what();
      }
    });
    std::thread tb([&] {
      try {
        write_value_file(path, b);
      } catch (const std::exception& e) {
        error_b = e.what();
      }
    });
    ta.join();
    tb.join();
    EXPECT_EQ(error_a, "");
    EXPECT_EQ(error_b, "");
    const auto back = read_value_file(path);
    EXPECT_TRUE(back.answer.values == a.answer.values || back.answer.values == b.answer.values);
    for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename(), "out.h5") << e.path();
  }
}

TEST(ValueFile, SinglePrecisionIsRecordedAndReadBackAsDouble) {
  auto path = (scratch("single") / "out.h5").string();
  auto vf = example();
  vf.single_precision = true;
  vf.output_every = 0.5;
  vf.output_rule = "every 0.5";
  vf.stages[1].snapshots[1].values[3] = 0.1;
  vf.stages[1].snapshots[1].values[4] = -1e-30;
  write_value_file(path, vf);
  ValueFile back = read_value_file(path);
  EXPECT_TRUE(back.single_precision);
  EXPECT_EQ(back.output_every, 0.5);
  EXPECT_EQ(back.output_rule, "every 0.5");
  EXPECT_EQ(back.answer.values, field(0));  // small integers are exact in float32
  const auto& v = back.stages[1].snapshots[1].values;
  EXPECT_EQ(v[3], static_cast<double>(0.1f));
  EXPECT_NE(v[3], 0.1);
  EXPECT_EQ(v[4], static_cast<double>(-1e-30f));
  EXPECT_EQ(v[5], 1000.0 + 10 + 1);
  write_value_file(path, example());
  EXPECT_FALSE(read_value_file(path).single_precision);
}

// The precision V was computed in is a root attribute of its own, apart
// from the precision the arrays are stored in; a file written before the
// attribute existed was computed in double and reads so.
TEST(ValueFile, ComputePrecisionIsRecorded) {
  auto path = (scratch("compute_precision") / "out.h5").string();
  auto vf = example();
  vf.precision = Precision::float32;
  write_value_file(path, vf);
  ValueFile back = read_value_file(path);
  EXPECT_EQ(back.precision, Precision::float32);
  EXPECT_FALSE(back.single_precision);  // stored as written: float64 arrays
  EXPECT_EQ(back.answer.values, field(0));
  write_value_file(path, example());
  EXPECT_EQ(read_value_file(path).precision, Precision::float64);

  vf.single_precision = true;
  write_value_file(path, vf);
  {  // an older file: the same without the attribute
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GT(H5Aexists(f, "precision"), 0);
    EXPECT_GE(H5Adelete(f, "precision"), 0);
    H5Fclose(f);
  }
  back = read_value_file(path);
  EXPECT_EQ(back.precision, Precision::float64);
  EXPECT_TRUE(back.single_precision);
  EXPECT_EQ(back.stages[1].snapshots[1].values, field(1000));
}

// An error estimate: an error array beside every value array, float32 in
// the file, read back as written (values exactly representable in float32);
// a file without one has neither the arrays nor the attributes.
TEST(ValueFile, ErrorArraysRoundTripBesideTheValues) {
  auto path = (scratch("errors") / "out.h5").string();
  auto vf = example();
  vf.error = ErrorEstimateInfo{"Richardson against a coarser grid", 1.0};
  auto errors_of = [](double scale) {
    std::vector<double> e;
    for (int i = 0; i < 20; ++i) e.push_back(scale * (1 + i % 3) * 0.125);
    return e;
  };
  vf.answer.errors = errors_of(1);
  for (auto& st : vf.stages)
    for (auto& sn : st.snapshots) sn.errors = errors_of(sn.time + 2);
  write_value_file(path, vf);
  ValueFile back = read_value_file(path);
  ASSERT_TRUE(back.error.has_value());
  EXPECT_EQ(back.error->method, "Richardson against a coarser grid");
  EXPECT_EQ(back.error->order, 1.0);
  EXPECT_EQ(back.answer.errors, errors_of(1));
  EXPECT_EQ(back.stages[1].snapshots[1].errors, errors_of(5));
  EXPECT_EQ(back.stages[1].snapshots[1].values, field(1000));
  ASSERT_NE(back.errors_at(3.0), nullptr);
  EXPECT_EQ(*back.errors_at(3.0), errors_of(5));
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, "stages/1/errors", H5P_DEFAULT);
    ASSERT_GE(ds, 0);
    const hid_t type = H5Dget_type(ds);
    EXPECT_EQ(H5Tget_size(type), 4u);
    H5Tclose(type);
    H5Dclose(ds);
    H5Fclose(f);
  }
  const ValueFile answer_only = read_value_file(path, /*with_stages=*/false);
  EXPECT_EQ(answer_only.answer.errors, errors_of(1));
  EXPECT_TRUE(answer_only.stages[1].snapshots[1].errors.empty());

  write_value_file(path, example());
  back = read_value_file(path);
  EXPECT_FALSE(back.error.has_value());
  EXPECT_TRUE(back.answer.errors.empty());
  EXPECT_EQ(back.errors_at(0.0), nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_EQ(H5Lexists(f, "error", H5P_DEFAULT), 0);
  EXPECT_EQ(H5Lexists(f, "stages/0/errors", H5P_DEFAULT), 0);
  EXPECT_EQ(H5Aexists(f, "error_estimate"), 0);
  H5Fclose(f);

  // errors missing or of the wrong size: nothing is written
  vf.stages[0].snapshots[0].errors.pop_back();
  EXPECT_THROW(write_value_file(path, vf), ValueFileError);
  vf.stages[0].snapshots[0].errors = errors_of(1);
  vf.answer.errors[3] = -1;
  EXPECT_THROW(write_value_file(path, vf), ValueFileError);
}

// A snapshot over the chunk limit (8 MiB) is cut along axis 0, the last
// chunk short (padded in the file): the values still round-trip exactly,
// whatever the number of threads that compress.
TEST(ValueFile, LargeSnapshotsAreCutIntoChunks) {
  auto path = (scratch("large") / "out.h5").string();
  ValueFile vf = example();
  vf.axes = {{"a", 0.0, 1.0, 1100, false}, {"b", 0.0, 1.0, 1000, false}};
  auto big = [](double offset) {
    std::vector<double> v(1100 * 1000);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = offset + std::sin(0.001 * static_cast<double>(i));
    return v;
  };
  vf.answer.values = big(0);
  vf.stages[0].snapshots = {{0.0, big(1)}};
  vf.stages[1].snapshots = {{2.0, big(2)}, {3.0, big(3)}};
  for (unsigned threads : {1u, 3u}) {
    vf.write_threads = threads;
    write_value_file(path, vf);
    ValueFile back = read_value_file(path);
    EXPECT_EQ(back.answer.values, vf.answer.values);
    ASSERT_EQ(back.stages[1].snapshots.size(), 2u);
    EXPECT_EQ(back.stages[1].snapshots[1].values, vf.stages[1].snapshots[1].values);
    EXPECT_EQ(back.stages[0].snapshots[0].values, vf.stages[0].snapshots[0].values);
    // The low mantissa planes of these doubles are stored, the exponent planes
    // deflated: the file is smaller than the raw values, yet HDF5 reads it.
    EXPECT_LT(static_cast<double>(fs::file_size(path)), 0.9 * 4 * 1100 * 1000 * 8);
  }
}

TEST(ValueFile, ReadableFromPythonH5py) {
  auto path = (scratch("python") / "out.h5").string();
  write_value_file(path, example());
  // The Debian interpreter, which python3-h5py serves (a pyenv shim may shadow it on PATH).
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string cmd = python + " " + std::string(HJC_SOURCE_DIR) + "/tests/runtime/check_value_file.py " + path;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST(ValueFile, InconsistentDataLeavesNothing) {
  auto dir = scratch("bad");
  auto vf = example();
  vf.stages[0].snapshots[0].values.pop_back();
  auto path = (dir / "out.h5").string();
  try {
    write_value_file(path, vf);
    FAIL() << "no error";
  } catch (const ValueFileError& e) {
    EXPECT_NE(std::string(e.what()).find("stage until_early"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(ValueFile, InterruptedWriteLeavesNothingAndKeepsTheOldFile) {
  auto dir = scratch("interrupted");
  auto path = (dir / "out.h5").string();
  { std::ofstream(path) << "old"; }
  EXPECT_THROW(write_value_file(path, example(), [] { return true; }), ValueFileError);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  std::ifstream in(path);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "old");
}

namespace {

/// Every stored chunk of dataset `name` in `path`: its filtered bytes, in the order of the chunk index.
std::vector<std::vector<unsigned char>> stored_chunks(const std::string& path, const char* name) {
  std::vector<std::vector<unsigned char>> out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  hsize_t count = 0;
  EXPECT_GE(H5Dget_num_chunks(ds, space, &count), 0);
  for (hsize_t i = 0; i < count; ++i) {
    hsize_t offset[4] = {}, size = 0;
    unsigned mask = 0;
    haddr_t addr = 0;
    EXPECT_GE(H5Dget_chunk_info(ds, space, i, offset, &mask, &addr, &size), 0);
    std::vector<unsigned char> bytes(size);
    uint32_t filters = 0;
    EXPECT_GE(H5Dread_chunk(ds, H5P_DEFAULT, offset, &filters, bytes.data()), 0);
    out.push_back(std::move(bytes));
  }
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
  return out;
}

}  // namespace

// A snapshot and its error array written in one call (their chunks
// compressed together, as a compile with an error estimate writes them)
// store the chunks that two calls store, byte for byte; the grid has two
// chunks of values per snapshot, one of errors.
TEST(ValueFile, ASnapshotWrittenWithItsErrorsStoresTheChunksOfTwoWrites) {
  const auto dir = scratch("with_errors");
  ValueFile vf;
  vf.axes = {{"x", -1.0, 1.0, 150, false}, {"y", 0.0, 2.0, 300, false}};
  const std::size_t n = 150 * 300;
  auto wave = [&](double phase, double scale) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = scale * (1.5 + std::sin(0.01 * static_cast<double>(i) + phase));
    return v;
  };
  vf.answer = {0.0, wave(0, 1)};
  vf.answer.errors = wave(0.5, 0.25);
  ValueStage st{"reach", "GRA(r=R) on [0, 1]", 0.0, 1.0, true, true, {}, "", {}, false, {}};
  st.snapshots = {{0.0, wave(0, 1)}, {1.0, wave(1, 1)}};
  st.snapshots[0].errors = wave(0.5, 0.25);
  st.snapshots[1].errors = wave(1.5, 0.125);
  vf.stages = {st};
  vf.error = ErrorEstimateInfo{"test", 1.0};
  vf.hjc_version = "9.9.9";
  const std::string together = (dir / "together.h5").string(), apart = (dir / "apart.h5").string();
  {
    ValueFileStream out(together, vf);
    out.write_answer(vf.answer.values.data(), vf.answer.errors.data());
    for (const auto& sn : st.snapshots) out.write_snapshot(0, sn.time, sn.values.data(), sn.errors.data());
    out.commit();
  }
  {
    ValueFileStream out(apart, vf);
    out.write_answer(vf.answer.values.data());
    out.write_answer_errors(vf.answer.errors.data());
    for (const auto& sn : st.snapshots) {
      out.write_snapshot(0, sn.time, sn.values.data());
      out.write_snapshot_errors(0, sn.time, sn.errors.data());
    }
    out.commit();
  }
  // 256 KiB chunks: 109 rows of x of float64 values (two chunks a snapshot), 218 of float32 errors (one)
  const std::pair<const char*, std::size_t> datasets[] = {
      {"value", 2}, {"error", 1}, {"stages/0/values", 4}, {"stages/0/errors", 2}};
  for (const auto& [name, chunks] : datasets) {
    const auto a = stored_chunks(together, name), b = stored_chunks(apart, name);
    EXPECT_EQ(a.size(), chunks) << name;
    EXPECT_EQ(a, b) << name;
  }
  const ValueFile back = read_value_file(together);
  EXPECT_EQ(back.stages[0].snapshots[1].values, wave(1, 1));
  // the errors are float32 in the file
  const auto errors = wave(1.5, 0.125);
  for (std::size_t i = 0; i < n; ++i)
    ASSERT_EQ(back.stages[0].snapshots[1].errors[i], static_cast<double>(static_cast<float>(errors[i])));
  // a file without error arrays has no such call
  ValueFile plain = vf;
  plain.error.reset();
  ValueFileStream out((dir / "plain.h5").string(), plain);
  EXPECT_THROW(out.write_snapshot(0, 0.0, st.snapshots[0].values.data(), st.snapshots[0].errors.data()),
               std::logic_error);
}

TEST(ValueFile, UnwritableDirectoryIsAClearError) {
  try {
    write_value_file("/nonexistent-dir/out.h5", example());
    FAIL() << "no error";
  } catch (const ValueFileError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write in /nonexistent-dir"), std::string::npos) << e.what();
  }
}

TEST(ValueFile, ReadingSomethingElseIsAClearError) {
  auto dir = scratch("notours");
  auto path = (dir / "x.h5").string();
  { std::ofstream(path) << "not hdf5"; }
  EXPECT_THROW(read_value_file(path), ValueFileError);
  EXPECT_THROW(read_value_file((dir / "missing.h5").string()), ValueFileError);
}

// ---- a damaged or hostile file is refused by the reader, with what is wrong ----

namespace {

/// A good file, changed by `patch` through HDF5 itself; then read_value_file's message.
template <class Patch>
std::string read_patched(const std::string& name, Patch patch) {
  const auto path = (scratch("damaged_" + name) / "v.h5").string();
  write_value_file(path, example());
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(f, 0);
    patch(f);
    H5Fclose(f);
  }
  try {
    (void)read_value_file(path);
  } catch (const ValueFileError& e) {
    return e.what();
  }
  return "(read without error)";
}

template <class T>
void overwrite(hid_t f, const char* name, hid_t type, const std::vector<T>& values) {
  const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  ASSERT_GE(ds, 0) << name;
  EXPECT_GE(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0) << name;
  H5Dclose(ds);
}

/// grid/names replaced (fixed-length UTF-8 strings of the dataset's width,
/// as the writer stores them).
void overwrite_names(hid_t f, const std::vector<const char*>& names) {
  const hid_t ds = H5Dopen2(f, "grid/names", H5P_DEFAULT);
  ASSERT_GE(ds, 0);
  const hid_t type = H5Dget_type(ds);
  const std::size_t width = H5Tget_size(type);
  std::vector<char> packed(width * names.size(), '\0');
  for (std::size_t k = 0; k < names.size(); ++k) std::strncpy(packed.data() + k * width, names[k], width - 1);
  EXPECT_GE(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()), 0);
  H5Tclose(type);
  H5Dclose(ds);
}

void set_attr(hid_t f, const char* object, const char* attr, double v) {
  // replaced, as a float64 (the reader reads numbers of either kind)
  ASSERT_GE(H5Adelete_by_name(f, object, attr, H5P_DEFAULT), 0) << object << " " << attr;
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate_by_name(f, object, attr, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(a, 0) << object << " " << attr;
  EXPECT_GE(H5Awrite(a, H5T_NATIVE_DOUBLE, &v), 0);
  H5Aclose(a);
  H5Sclose(space);
}

#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)

}  // namespace

TEST(ValueFileReader, NodeCountsThatOverflowAreRefused) {
  // 2^62 + 1 times 4 wraps to 4 in 64 bits: the product passed the size check
  // and eval read out of bounds
  const auto m = read_patched("overflow", [](hid_t f) {
    overwrite<std::int64_t>(f, "grid/nodes", H5T_NATIVE_INT64, {(std::int64_t{1} << 62) + 1, 4});
  });
  EXPECT_HAS(m, "the grid's node counts multiply to more nodes than any memory holds");
}

TEST(ValueFileReader, GridsThatCannotBeAreRefused) {
  EXPECT_HAS(read_patched("nan_bound", [](hid_t f) {
               overwrite<double>(f, "grid/lower", H5T_NATIVE_DOUBLE, {std::nan(""), 0.0});
             }),
             "axis x has bounds [nan, 1]");
  EXPECT_HAS(read_patched("inf_bound", [](hid_t f) {
               overwrite<double>(f, "grid/upper", H5T_NATIVE_DOUBLE, {1.0, INFINITY});
             }),
             "axis psi has bounds [0, inf]");
  EXPECT_HAS(read_patched("same_names", [](hid_t f) { overwrite_names(f, {"x", "x"}); }),
             "two axes are named 'x'");
  EXPECT_HAS(read_patched("empty_name", [](hid_t f) { overwrite_names(f, {"x", ""}); }),
             "axis 1 has an empty name");
}

TEST(ValueFileReader, ValuesAndTimesOutOfOrderAreRefused) {
  EXPECT_HAS(read_patched("nan_value", [](hid_t f) {
               std::vector<double> v = field(0);
               v[7] = std::nan("");
               overwrite<double>(f, "value", H5T_NATIVE_DOUBLE, v);
             }),
             "V(., 0) is nan at node 7: the file is damaged");
  EXPECT_HAS(read_patched("inf_snapshot", [](hid_t f) {
               std::vector<double> v = field(500);
               std::vector<double> both = v;
               both.insert(both.end(), v.begin(), v.end());
               both[25] = INFINITY;
               overwrite<double>(f, "stages/1/values", H5T_NATIVE_DOUBLE, both);
             }),
             "stages/1/values at t = 3 is inf at node 5");
  EXPECT_HAS(read_patched("descending", [](hid_t f) {
               overwrite<double>(f, "stages/1/times", H5T_NATIVE_DOUBLE, {3.0, 2.0});
             }),
             "stage 1's snapshot times are not ascending (3 then 2)");
  EXPECT_HAS(read_patched("t1_before_t0", [](hid_t f) { set_attr(f, "stages/1", "t1", 1.0); }),
             "stage 1 has the slice [2, 1]");
  EXPECT_HAS(read_patched("count", [](hid_t f) { set_attr(f, "stages", "count", 1e6); }),
             "group 'stages' says it has 1000000 stages but holds 2");
}

// A file that says it has an error estimate but holds a damaged one.
TEST(ValueFileReader, DamagedErrorEstimatesAreRefused) {
  auto with_errors = [](const std::string& name) {
    const auto path = (scratch("damaged_errors_" + name) / "v.h5").string();
    auto vf = example();
    vf.error = ErrorEstimateInfo{"test", 1.0};
    vf.answer.errors.assign(20, 0.5);
    for (auto& st : vf.stages)
      for (auto& sn : st.snapshots) sn.errors.assign(20, 0.25);
    write_value_file(path, vf);
    return path;
  };
  auto message = [](const std::string& path) -> std::string {
    try {
      (void)read_value_file(path);
    } catch (const ValueFileError& e) {
      return e.what();
    }
    return "(read without error)";
  };
  std::string path = with_errors("negative");
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    std::vector<double> e(40, 0.25);
    e[22] = -0.5;
    overwrite<double>(f, "stages/1/errors", H5T_NATIVE_DOUBLE, e);
    H5Fclose(f);
  }
  EXPECT_HAS(message(path), "stages/1/errors at t = 3 is -0.5 at node 2 (an error estimate is a finite number >= 0)");
  path = with_errors("missing");
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(H5Ldelete(f, "error", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  EXPECT_HAS(message(path), "no dataset 'error'");
}

TEST(ValueFileReader, WhatIsNotAFileIsNamedWithoutOpeningIt) {
  const fs::path dir = scratch("not_files");
  const auto fifo = dir / "pipe.h5";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  try {
    (void)read_value_file(fifo.string());  // a FIFO would block here forever
    FAIL();
  } catch (const ValueFileError& e) {
    EXPECT_HAS(std::string(e.what()), "not a regular file");
  }
  try {
    (void)read_value_file(dir.string());
    FAIL();
  } catch (const ValueFileError& e) {
    EXPECT_HAS(std::string(e.what()), "a directory, not a value file");
  }
  fs::create_symlink(dir / "b", dir / "a");
  fs::create_symlink(dir / "a", dir / "b");
  try {
    (void)read_value_file((dir / "a").string());
    FAIL();
  } catch (const ValueFileError& e) {
    EXPECT_HAS(std::string(e.what()), "a loop of symbolic links");
  }
}

// ---- checksums ---------------------------------------------------------------

namespace {

std::string slurp_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void put_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
}

}  // namespace

TEST(ValueFileChecksums, Fletcher32IsWhatHdf5sOwnFilterStores) {
  // HDF5 filters a chunk of n bytes (odd and even n, over 360 words) with
  // its Fletcher-32; the raw chunk read back ends with our checksum
  const auto path = (scratch("fletcher") / "f.h5").string();
  for (std::size_t n : {std::size_t{1}, std::size_t{7}, std::size_t{720}, std::size_t{1001}, std::size_t{4096}}) {
    std::vector<unsigned char> data(n);
    for (std::size_t i = 0; i < n; ++i) data[i] = static_cast<unsigned char>((i * 37 + 11) ^ (i >> 3));
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t dims[1] = {n};
    const hid_t space = H5Screate_simple(1, dims, nullptr), dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 1, dims);
    H5Pset_fletcher32(dcpl);
    const hid_t ds = H5Dcreate2(f, "d", H5T_NATIVE_UCHAR, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0);
    H5Dflush(ds);
    hsize_t stored = 0;
    const hsize_t origin[1] = {0};
    ASSERT_GE(H5Dget_chunk_storage_size(ds, origin, &stored), 0);
    ASSERT_EQ(stored, n + 4);
    std::vector<unsigned char> raw(stored);
    std::uint32_t mask = 0;
    ASSERT_GE(H5Dread_chunk(ds, H5P_DEFAULT, origin, &mask, raw.data()), 0);
    std::vector<unsigned char> ours(data);
    ours.resize(n + 4);
    append_fletcher32(ours.data(), n);
    EXPECT_EQ(raw, ours) << n << " bytes";
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Fclose(f);
  }
}

TEST(ValueFileChecksums, AChangedByteInAValueChunkIsAnErrorNotAValue) {
  const fs::path path = scratch("flip-data") / "v.h5";
  ValueFile vf = example();
  // values that compress poorly, so that the chunk's bytes are easy to find: a distinctive double
  for (double& v : vf.answer.values) v = 0.123456789012345 + v;
  write_value_file(path.string(), vf);
  ASSERT_NO_THROW(read_value_file(path.string()));
  std::string bytes = slurp_bytes(path);
  // the deflated chunk of /value sits among the file's bytes; flip one in
  // every run of bytes HDF5 does not read as metadata: the last chunk
  // written (V(., 0) is written first, but every value chunk is checked alike)
  bool refused = false;
  for (std::size_t at = bytes.size() / 2; at < bytes.size() && !refused; at += 97) {
    std::string damaged = bytes;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x10);
    put_bytes(path, damaged);
    try {
      const ValueFile back = read_value_file(path.string());
      // a byte nobody reads, or one whose change every check let through: the values must be the same
      EXPECT_EQ(back.answer.values, vf.answer.values) << "byte " << at << " changed a value unnoticed";
    } catch (const ValueFileError& e) {
      refused = true;
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(refused) << "no flipped byte was caught";
}

TEST(ValueFileChecksums, AChangedByteInAnAttributeIsCaughtByTheHeadersChecksum) {
  const fs::path path = scratch("flip-attr") / "v.h5";
  ValueFile vf = example();
  vf.spec_text = "spec gra = F[0,4] target | F[4,4] terminal  # a distinctive comment\n";
  write_value_file(path.string(), vf);
  std::string bytes = slurp_bytes(path);
  const auto at = bytes.find("a distinctive comment");
  ASSERT_NE(at, std::string::npos) << "the attribute is stored in the object header, as fixed-length text";
  bytes[at] = 'A';
  put_bytes(path, bytes);
  try {
    const ValueFile back = read_value_file(path.string());
    FAIL() << "a changed attribute was read: " << back.spec_text;
  } catch (const ValueFileError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}
