#include "idprtl/allocator.h"

#include <cstdint>
#include <cstdlib>  // first: defines __GLIBC__ on glibc

#if defined(__GLIBC__) && defined(__linux__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace idprtl {

bool TuneProcessAllocator() {
#if defined(__GLIBC__) && defined(__linux__)
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  constexpr std::size_t kHugePage = 2 * kMiB;
  // A fixed mmap threshold at glibc's largest (this also turns the adaptive one off) and a
  // trim threshold far above it: blocks below 32 MiB come from the heap and stay there when
  // freed.
  if (mallopt(M_MMAP_THRESHOLD, static_cast<int>(32 * kMiB)) != 1) return false;
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(512 * kMiB));
  // Grow the heap by 64 MiB at once (top pad) and mark that space for huge pages; nothing is
  // touched, so it costs no memory until it is used.
  mallopt(M_TOP_PAD, static_cast<int>(64 * kMiB));
  void* block = std::malloc(kMiB);
  void* const top = sbrk(0);
  mallopt(M_TOP_PAD, static_cast<int>(128 * 1024));  // glibc's default again
  if (block == nullptr || top == reinterpret_cast<void*>(-1)) {
    std::free(block);
    return true;
  }
  const std::uintptr_t first = reinterpret_cast<std::uintptr_t>(block);
  const std::uintptr_t last = reinterpret_cast<std::uintptr_t>(top);
  const std::uintptr_t begin = (first + kHugePage - 1) / kHugePage * kHugePage;
  const std::uintptr_t end = last / kHugePage * kHugePage;
  if (last > first && end > begin && last - first <= 256 * kMiB)
    madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  std::free(block);
  return true;
#else
  return false;
#endif
}

}  // namespace idprtl
