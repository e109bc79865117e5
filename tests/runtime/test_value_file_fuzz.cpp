// The value-file reader against damaged files: bit flips, truncations and
// overwritten runs of bytes of a good file, seeded and bounded (the default
// suite); HJC_FUZZ_ITERATIONS runs more (the sanitized build runs it
// longer). Each read either returns the same values and text as the good
// file (the damage hit bytes nobody reads) or throws ValueFileError naming
// the file; a changed value read back, a crash, a hang (ctest's timeout)
// or an out-of-bounds read (ASan) fails.

#include "runtime/io/value_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace fs = std::filesystem;
using namespace hjc::rt;

namespace {

fs::path scratch(const std::string& name) {
  fs::path dir = fs::path(HJC_BINARY_DIR) / "tests" / "scratch" / "value_file_fuzz" / name;
  fs::create_directories(dir);
  return dir;
}

ValueFile example() {
  ValueFile vf;
  vf.axes = {{"x", -1.0, 1.0, 9, false}, {"psi", 0.0, 6.0, 8, true}};
  auto field = [](double offset) {
    std::vector<double> v(72);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = offset + std::sin(0.37 * static_cast<double>(i));
    return v;
  };
  vf.answer = {0.0, field(0)};
  ValueStage late{"late", "GRA(r=R2, q=Sq) on [2, 3]", 2.0, 3.0, true, true, {{2.0, field(5)}, {3.0, field(10)}}, "", {}, false, {}};
  ValueStage early{"early", "GRA(r=R1, q=Sq, l=V1(., 2)) on [0, 2]", 0.0, 2.0, false, true, {{0.0, field(0)}}, "", {}, false, {}};
  vf.stages = {early, late};
  vf.output_times = {3.0};
  vf.spec_name = "gra";
  vf.spec_source = "specs/line.stl";
  vf.spec_text = "spec gra = F[0,4] target | F[4,4] terminal\n";
  vf.plan_json = R"({"stages": 2})";
  vf.settings_json = R"({"scheme": "weno5"})";
  vf.hjc_version = "9.9.9";
  return vf;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Reads `bytes` as a value file: "" (read, and every value the same as
/// `want`'s), "CHANGED ..." (read with other values or text: the damage went
/// unnoticed), or the error's text.
std::string read_as_file(const fs::path& path, const std::string& bytes, const ValueFile& want) {
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  try {
    const ValueFile vf = read_value_file(path.string());
    if (vf.answer.values != want.answer.values) return "CHANGED: V(., 0)";
    if (vf.stages.size() != want.stages.size()) return "CHANGED: the stages";
    for (std::size_t i = 0; i < vf.stages.size(); ++i) {
      if (vf.stages[i].snapshots.size() != want.stages[i].snapshots.size()) return "CHANGED: a stage's snapshots";
      for (std::size_t k = 0; k < vf.stages[i].snapshots.size(); ++k)
        if (vf.stages[i].snapshots[k].values != want.stages[i].snapshots[k].values ||
            vf.stages[i].snapshots[k].time != want.stages[i].snapshots[k].time)
          return "CHANGED: a snapshot";
      if (vf.stages[i].name != want.stages[i].name || vf.stages[i].t0 != want.stages[i].t0) return "CHANGED: a stage";
    }
    if (vf.spec_text != want.spec_text || vf.plan_json != want.plan_json) return "CHANGED: the spec or plan text";
    return "";
  } catch (const ValueFileError& e) {
    return e.what();
  }
}

std::size_t iterations() {
  const char* n = std::getenv("HJC_FUZZ_ITERATIONS");
  return n ? static_cast<std::size_t>(std::strtoull(n, nullptr, 10)) : 400;
}

}  // namespace

TEST(ValueFileFuzz, DamagedFilesAreReadOrRefusedNeverACrash) {
  const fs::path dir = scratch("damaged"), good = dir / "good.h5", bad = dir / "bad.h5";
  write_value_file(good.string(), example());
  const std::string original = bytes_of(good);
  const ValueFile want = read_value_file(good.string());
  ASSERT_EQ(read_as_file(bad, original, want), "");
  std::mt19937_64 rng(20261224);
  std::size_t refused = 0, read = 0;
  const std::size_t n = iterations();
  for (std::size_t it = 0; it < n; ++it) {
    std::string b = original;
    switch (it % 4) {
      case 0: {  // one bit
        const std::size_t at = rng() % b.size();
        b[at] = static_cast<char>(b[at] ^ (1 << (rng() % 8)));
        break;
      }
      case 1: {  // a few bits anywhere
        for (int k = 0; k < 8; ++k) {
          const std::size_t at = rng() % b.size();
          b[at] = static_cast<char>(b[at] ^ (1 << (rng() % 8)));
        }
        break;
      }
      case 2:  // truncated
        b.resize(rng() % b.size());
        break;
      case 3: {  // a run overwritten with crafted bytes (0xff: huge sizes and addresses; random)
        const std::size_t at = rng() % b.size(), len = std::min<std::size_t>(1 + rng() % 32, b.size() - at);
        for (std::size_t k = 0; k < len; ++k) b[at + k] = (rng() % 2) ? '\xff' : static_cast<char>(rng());
        break;
      }
    }
    const std::string what = read_as_file(bad, b, want);
    EXPECT_NE(what.rfind("CHANGED", 0), 0u) << "damage " << it << " (kind " << it % 4 << ") went unnoticed: " << what;
    if (what.empty()) {
      ++read;
    } else {
      ++refused;
      EXPECT_NE(what.find(bad.string()), std::string::npos) << "the message names the file: " << what;
    }
  }
  std::printf("[ fuzz ] %zu damaged files: %zu refused, %zu read (their damage was in bytes no check covers)\n", n,
              refused, read);
  EXPECT_GT(refused, n / 4);
}
