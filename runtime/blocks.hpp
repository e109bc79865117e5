#pragma once
// How the solver cuts a slab into blocks of contiguous nodes, and the scratch
// one thread needs to process a block (stage_solver.cpp; the memory estimate
// counts it).

#include "runtime/grid.hpp"
#include "runtime/hamiltonian.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hjc::rt {

/// How a slab is cut into blocks of contiguous nodes: a block fixes the
/// indices i_0..i_m (len = stride(m) nodes; 1-D: the whole line). Derivatives
/// along axes k <= m read whole blocks at offsets +-r stride(k) (ghost blocks
/// near the ends); along axes k > m the block is copied with ghost runs
/// (fill_padded_axis) so that one kernel call covers it. m is the smallest
/// axis whose stride is at most kBlockTarget nodes (but m <= d - 2): long
/// enough rows for full-width vectors, short enough to stay in L2.
struct BlockPlan {
  static constexpr std::size_t kBlockTarget = 4096;
  int m = -1;
  std::size_t len = 0;        // nodes per block
  std::size_t per_layer = 0;  // blocks per layer of axis 0
  std::size_t pad = 0;        // largest padded copy over the axes k > m
  std::size_t outer[kMaxDims]{};  // per axis k > m: chunks of the padded copy

  BlockPlan() = default;
  explicit BlockPlan(const Grid& g) {
    const int d = g.dims();
    if (d == 1) {
      m = -1;
      len = g.size();
      per_layer = 1;
    } else {
      // the whole grid's strides choose m, so that a rank's part (Grid::part)
      // runs every axis through the same kernel path as one process does
      std::size_t whole_stride = 1;
      int first_short = d - 2;
      for (int k = d - 1; k-- > 0;) {
        whole_stride *= g.is_part() ? g.axis(k + 1).nodes : g.extent(k + 1);
        if (whole_stride <= kBlockTarget) first_short = k;
      }
      m = first_short;
      len = g.stride(m);
      per_layer = g.stride(0) / len;
    }
    for (int k = m + 1; k < d; ++k) {
      std::size_t o = 1;
      for (int a = m + 1; a < k; ++a) o *= g.extent(a);
      outer[k] = o;
      pad = std::max(pad, o * (g.extent(k) + 2 * kGhostWidth) * g.stride(k));
    }
  }
};

/// The axes (per axis, nonzero) whose edge ceilings lazy bounds under a
/// traced terminal store all the same (EdgeBounds::store_axes): every axis
/// but the blocks' axis m. Along axis m the ghost rows are kept from block
/// to block, so its ceilings are asked for once per face run and RK stage,
/// in runs of a whole block; an axis before m has every block within 3
/// layers of an end ask for the same run three times, and an axis inside
/// the blocks has each block ask for a few face nodes, so that recomputing
/// theirs cost the warehouse 9% of its time (docs/scale.md, "Edge bounds").
inline std::vector<char> traced_stored_axes(const Grid& g) {
  const BlockPlan plan(g);
  std::vector<char> out(static_cast<std::size_t>(g.dims()), 1);
  if (plan.m >= 0) out[static_cast<std::size_t>(plan.m)] = 0;
  return out;
}

/// Whether traced ceilings pay: axis m has faces (it is not periodic).
inline bool traced_ceilings_pay(const Grid& g) {
  const BlockPlan plan(g);
  return g.dims() >= 2 && plan.m >= 0 && g.boundary(plan.m) != AxisBoundary::periodic;
}

