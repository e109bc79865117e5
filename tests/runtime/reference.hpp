#pragma once
// A slow, direct solver of the five canonical HJ terminal value problems of
// the paper's Table 2 (terminal, reach, avoid, constrained terminal,
// reach-avoid) on a 2-D grid, written node by node from the textbook
// formulas: literal WENO5 (literal.hpp) with the ghost rule of boundary.hpp
// (ghost_literal; the running maximum of the claimable values at the edges
// kept here by hand), global Lax-Friedrichs, TVD-RK3, the step bounds of
// stage_solver.cpp (the maximum principle: the range of v(t1), of min(r, q)
// and of q so far, and of the ghosts that leave their edge value), the
// local bounds (within 2 nodes of a node where v == r or v == q, away from
// the edges, the range of the 3x3 box around the node), the task's own terminal
// condition and projection.
// It shares no code with the runtime's solver; Observation 1 tests compare.
//
// Dynamics: x' = f0(x) + u + d, u in ball(0, a), d in box([-b,-b],[b,b]):
//   H(x, p) = p . f0(x) + a |p| - b (|p_0| + |p_1|),  alpha_i = max|f0_i| + a + b.

#include "literal.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

namespace hjc::test {

enum class Task { terminal, reach, avoid, constrained_terminal, reach_avoid };

struct ReferenceProblem {
  std::size_t n = 31;
  double lo = -1, hi = 1;
  double a = 1.0, b = 0.25;
  std::function<double(double, double)> f0x, f0y;                 // drift
  std::function<double(double, double, double)> r, q;             // tubes (x, y, t)
  std::function<double(double, double)> l;                        // terminal
  double t0 = 0, t1 = 0.5, cfl = 0.75;
};

inline std::vector<double> reference_solve(const ReferenceProblem& P, Task task) {
  const std::size_t n = P.n;
  const double dx = (P.hi - P.lo) / static_cast<double>(n - 1);
  auto X = [&](std::size_t i) { return P.lo + static_cast<double>(i) * dx; };
  std::vector<double> v(n * n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const double x = X(i), y = X(j);
      double val = 0;
      switch (task) {
        case Task::terminal: val = P.l(x, y); break;
        case Task::reach: val = P.r(x, y, P.t1); break;
        case Task::avoid: val = P.q(x, y, P.t1); break;
        case Task::constrained_terminal: val = std::min(P.q(x, y, P.t1), P.l(x, y)); break;
        case Task::reach_avoid: val = std::min(P.q(x, y, P.t1), P.r(x, y, P.t1)); break;
      }
      v[i * n + j] = val;
    }
  double ax = 0, ay = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      ax = std::max(ax, std::fabs(P.f0x(X(i), X(j))) + P.a + P.b);
      ay = std::max(ay, std::fabs(P.f0y(X(i), X(j))) + P.a + P.b);
    }
  const double dt_cfl = P.cfl / (ax / dx + ay / dx);

