// The end-of-step kernels of projection.hpp: finish_values, the one-pass
// clip, projection and binding mark, against the three separate calls it
// replaces (clip_to_range, gra_project, mark_binding), bitwise, for every
// way a tube can be read (array, constant, skipped at -inf / +inf), with
// and without the clip and the mark, NaN and infinite values included, in
// both precisions.

#include "runtime/projection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace hjc::rt;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// values with repeats (so that some equal a tube), NaN and infinities
template <class T>
std::vector<T> values(std::mt19937& rng, std::size_t n) {
  std::uniform_int_distribution<int> pick(0, 19);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<T> v(n);
  for (auto& x : v) {
    const int k = pick(rng);
    x = k == 0   ? std::numeric_limits<T>::quiet_NaN()
        : k == 1 ? static_cast<T>(kInf)
        : k == 2 ? static_cast<T>(-kInf)
        : k < 8  ? static_cast<T>(0.25 * static_cast<double>(k - 5))
                 : static_cast<T>(u(rng));
  }
  return v;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// T: the stored type of v; R: the solver's precision the tubes round to
template <class T, class R>
void matches_the_three_calls() {
  std::mt19937 rng(5);
  const std::size_t n = 203;  // vector widths and a remainder
  std::vector<double> ra(n), qa(n);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (std::size_t i = 0; i < n; ++i) {
    ra[i] = i % 7 == 0 ? -kInf : 0.25 * static_cast<double>(static_cast<int>(i % 5) - 2) + (i % 3 == 0 ? 0.0 : u(rng));
    qa[i] = i % 11 == 0 ? kInf : ra[i] + (i % 4 == 0 ? 0.0 : std::abs(u(rng)));
  }
  const TubeView tubes_r[] = {{ra.data(), 0.0}, {nullptr, 0.25}, {nullptr, -kInf}};
  const TubeView tubes_q[] = {{qa.data(), 0.0}, {nullptr, 0.5}, {nullptr, kInf}};
  int cases = 0;
  for (const TubeView& r : tubes_r)
    for (const TubeView& q : tubes_q)
      for (bool clip : {false, true})
        for (bool mark : {false, true}) {
          const std::vector<T> v = values<T>(rng, n);
          std::vector<unsigned char> b0(n);
          for (std::size_t i = 0; i < n; ++i) b0[i] = static_cast<unsigned char>(i % 3 == 0);
          const double lo = -1.25, hi = 1.75;
          // the three calls
          std::vector<T> want = v;
          std::vector<unsigned char> want_b = b0;
          if (clip) clip_to_range(want.data(), n, lo, hi);
          gra_project<T, R>(want.data(), n, r, q);
          const bool want_changed = mark && mark_binding<T, R>(want.data(), n, r, q, want_b.data());
          // one pass
          std::vector<T> got = v;
          std::vector<unsigned char> got_b = b0;
          const bool changed = finish_values<T, R>(got.data(), n, clip, lo, hi, r, q, mark ? got_b.data() : nullptr);
          const std::string what = std::string("r ") + (r.values ? "array" : std::to_string(r.value)) + ", q " +
                                   (q.values ? "array" : std::to_string(q.value)) + (clip ? ", clip" : "") +
                                   (mark ? ", mark" : "");
          EXPECT_TRUE(same_bits(got, want)) << what;
          EXPECT_EQ(got_b, want_b) << what;
          EXPECT_EQ(changed, want_changed) << what;
          ++cases;
        }
  EXPECT_EQ(cases, 36);
}

}  // namespace

TEST(Projection, FinishValuesIsTheClipProjectionAndMarkBitwise) {
  matches_the_three_calls<double, double>();
  matches_the_three_calls<float, float>();
  matches_the_three_calls<double, float>();  // a float solver finishes its last stage in double
}

// The mark must say "changed" exactly when some mark differs from before.
TEST(Projection, FinishValuesReportsAChangedMark) {
  std::vector<double> v{0.0, 0.5, 1.0};
  const TubeView r{nullptr, 0.0}, q{nullptr, 1.0};
  std::vector<unsigned char> b{1, 0, 1};  // already what the values give
  EXPECT_FALSE(finish_values<double>(v.data(), v.size(), false, 0.0, 0.0, r, q, b.data()));
  b[1] = 1;
  EXPECT_TRUE(finish_values<double>(v.data(), v.size(), false, 0.0, 0.0, r, q, b.data()));
  EXPECT_EQ(b, (std::vector<unsigned char>{1, 0, 1}));
}
