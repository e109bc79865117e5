// field: expressions over the whole grid (see field.hpp).
#include "compiler/lower/field.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hjc {

double polygon_signed_distance(const std::vector<std::vector<double>>& v, double px, double py);  // model.cpp

std::vector<rt::Axis> grid_axes(const System& system) {
  std::vector<rt::Axis> axes;
  for (auto& s : system.states) axes.push_back({s.name, s.lo, s.hi, s.nodes, s.periodic});
  return axes;
}

namespace {

/// A field during evaluation: one number for every node, or an array.
struct Field {
  bool uniform = true;
  double v = 0;
  std::vector<double> a;
  double at(std::size_t i) const { return uniform ? v : a[i]; }
};

using Lockstep = std::function<std::span<const double>(std::size_t, double)>;

/// Nodes per pass of evaluate_field: 32 KiB per intermediate array, so a
/// pass's intermediates stay in the L2 cache and come from malloc's reused
/// memory. Whole-grid intermediates were fresh memory for every operation:
/// a page fault per 4 KiB (up to 10 us on a virtual machine), which made
/// the patient's 4-D fields cost seconds.
constexpr std::size_t kFieldChunk = 4096;

/// One pass: the expression at the nodes [begin, begin + n).
struct Evaluator {
  const rt::Grid& grid;
  double t;
  const StageValues& values;
  const Lockstep* lockstep;
  std::size_t begin = 0, n = 0;

  Field uniform(double v) const { return Field{true, v, {}}; }
  Field array(std::vector<double> a) const { return Field{false, 0, std::move(a)}; }

  std::vector<double> coords(std::size_t axis) const {
    std::vector<double> out(n);
    const int ax = static_cast<int>(axis);
    const std::size_t stride = grid.stride(ax), extent = grid.extent(ax);
    for (std::size_t f = 0; f < n; ++f) out[f] = grid.coord(ax, ((begin + f) / stride) % extent);
    return out;
  }

  template <class F>
  Field map1(const Field& x, F f) const {
    if (x.uniform) return uniform(f(x.v));
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = f(x.a[i]);
    return array(std::move(out));
  }
  template <class F>
  Field map2(const Field& x, const Field& y, F f) const {
    if (x.uniform && y.uniform) return uniform(f(x.v, y.v));
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = f(x.at(i), y.at(i));
    return array(std::move(out));
  }

  Field slice(std::span<const double> v, std::size_t stage) const {
    if (v.size() != grid.size())
      throw std::logic_error(fmt::format("evaluate_field: stage {} has {} values, the grid {}", stage + 1, v.size(),
                                         grid.size()));
    return array(std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(begin),
                                     v.begin() + static_cast<std::ptrdiff_t>(begin + n)));
  }

  Field eval(const Expr& e) const {
    const auto& a = e->args;
    switch (e->op) {
      case Op::constant: return uniform(e->value);
      case Op::state: return array(coords(e->index));
      case Op::time: return uniform(t);
      case Op::control:
      case Op::disturbance: throw std::logic_error("evaluate_field: an input in a field");
      case Op::stage_value: {
        if (e->at) {
          if (e->index >= values.results.size() || values.results[e->index].value_t0.empty())
            throw std::logic_error(fmt::format("evaluate_field: stage {} is not solved yet", e->index + 1));
          return slice(values.results[e->index].value_t0, e->index);
        }
        if (!lockstep) throw std::logic_error("evaluate_field: a lockstep value outside its group");
        return slice((*lockstep)(e->index, t), e->index);
      }
      case Op::named: return eval(a[0]);
      case Op::neg: return map1(eval(a[0]), [](double x) { return -x; });
      case Op::abs: return map1(eval(a[0]), [](double x) { return std::fabs(x); });
      case Op::sqrt: return map1(eval(a[0]), [](double x) { return std::sqrt(x); });
      case Op::exp: return map1(eval(a[0]), [](double x) { return std::exp(x); });
      case Op::log: return map1(eval(a[0]), [](double x) { return std::log(x); });
      case Op::sin: return map1(eval(a[0]), [](double x) { return std::sin(x); });
      case Op::cos: return map1(eval(a[0]), [](double x) { return std::cos(x); });
      case Op::tan: return map1(eval(a[0]), [](double x) { return std::tan(x); });
      case Op::add: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return x + y; });
      case Op::sub: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return x - y; });
      case Op::mul: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return x * y; });
      case Op::div: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return x / y; });
      case Op::pow: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return std::pow(x, y); });
      case Op::atan2: return map2(eval(a[0]), eval(a[1]), [](double x, double y) { return std::atan2(x, y); });
      case Op::min:
      case Op::max: {
        Field acc = eval(a[0]);
        for (std::size_t k = 1; k < a.size(); ++k)
          acc = e->op == Op::min ? map2(acc, eval(a[k]), [](double x, double y) { return std::min(x, y); })
                                 : map2(acc, eval(a[k]), [](double x, double y) { return std::max(x, y); });
        return acc;
      }
      case Op::norm: {
        Field acc = uniform(0);
        for (auto& s : a) acc = map2(acc, eval(s), [](double x, double y) { return x + y * y; });
        return map1(acc, [](double x) { return std::sqrt(x); });
      }
      case Op::piecewise: {
        Field var = eval(a[0]);
        if (var.uniform) return eval(e->pieces[piece_at(e->pieces, var.v)].value);
        std::vector<Field> vals;
        for (auto& p : e->pieces) vals.push_back(eval(p.value));
        std::vector<double> out(n);
        for (std::size_t i = 0; i < n; ++i) out[i] = vals[piece_at(e->pieces, var.a[i])].at(i);
        return array(std::move(out));
      }
      case Op::polygon_sdf: {
        auto xs = coords(e->axes[0]), ys = coords(e->axes[1]);
        std::vector<double> out(n);
        for (std::size_t i = 0; i < n; ++i) out[i] = polygon_signed_distance(e->vertices, xs[i], ys[i]);
        return array(std::move(out));
      }
    }
    throw std::logic_error("evaluate_field: unknown op");
  }
};

}  // namespace

void evaluate_field(const Expr& e, const rt::Grid& grid, double t, const StageValues& values, std::span<double> out,
                    const Lockstep* lockstep) {
  if (out.size() != grid.size()) throw std::invalid_argument("evaluate_field: output size != grid size");
  // pass by pass; every node's operations are those of one whole-grid pass
  const std::size_t total = grid.size();
  for (std::size_t begin = 0; begin < total; begin += kFieldChunk) {
    const Evaluator ev{grid, t, values, lockstep, begin, std::min(kFieldChunk, total - begin)};
    const Field f = ev.eval(e);
    const auto at = out.begin() + static_cast<std::ptrdiff_t>(begin);
    if (f.uniform)
      std::fill(at, at + static_cast<std::ptrdiff_t>(ev.n), f.v);
    else
      std::copy(f.a.begin(), f.a.end(), at);
  }
}

std::optional<NonFinite> find_non_finite(const Expr& e, const rt::Grid& grid, double t) {
  const StageValues none;
  std::optional<NonFinite> found;
  const std::size_t total = grid.size();
  for (std::size_t begin = 0; begin < total; begin += kFieldChunk) {
    const Evaluator ev{grid, t, none, nullptr, begin, std::min(kFieldChunk, total - begin)};
    const Field f = ev.eval(e);
    for (std::size_t i = 0; i < ev.n; ++i) {
      const double v = f.at(i);
      if (std::isfinite(v)) continue;
      if (!found) found = NonFinite{begin + i, v, 0};
      ++found->count;
    }
  }
  return found;
}

}  // namespace hjc
