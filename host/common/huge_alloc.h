// An allocator for the large per-pass arrays (bucketed rays, cell tables, scratch): blocks of
// 4 MiB and more are 2 MiB-aligned and advised to use transparent huge pages. On this project's
// VMs first-touch page faults cost ~3.5 s per GiB with 4 KiB pages and ~0.9 s with huge pages
// (../shared/NOTES.md), which dominated bucket building.
#pragma once
#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>

namespace tpde {

template <class T>
struct HugeAlloc {
  using value_type = T;
  static constexpr size_t kHuge = size_t(4) << 20, kAlign = size_t(2) << 20;
  HugeAlloc() = default;
  template <class U>
  HugeAlloc(const HugeAlloc<U>&) {}
  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHuge) return static_cast<T*>(::operator new(bytes));
    const size_t len = (bytes + kAlign - 1) / kAlign * kAlign;
    void* p = std::aligned_alloc(kAlign, len);
    if (!p) throw std::bad_alloc();
    madvise(p, len, MADV_HUGEPAGE);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kHuge)
      ::operator delete(p);
    else
      std::free(p);
  }
  template <class U>
  bool operator==(const HugeAlloc<U>&) const { return true; }
};

}  // namespace tpde
