// TuneProcessAllocator (allocator.h): what it promises, observed through glibc's own
// accounting and the process's page-fault counter (no timing). Each test runs in its own
// process (gtest_discover_tests), so the allocator starts from glibc's defaults.

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include "idprtl/allocator.h"
#include "idprtl/bmc.h"
#include "idprtl/spec.h"
#include "test_util.h"

#if defined(__SANITIZE_ADDRESS__)
#define IDPRTL_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || \
    __has_feature(thread_sanitizer)
#define IDPRTL_SANITIZER_ALLOCATOR 1
#endif
#endif

#if defined(__GLIBC__) && defined(__linux__) && !defined(IDPRTL_SANITIZER_ALLOCATOR)
#define IDPRTL_GLIBC_ALLOCATOR 1
#include <malloc.h>
#include <sys/resource.h>
#endif

namespace idprtl {
namespace {

#ifdef IDPRTL_GLIBC_ALLOCATOR

long MinorFaults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

// The size of one of a Z3 context's two big tables.
constexpr std::size_t kTableBytes = 8523776;

TEST(TuneProcessAllocator, LargeBlocksComeFromTheHeapAndStayThereWhenFreed) {
  ASSERT_TRUE(TuneProcessAllocator());
  const struct mallinfo2 before = mallinfo2();
  std::vector<void*> blocks;
  for (int i = 0; i < 2; ++i) {
    void* p = std::malloc(kTableBytes);
    ASSERT_NE(p, nullptr);
    std::memset(p, 1, kTableBytes);
    blocks.push_back(p);
  }
  const struct mallinfo2 allocated = mallinfo2();
  EXPECT_EQ(allocated.hblkhd, before.hblkhd) << "served by mmap instead of the heap";
  for (void* p : blocks) std::free(p);
  const struct mallinfo2 freed = mallinfo2();
  EXPECT_EQ(freed.arena, allocated.arena) << "freed memory was returned to the system";
  // The same blocks again: no new pages to fault in.
  const long faults = MinorFaults();
  for (int i = 0; i < 2; ++i) {
    void* p = std::malloc(kTableBytes);
    ASSERT_NE(p, nullptr);
    std::memset(p, 2, kTableBytes);
    blocks[i] = p;
  }
  EXPECT_LT(MinorFaults() - faults, 64);
  for (void* p : blocks) std::free(p);
}

TEST(TuneProcessAllocator, LaterPlannersDoNotFaultInZ3sTablesAgain) {
  ASSERT_TRUE(TuneProcessAllocator());
  const Problem problem = LoadSpec(testing::SourcePath("specs/examples/reach_avoid.yaml"));
  std::vector<long> faults;
  for (int round = 0; round < 4; ++round) {
    const long start = MinorFaults();
    {
      DiscretePlanner planner(problem);
      ASSERT_TRUE(planner.Next().has_path());
    }
    faults.push_back(MinorFaults() - start);
  }
  // The context's tables alone are 2 x 8.5 MB = 4,162 pages of 4 KiB; the first round
  // faults them in (or fewer huge pages), later rounds reuse the heap.
  for (int round = 1; round < 4; ++round)
    EXPECT_LT(faults[round], 1000) << "round " << round << " faulted " << faults[round]
                                   << " pages (first round: " << faults[0] << ")";
}

TEST(TuneProcessAllocator, CanBeCalledAgain) {
  EXPECT_TRUE(TuneProcessAllocator());
  EXPECT_TRUE(TuneProcessAllocator());
  void* p = std::malloc(kTableBytes);
  ASSERT_NE(p, nullptr);
  std::free(p);
}

#else

// Without glibc's allocator (another C library, or AddressSanitizer's allocator, whose
// mallopt() accepts nothing) the settings do not apply and the call says so.
TEST(TuneProcessAllocator, ReportsThatItDoesNotApply) { EXPECT_FALSE(TuneProcessAllocator()); }

#endif

}  // namespace
}  // namespace idprtl
