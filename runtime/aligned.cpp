#include "runtime/aligned.hpp"

#include <cstdint>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace hjc::rt {

namespace {

#if defined(__linux__)
// Not in every libc's headers yet (Linux 5.14); madvise answers EINVAL where
// the kernel lacks it, which prepare_for_writing ignores.
#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23
#endif

std::size_t page_size() {
  static const std::size_t size = [] {
    const long s = sysconf(_SC_PAGESIZE);
    return s > 0 ? static_cast<std::size_t>(s) : std::size_t{4096};
  }();
  return size;
}

std::uintptr_t round_up(std::uintptr_t x, std::size_t to) { return (x + to - 1) / to * to; }
std::uintptr_t round_down(std::uintptr_t x, std::size_t to) { return x / to * to; }
#endif

}  // namespace

void* allocate_value_storage(std::size_t bytes) {
#if defined(__linux__)
  if (bytes >= kHugePage) {
    // map a huge page more than needed, then give back the parts before the
    // first 2 MiB boundary and after the (page-rounded) end
    if (bytes > static_cast<std::size_t>(-1) / 2) throw std::bad_alloc();  // no address space is that large
    const std::size_t length = round_up(bytes, page_size());
    void* raw = mmap(nullptr, length + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const auto base = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t start = round_up(base, kHugePage);
    if (start > base) munmap(raw, start - base);
    const std::uintptr_t tail = start + length, end = base + length + kHugePage;
    if (end > tail) munmap(reinterpret_cast<void*>(tail), end - tail);
    madvise(reinterpret_cast<void*>(start), length, MADV_HUGEPAGE);  // advice: ignored without THP
    return reinterpret_cast<void*>(start);
  }
#endif
  return ::operator new(bytes, std::align_val_t{kCacheLine});
}

void free_value_storage(void* p, std::size_t bytes) noexcept {
  if (p == nullptr) return;
#if defined(__linux__)
  if (bytes >= kHugePage) {
    munmap(p, round_up(bytes, page_size()));
    return;
  }
#endif
  ::operator delete(p, std::align_val_t{kCacheLine});
}

void prepare_for_writing(void* p, std::size_t bytes) noexcept {
#if defined(__linux__)
  const auto begin = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t end = begin + bytes;
  const std::uintptr_t huge_begin = round_up(begin, kHugePage), huge_end = round_down(end, kHugePage);
  if (huge_end > huge_begin)
    madvise(reinterpret_cast<void*>(huge_begin), huge_end - huge_begin, MADV_HUGEPAGE);
  const std::uintptr_t page_begin = round_up(begin, page_size()), page_end = round_down(end, page_size());
  if (page_end > page_begin) madvise(reinterpret_cast<void*>(page_begin), page_end - page_begin, MADV_POPULATE_WRITE);
#else
  (void)p;
  (void)bytes;
#endif
}

void release_free_memory() noexcept {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace hjc::rt
