#pragma once
// Storage for the solver's value arrays.
//
// Every array starts on a 64-byte boundary (a cache line, one AVX-512
// vector): a block of a whole number of vectors (Air3D's 2,000 nodes) then
// starts on a line, and the kernels' full-width stores to it do not straddle
// two.
//
// Arrays of 2 MiB or more are mapped on their own, starting on a 2 MiB
// boundary, and marked for transparent huge pages (madvise MADV_HUGEPAGE;
// Linux's default THP setting, "madvise", honours exactly that). Each whole
// 2 MiB of the array is then one page instead of 512:
// - first touches fault once per 2 MiB instead of once per 4 KiB. On a
//   virtual machine a 4 KiB fault can cost 10 us (measured: 41 fresh
//   copies of an 816 KiB array took 85-104 ms, in huge pages 3 ms);
// - the 4-D solves' stencils, which reach +-3 layers of axis 0 (145 KiB
//   apart on the warehouse grid) in V and its Runge-Kutta buffers, miss
//   the TLB less.
// The tail past the last whole 2 MiB keeps small pages, so an array's
// resident size is what it holds. Where the kernel has no THP the advice is
// ignored and the arrays are plain pages. Values never depend on where the
// memory lies.

#include <cstddef>
#include <new>
#include <vector>

namespace hjc::rt {

inline constexpr std::size_t kCacheLine = 64;
inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

/// `bytes` of storage on a 64-byte boundary; from kHugePage on, mapped on
/// its own on a 2 MiB boundary with the huge-page advice. Throws
/// std::bad_alloc when the memory is not there.
void* allocate_value_storage(std::size_t bytes);
/// Frees storage from allocate_value_storage(bytes), with the same `bytes`.
void free_value_storage(void* p, std::size_t bytes) noexcept;

/// Before a first write of [p, p + bytes) (fresh memory from malloc, e.g. a
/// std::vector about to receive a copy): marks its whole 2 MiB pages for
/// huge pages and faults the range in with one call (MADV_POPULATE_WRITE,
/// Linux 5.14) instead of one trap per 4 KiB page. Advice only: where the
/// kernel does not support it, nothing happens.
void prepare_for_writing(void* p, std::size_t bytes) noexcept;

/// Gives the heap's free memory back to the system (glibc: malloc_trim).
/// hjc's CLI keeps freed blocks in the heap for reuse (cli/main.cpp), so a
/// large array freed mid-solve (a terminal read once, a stage value no later
/// stage reads) would stay resident; the solver and the driver call this
/// after they free one, so that the peak counts only what is held.
void release_free_memory() noexcept;

template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(allocate_value_storage(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { free_value_storage(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const noexcept {
    return true;
  }
};

/// A std::vector whose data() is 64-byte aligned (2 MiB aligned in huge
/// pages from kHugePage bytes on).
template <class T>
using AlignedVector = std::vector<T, CacheLineAllocator<T>>;

}  // namespace hjc::rt
