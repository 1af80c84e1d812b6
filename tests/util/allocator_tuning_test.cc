#include "uafusion/util/allocator_tuning.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <sys/resource.h>

// A sanitizer brings its own allocator, which takes no mallopt.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UAFUSION_SANITIZED_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define UAFUSION_SANITIZED_ALLOCATOR 1
#endif
#endif

namespace uafusion {
namespace {

long MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// First in the file: a run of the whole binary reaches it before any test keeps freed memory.
TEST(AllocatorTuning, PrefaultHeapDoesNothingWhereFreedMemoryIsNotKept) {
  setenv("UAFUSION_DEFAULT_MALLOC", "1", 1);
  EXPECT_FALSE(KeepFreedMemoryForReuse());
  unsetenv("UAFUSION_DEFAULT_MALLOC");
  EXPECT_EQ(PrefaultHeap(8u << 20), 0u);  // glibc would trim it straight back
}

TEST(AllocatorTuning, PrefaultHeapIsOffWhenToldSo) {
#if defined(UAFUSION_SANITIZED_ALLOCATOR)
  GTEST_SKIP() << "a sanitizer's allocator takes no mallopt";
#elif defined(__GLIBC__) && defined(__linux__)
  ASSERT_TRUE(KeepFreedMemoryForReuse());
  setenv("UAFUSION_NO_PREFAULT", "1", 1);
  EXPECT_EQ(PrefaultHeap(8u << 20), 0u);
  unsetenv("UAFUSION_NO_PREFAULT");
#endif
}

TEST(AllocatorTuning, PrefaultedHeapMemoryIsReusedWithoutPageFaults) {
#if defined(UAFUSION_SANITIZED_ALLOCATOR)
  GTEST_SKIP() << "a sanitizer's allocator takes no mallopt";
#elif defined(__GLIBC__) && defined(__linux__)
  ASSERT_TRUE(KeepFreedMemoryForReuse());
  const size_t bytes = 64u << 20;
  const size_t added = PrefaultHeap(bytes);
  if (added == 0) GTEST_SKIP() << "this kernel cannot populate memory (MADV_POPULATE_WRITE)";
  EXPECT_EQ(added, bytes);
  EXPECT_EQ(PrefaultHeap(bytes / 2), 0u);  // prefaulted already
  // A 24 MiB block (a pyramid's share) written in full: 6,144 pages, each a fault on fresh
  // memory, and none here.
  const size_t block = 24u << 20;
  const long faults = MinorFaults();
  auto* p = static_cast<unsigned char*>(std::malloc(block));
  ASSERT_NE(p, nullptr);
  std::memset(p, 7, block);
  const long used = MinorFaults() - faults;
  EXPECT_EQ(p[block - 1], 7);
  std::free(p);
  EXPECT_LT(used, 64) << "minor page faults writing a block of prefaulted heap";
  // Growing it prefaults the rest.
  EXPECT_EQ(PrefaultHeap(bytes + (16u << 20)), 16u << 20);
#endif
}

TEST(AllocatorTuning, LargeBlocksComeFromTheHeapUnlessToldNotTo) {
  setenv("UAFUSION_DEFAULT_MALLOC", "1", 1);
  EXPECT_FALSE(KeepFreedMemoryForReuse());
  unsetenv("UAFUSION_DEFAULT_MALLOC");
#if defined(UAFUSION_SANITIZED_ALLOCATOR)
  GTEST_SKIP() << "a sanitizer's allocator takes no mallopt";
#elif defined(__GLIBC__)
  ASSERT_TRUE(KeepFreedMemoryForReuse());
  // An 8 MiB block (an image pyramid's level) is no fresh mapping any more: it comes from the
  // heap, where freeing it leaves it for the next pair.
  const size_t mapped = mallinfo2().hblkhd;
  void* p = std::malloc(8 << 20);
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, 8 << 20);
  EXPECT_EQ(mallinfo2().hblkhd, mapped);
  std::free(p);
  EXPECT_GE(mallinfo2().fordblks, static_cast<size_t>(8 << 20));  // kept, free, in the heap
#endif
}

}  // namespace
}  // namespace uafusion
