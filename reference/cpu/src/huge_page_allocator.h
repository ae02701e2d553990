// The allocator of the CPU stages' frame-sized arrays (grid positions, normals, parameters and
// colours: tens of MB a frame). A block of 2 MiB or more is 2 MiB aligned and advised to
// transparent huge pages, so its first touch faults 2 MiB in at a time instead of 4 KiB: 70 MB
// zeroed took 160-350 ms in 4 KiB pages and 5 ms in huge pages on the 2-core development
// machine (a VM, THP "madvise"), one thread, and the 4 KiB faults did not scale with threads.
// The pages are the allocator's only difference from std::allocator: no value changes.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace reyes::detail {

constexpr size_t kHugePageBytes = size_t(2) << 20;

template <typename T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(size_t n) {
    if (n > size_t(-1) / 2 / sizeof(T)) throw std::bad_array_new_length();
    const size_t bytes = n * sizeof(T);
    void* p = nullptr;
    if (bytes >= kHugePageBytes) {
      const size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
      p = std::aligned_alloc(kHugePageBytes, rounded);
#if defined(MADV_HUGEPAGE)
      // Advice only: where the kernel declines, the block keeps 4 KiB pages.
      if (p) madvise(p, rounded, MADV_HUGEPAGE);
#endif
    } else {
      p = std::malloc(bytes > 0 ? bytes : 1);
    }
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t) noexcept {
    std::free(p);
  }
};

template <typename T, typename U>
bool operator==(const HugePageAllocator<T>&, const HugePageAllocator<U>&) noexcept {
  return true;
}
template <typename T, typename U>
bool operator!=(const HugePageAllocator<T>&, const HugePageAllocator<U>&) noexcept {
  return false;
}

// A frame-sized array of the CPU stages.
template <typename T>
using FrameArray = std::vector<T, HugePageAllocator<T>>;

}  // namespace reyes::detail
