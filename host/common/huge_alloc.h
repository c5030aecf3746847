// An allocator for the large per-pass arrays (segments, bucketed rays, cell tables, scratch):
// blocks of 4 MiB and more are mapped directly (mmap), 2 MiB-aligned, and their whole 2 MiB
// chunks are advised to use transparent huge pages. On this project's VMs first-touch page
// faults cost ~3.5 s per GiB with 4 KiB pages and ~0.9 s with huge pages (../shared/NOTES.md),
// which dominated bucket building. Mapping them directly also returns them to the system when
// freed (malloc may keep freed blocks below its 32 MiB threshold), so the memory a run holds is
// what it uses: --memory's accounting (solve/memory_plan.h) relies on it. Only the whole chunks
// are advised, so that a block's last, partial chunk costs only the pages it touches.
// resize() default-initializes (no zeroing): these arrays are always written before they are read,
// and zeroing fresh pages in the resizing thread would make the first touch of a pass's arrays
// serial (and write every page twice, after the kernel's own zeroing).
#pragma once
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>
#include <vector>

namespace tpde {

template <class T>
struct HugeAlloc {
  using value_type = T;
  static constexpr size_t kHuge = size_t(4) << 20, kAlign = size_t(2) << 20;
  HugeAlloc() = default;
  template <class U>
  HugeAlloc(const HugeAlloc<U>&) {}
  T* allocate(size_t n) {
    if (n > SIZE_MAX / sizeof(T)) throw std::bad_alloc();
    const size_t bytes = n * sizeof(T);
    if (bytes < kHuge) return static_cast<T*>(::operator new(bytes));
    const size_t len = mapped_length(bytes);
    // Map one chunk more than needed, then unmap the slack on both sides of the aligned block.
    void* raw = mmap(nullptr, len + kAlign, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const uintptr_t base = reinterpret_cast<uintptr_t>(raw);
    const uintptr_t aligned = (base + kAlign - 1) / kAlign * kAlign;
    if (aligned > base) munmap(raw, aligned - base);
    if (base + kAlign > aligned) munmap(reinterpret_cast<void*>(aligned + len), base + kAlign - aligned);
    const size_t whole = bytes / kAlign * kAlign;
    if (whole > 0) madvise(reinterpret_cast<void*>(aligned), whole, MADV_HUGEPAGE);
    return reinterpret_cast<T*>(aligned);
  }
  void deallocate(T* p, size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHuge)
      ::operator delete(p);
    else
      munmap(p, mapped_length(bytes));
  }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
  template <class U>
  bool operator==(const HugeAlloc<U>&) const {
    return true;
  }

 private:
  static size_t mapped_length(size_t bytes) { return (bytes + 4095) / 4096 * 4096; }
};

// For a std::vector's storage of `bytes` at p: its whole 2 MiB chunks advised to use transparent
// huge pages, so that constructing the elements (value-initialising them, in one thread) faults
// 2 MiB at a time. For the large arrays whose type is a plain std::vector.
inline void advise_huge_pages(void* p, size_t bytes) {
  constexpr uintptr_t kChunk = uintptr_t(2) << 20;
  const uintptr_t lo = (reinterpret_cast<uintptr_t>(p) + kChunk - 1) / kChunk * kChunk;
  const uintptr_t hi = (reinterpret_cast<uintptr_t>(p) + bytes) / kChunk * kChunk;
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
}

// v.assign(n, value), its storage advised first when it must grow.
template <class T>
void assign_huge(std::vector<T>& v, size_t n, const T& value = T()) {
  if (n > v.capacity()) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.assign(n, value);
}

}  // namespace tpde