  // What the task can claim beyond the ends of every line (edge_bounds.hpp):
  // the running maxima R of r and Q of q and the terminal function Lt at
  // the edge node and its neighbour, W[what][axis][end][2 line + m] (m = 0:
  // edge node, 1: neighbour), each extrapolated linearly; the claimable
  // value k cells out is min(Q_k, max(R_k, Lt_k)).
  const double inf = std::numeric_limits<double>::infinity();
  const bool reach = task == Task::reach || task == Task::reach_avoid;
  const bool con = task == Task::avoid || task == Task::constrained_terminal || task == Task::reach_avoid;
  auto r_at = [&](std::size_t k, double tt) { return reach ? P.r(X(k / n), X(k % n), tt) : -inf; };
  auto q_at = [&](std::size_t k, double tt) { return con ? P.q(X(k / n), X(k % n), tt) : inf; };
  // the terminal function as the runtime stage of test_gra.cpp has it (for
  // reach it is r - 1, which never decides max(R, Lt); for avoid +inf)
  auto l_at = [&](std::size_t k) {
    if (task == Task::terminal || task == Task::constrained_terminal) return P.l(X(k / n), X(k % n));
    if (task == Task::avoid) return inf;
    return -inf;
  };
  enum { kR, kQ, kL };
  std::vector<double> W[3][2][2];
  for (auto& w : W)
    for (auto& a : w)
      for (auto& e : a) e.assign(2 * n, -inf);
  auto node = [&](int axis, std::size_t line, std::size_t k) { return axis == 0 ? k * n + line : line * n + k; };
  auto absorb = [&](int what, const std::function<double(std::size_t)>& f) {
    for (int axis = 0; axis < 2; ++axis)
      for (std::size_t line = 0; line < n; ++line)
        for (int end = 0; end < 2; ++end)
          for (std::size_t m = 0; m < 2; ++m) {
            double& u = W[what][axis][end][2 * line + m];
            u = std::max(u, f(node(axis, line, end == 0 ? m : n - 1 - m)));
          }
  };
  absorb(kL, l_at);
  absorb(kR, [&](std::size_t k) { return r_at(k, P.t1); });
  absorb(kQ, [&](std::size_t k) { return q_at(k, P.t1); });
  // c_k and a_k of one line end
  auto ceiling = [&](int axis, int end, std::size_t line, long k, double& c, double& a) {
    auto ext = [&](int what, double kk) {
      const double e = W[what][axis][end][2 * line], x = W[what][axis][end][2 * line + 1];
      return std::isfinite(e - x) ? e + kk * (e - x) : e;
    };
    const double kk = static_cast<double>(k);
    c = std::min(ext(kQ, kk), std::max(ext(kR, kk), ext(kL, kk)));
    const double c0 = std::min(ext(kQ, 0.0), std::max(ext(kR, 0.0), ext(kL, 0.0)));
    a = c - c0 > 0.0 ? c - c0 : 0.0;
  };
  double lo = *std::min_element(v.begin(), v.end()), hi = *std::max_element(v.begin(), v.end());

  auto L = [&](const std::vector<double>& w) {
    std::vector<double> out(n * n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        auto ext = [&](long k, bool along_x) {  // ghosts: boundary.hpp's rule
          auto at = [&](long m) { return along_x ? w[static_cast<std::size_t>(m) * n + j] : w[i * n + static_cast<std::size_t>(m)]; };
          const long N = static_cast<long>(n);
          const std::size_t line = along_x ? j : i;
          double c, a;
          if (k < 0) {
            ceiling(along_x ? 0 : 1, 0, line, -k, c, a);
            return ghost_literal(at(0), at(1), c, a, -k);
          }
          if (k >= N) {
            ceiling(along_x ? 0 : 1, 1, line, k - N + 1, c, a);
            return ghost_literal(at(N - 1), at(N - 2), c, a, k - N + 1);
          }
          return at(k);
        };
        const Line lx = [&](long k) { return ext(k, true); };
        const Line ly = [&](long k) { return ext(k, false); };
        const double pxm = weno5_literal(lx, static_cast<long>(i), dx, true);
        const double pxp = weno5_literal(lx, static_cast<long>(i), dx, false);
        const double pym = weno5_literal(ly, static_cast<long>(j), dx, true);
        const double pyp = weno5_literal(ly, static_cast<long>(j), dx, false);
        const double px = (pxm + pxp) / 2, py = (pym + pyp) / 2;
        const double H = px * P.f0x(X(i), X(j)) + py * P.f0y(X(i), X(j)) + P.a * std::hypot(px, py) -
                         P.b * (std::fabs(px) + std::fabs(py));
        out[i * n + j] = H + ax * (pxp - pxm) / 2 + ay * (pyp - pym) / 2;  // backward-time LF
      }
    return out;
  };

