#pragma once
// TVD Runge-Kutta time stepping (Shu-Osher) in s = t1 - t (backward time),
// and the CFL step size.
//
// With L(v, t) = Hhat(v) at time t, one step from t to t - dt:
//   RK1: v' = v + dt L(v, t)
//   RK2: v1 = v + dt L(v, t);      v' = 1/2 v + 1/2 (v1 + dt L(v1, t - dt))
//   RK3: v1 = v + dt L(v, t);      v2 = 3/4 v + 1/4 (v1 + dt L(v1, t - dt))
//        v' = 1/3 v + 2/3 (v2 + dt L(v2, t - dt/2))
// Every stage is  out = a v + b (in + dt L(in, t - c dt)).

#include <cstddef>
#include <limits>
#include <stdexcept>

namespace hjc::rt {

struct RkStage {
  double a;  ///< weight of the step's initial value v
  double b;  ///< weight of (in + dt L(in))
  double c;  ///< the stage is evaluated at t - c dt
};

struct RkScheme {
  int stages;
  RkStage stage[3];
};

inline RkScheme tvd_rk(int order) {
  switch (order) {
    case 1: return {1, {{0.0, 1.0, 0.0}, {}, {}}};
    case 2: return {2, {{0.0, 1.0, 0.0}, {0.5, 0.5, 1.0}, {}}};
    case 3: return {3, {{0.0, 1.0, 0.0}, {0.75, 0.25, 1.0}, {1.0 / 3.0, 2.0 / 3.0, 0.5}}};
    default: throw std::invalid_argument("TVD Runge-Kutta order must be 1, 2 or 3");
  }
}

/// out[j] = a v[j] + b (in[j] + dt hhat[j])  (a == 0: out = in + dt hhat exactly).
/// T: double or float (the solver's precision); a, b and dt are rounded to T.
template <class T>
inline void rk_combine(T* __restrict out, double a, const T* __restrict v, double b, const T* __restrict in,
                       double dt, const T* __restrict hhat, std::size_t n) {
  const T at = static_cast<T>(a), bt = static_cast<T>(b), dtt = static_cast<T>(dt);
  if (a == 0.0) {
    for (std::size_t j = 0; j < n; ++j) out[j] = in[j] + dtt * hhat[j];
  } else {
    for (std::size_t j = 0; j < n; ++j) out[j] = at * v[j] + bt * (in[j] + dtt * hhat[j]);
  }
}

/// The same computed in double from T values (a float solver's last RK
/// stage, whose values are bounded and projected in double).
template <class T>
inline void rk_combine_wide(double* __restrict out, double a, const T* __restrict v, double b,
                            const T* __restrict in, double dt, const T* __restrict hhat, std::size_t n) {
  if (a == 0.0) {
    for (std::size_t j = 0; j < n; ++j) out[j] = in[j] + dt * static_cast<double>(hhat[j]);
  } else {
    for (std::size_t j = 0; j < n; ++j)
      out[j] = a * static_cast<double>(v[j]) + b * (static_cast<double>(in[j]) + dt * static_cast<double>(hhat[j]));
  }
}

/// The CFL step: cfl / rate with rate = max over nodes of sum_i alpha_i / dx_i
/// (infinite when rate == 0: nothing moves).
inline double cfl_step(double cfl, double rate) {
  return rate > 0.0 ? cfl / rate : std::numeric_limits<double>::infinity();
}

}  // namespace hjc::rt
