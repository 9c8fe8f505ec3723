#pragma once
// Internal: large solver arrays ask for transparent huge pages before they are first touched.
// Random access over hundreds of megabytes otherwise costs one page fault per 4 KB and many TLB
// misses, a sizeable part of a large solve (docs/method.md, "b-matching solver"). A no-op where
// the platform has no madvise(MADV_HUGEPAGE) or the kernel does not grant huge pages.
#include <cstddef>
#include <cstdint>
#include <vector>

#if __has_include(<sys/mman.h>)
#include <sys/mman.h>
#endif

namespace hexcycle::matching::detail {

// Advises huge pages on the 2 MB-aligned interior of [p, p + bytes). O(1).
inline void advise_huge_pages(const void* p, std::size_t bytes) {
#if defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  if (bytes < 2 * kHuge) return;
  const std::uintptr_t lo = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t hi = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // advice only: errors ignored
#else
  (void)p;
  (void)bytes;
#endif
}

// Reserves capacity n in the empty vector v and advises huge pages on it. O(1).
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
}

// v = n copies of value, in a fresh buffer advised for huge pages. O(n).
template <class T>
void assign_huge(std::vector<T>& v, std::size_t n, const T& value) {
  std::vector<T>().swap(v);
  reserve_huge(v, n);
  v.assign(n, value);
}

}  // namespace hexcycle::matching::detail