  // the ghosts k = 1..3 beyond both ends of every line, by the same rule
  auto ghost_range = [&](const std::vector<double>& w) {
    for (int axis = 0; axis < 2; ++axis)
      for (std::size_t line = 0; line < n; ++line)
        for (int end = 0; end < 2; ++end) {
          const double e = w[node(axis, line, end == 0 ? 0 : n - 1)];
          const double x = w[node(axis, line, end == 0 ? 1 : n - 2)];
          for (long k = 1; k <= 3; ++k) {
            double c, a;
            ceiling(axis, end, line, k, c, a);
            const double g = ghost_literal(e, x, c, a, k);
            if (g > e) hi = std::max(hi, g);
            if (g < e) lo = std::min(lo, g);
          }
        }
  };

  // local bounds: the nodes the projection holds (v == r or v == q), and
  // the step's bounds within 2 nodes of them
  std::vector<char> binding(n * n);
  auto mark = [&](double tt) {
    for (std::size_t k = 0; k < n * n; ++k) binding[k] = v[k] == r_at(k, tt) || v[k] == q_at(k, tt);
  };
  mark(P.t1);
  auto local_bound = [&](std::size_t i, std::size_t j, double w) {
    if (i == 0 || j == 0 || i + 1 == n || j + 1 == n) return w;
    bool near = false;
    for (long a = -2; a <= 2; ++a)
      for (long b = -2; b <= 2; ++b) {
        const long ii = static_cast<long>(i) + a, jj = static_cast<long>(j) + b;
        if (ii >= 0 && jj >= 0 && ii < static_cast<long>(n) && jj < static_cast<long>(n))
          near = near || binding[static_cast<std::size_t>(ii) * n + static_cast<std::size_t>(jj)];
      }
    if (!near) return w;
    double mn = inf, mx = -inf;
    for (std::size_t ii = i - 1; ii <= i + 1; ++ii)
      for (std::size_t jj = j - 1; jj <= j + 1; ++jj) {
        mn = std::min(mn, v[ii * n + jj]);
        mx = std::max(mx, v[ii * n + jj]);
      }
    return std::min(mx, std::max(mn, w));
  };

  double t = P.t1;
  while (t > P.t0) {
    ghost_range(v);
    double dt = dt_cfl, tn = t - dt;
    if (t - P.t0 <= dt_cfl * (1 + 1e-9)) {
      dt = t - P.t0;
      tn = P.t0;
    }
    const auto k1 = L(v);
    std::vector<double> v1(n * n), v2(n * n), v3(n * n);
    for (std::size_t k = 0; k < n * n; ++k) v1[k] = v[k] + dt * k1[k];
    const auto k2 = L(v1);
    for (std::size_t k = 0; k < n * n; ++k) v2[k] = 0.75 * v[k] + 0.25 * (v1[k] + dt * k2[k]);
    const auto k3 = L(v2);
    for (std::size_t k = 0; k < n * n; ++k) v3[k] = v[k] / 3 + 2.0 / 3 * (v2[k] + dt * k3[k]);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        double& w = v3[i * n + j];
        const double x = X(i), y = X(j);
        w = std::min(hi, std::max(lo, w));
        w = local_bound(i, j, w);
        if (task == Task::reach || task == Task::reach_avoid) w = std::max(P.r(x, y, tn), w);
        if (task == Task::avoid || task == Task::constrained_terminal || task == Task::reach_avoid)
          w = std::min(P.q(x, y, tn), w);
      }
    for (std::size_t k = 0; k < n * n; ++k) {
      hi = std::max(hi, std::min(r_at(k, tn), q_at(k, tn)));
      lo = std::min(lo, q_at(k, tn));
    }
    v = v3;
    t = tn;
    mark(tn);
    absorb(kR, [&](std::size_t k) { return r_at(k, tn); });
    absorb(kQ, [&](std::size_t k) { return q_at(k, tn); });
  }
  return v;
}

}  // namespace hjc::test