/// What one thread needs to process one block, in the solver's precision T.
template <class T>
struct BlockScratchT {
  std::vector<T> mem;
  T* left[kMaxDims]{};
  T* right[kMaxDims]{};
  T* p[kMaxDims]{};
  T* hhat = nullptr;
  T* alpha = nullptr;
  T* ghosts = nullptr;
  T* pad_in = nullptr;
  T* pad_left = nullptr;
  T* pad_right = nullptr;
  T* weno = nullptr;  // weno5_strided's work: 3 (n + stride) <= 3 pad
  T* beta_cur[3]{};   // WENO5 along axis m: left weights of the current block's row
  T* beta_next[3]{};  // ... and of the next row, kept for the next block
  std::size_t beta_for = static_cast<std::size_t>(-1);  // block whose row beta_next belongs to
  // Ghost rows along axis m beyond its low / high end (3 rows each), kept for
  // the next blocks of the same run along m (the rows of blocks i_m = 0, 1, 2
  // are the same, and those of n-3 .. n-1): the block at i_m = 0 (n - 1)
  // they were made for, or -1.
  T* m_ghosts = nullptr;
  std::size_t m_ghosts_lo_for = static_cast<std::size_t>(-1);
  std::size_t m_ghosts_hi_for = static_cast<std::size_t>(-1);
  HamiltonianScratchT<T> ham;
  std::vector<std::uint8_t> layer_mask;  // local bounds: one layer of axis 0
  std::vector<double> edge_caps;         // ceilings beyond the ends, when computed per block (edge_bounds.hpp)

  // Every array starts on a 64-byte boundary (a cache line, one AVX-512
  // vector): the kernels' full-width loads and stores then never straddle
  // two lines (on a 201-node row they otherwise did at every store).
  static constexpr std::size_t kAlign = 64 / sizeof(T);
  static std::size_t padded(std::size_t k) { return (k + kAlign - 1) / kAlign * kAlign; }
  static std::size_t values(int d, const BlockPlan& b) {
    return (3 * static_cast<std::size_t>(d) + 7 + 6) * padded(b.len) + 2 * padded(6 * b.len) + 3 * padded(b.pad) +
           padded(3 * b.pad) + kAlign;
  }

  BlockScratchT(int d, const BlockPlan& b) : mem(values(d, b), T(0)) {
    T* m = mem.data();
    while (reinterpret_cast<std::uintptr_t>(m) % 64 != 0) ++m;  // vector storage is T-aligned: < kAlign steps
    auto take = [&](std::size_t k) {
      T* r = m;
      m += padded(k);
      return r;
    };
    const std::size_t len = b.len;
    for (int k = 0; k < d; ++k) {
      left[k] = take(len);
      right[k] = take(len);
      p[k] = take(len);
    }
    hhat = take(len);
    alpha = take(len);
    ham.s = take(len);
    ham.dot = take(len);
    ham.nn = take(len);
    ham.sp = take(len);
    ham.sm = take(len);
    ghosts = take(6 * len);
    m_ghosts = take(6 * len);
    pad_in = take(b.pad);
    pad_left = take(b.pad);
    pad_right = take(b.pad);
    weno = take(3 * b.pad);
    for (int k = 0; k < 3; ++k) {
      beta_cur[k] = take(len);
      beta_next[k] = take(len);
    }
  }
};

using BlockScratch = BlockScratchT<double>;

/// The double scratch a float solver needs besides: the CFL bound (alpha
/// and its sum per node) is found in double from the double coefficients,
/// and a block's last RK stage is combined, bounded and projected in double
/// (`values`) before it is stored in float (stage_solver.cpp, finish_block).
struct WideScratch {
  std::vector<double> mem;
  double* sum = nullptr;
  double* alpha = nullptr;
  double* values = nullptr;
  HamiltonianScratch ham;
  static std::size_t padded(std::size_t k) { return (k + 7) / 8 * 8; }  // 64-byte arrays, as BlockScratchT
  static std::size_t doubles(const BlockPlan& b) { return 8 * padded(b.len) + 8; }
  explicit WideScratch(const BlockPlan& b) : mem(doubles(b), 0.0) {
    double* m = mem.data();
    while (reinterpret_cast<std::uintptr_t>(m) % 64 != 0) ++m;
    for (double** r : {&sum, &alpha, &values, &ham.s, &ham.dot, &ham.nn, &ham.sp, &ham.sm}) {
      *r = m;
      m += padded(b.len);
    }
  }
};

}  // namespace hjc::rt
