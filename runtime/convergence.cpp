#include "runtime/convergence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hjc::rt {

template <class T>
WindowChange window_change(const T* v, const double* checkpoint, std::size_t begin, std::size_t end, double band) {
  WindowChange c;
  for (std::size_t i = begin; i < end; ++i) {
    const double now = static_cast<double>(v[i]), before = checkpoint[i];
    double d = std::fabs(now - before);
    if (std::isnan(d)) d = std::numeric_limits<double>::infinity();
    if (d > c.largest) {
      c.largest = d;
      c.at = i;
    }
    if (d > c.banded && !(std::fabs(now) > band)) {  // NaN is inside
      c.banded = d;
      c.banded_at = i;
    }
    c.sign_changes += static_cast<std::size_t>((now >= 0.0) != (before >= 0.0));
  }
  return c;
}

WindowChange merge(const WindowChange& a, const WindowChange& b) {
  WindowChange m = a.largest >= b.largest ? a : b;
  if (a.largest == b.largest) m.at = std::min(a.at, b.at);
  m.sign_changes = a.sign_changes + b.sign_changes;
  const WindowChange& in = a.banded >= b.banded ? a : b;
  m.banded = in.banded;
  m.banded_at = a.banded == b.banded ? std::min(a.banded_at, b.banded_at) : in.banded_at;
  return m;
}

template WindowChange window_change(const double*, const double*, std::size_t, std::size_t, double);
template WindowChange window_change(const float*, const double*, std::size_t, std::size_t, double);

}  // namespace hjc::rt
