#pragma once
// Storage that starts on a 64-byte boundary (a cache line, one AVX-512
// vector), for the solver's value arrays: a block of a whole number of
// vectors (Air3D's 2,000 nodes) then starts on a line, and the kernels'
// full-width stores to it do not straddle two.

#include <cstddef>
#include <new>
#include <vector>

namespace hjc::rt {

inline constexpr std::size_t kCacheLine = 64;

template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{kCacheLine}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{kCacheLine}); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const noexcept {
    return true;
  }
};

/// A std::vector whose data() is 64-byte aligned.
template <class T>
using AlignedVector = std::vector<T, CacheLineAllocator<T>>;

}  // namespace hjc::rt
