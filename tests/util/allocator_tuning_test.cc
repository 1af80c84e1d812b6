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
  EXPECT_EQ(StartPrefaultHeap(8u << 20), 0u);
}

TEST(AllocatorTuning, PrefaultHeapIsOffWhenToldSo) {
#if defined(UAFUSION_SANITIZED_ALLOCATOR)
  GTEST_SKIP() << "a sanitizer's allocator takes no mallopt";
#elif defined(__GLIBC__) && defined(__linux__)
  ASSERT_TRUE(KeepFreedMemoryForReuse());
  setenv("UAFUSION_NO_PREFAULT", "1", 1);
  EXPECT_EQ(PrefaultHeap(8u << 20), 0u);
  EXPECT_EQ(StartPrefaultHeap(8u << 20), 0u);
  unsetenv("UAFUSION_NO_PREFAULT");
#endif
}

// Page faults while writing `bytes` of a fresh malloc block in full.
[[maybe_unused]] long FaultsWriting(size_t bytes) {  // unused where a sanitizer skips
  const long faults = MinorFaults();
  auto* p = static_cast<unsigned char*>(std::malloc(bytes));
  if (!p) return -1;
  std::memset(p, 7, bytes);
  // The block escapes and the writes are done here: else the compiler may drop the malloc and the
  // memset it sees unused (it did: 1 fault for 40 MiB), and the test could not fail.
  asm volatile("" : : "r"(p) : "memory");
  const long used = MinorFaults() - faults;
  const bool written = p[bytes - 1] == 7;
  std::free(p);
  return written ? used : -1;
}

// Faults writing a 24 MiB block (a pyramid's share), which should come from the prefaulted heap,
// and a 40 MiB one (above the mmap threshold, a fresh mapping), the control: 10,240 pages of 4 KiB,
// which this VM's kernel faults in 4,095 faults (it maps a few pages a fault).
struct WriteFaults {
  long prefaulted = FaultsWriting(24u << 20);
  long fresh = FaultsWriting(40u << 20);
};

[[maybe_unused]] void ExpectFewFaults(const WriteFaults& f, const char* what) {
  ASSERT_GE(f.prefaulted, 0);
  ASSERT_GE(f.fresh, 0);
  EXPECT_LT(f.prefaulted, 64) << "page faults writing 24 MiB of " << what;
  if (f.fresh > 640) {  // huge pages everywhere (THP "always") fault little even unprefaulted
    EXPECT_LT(f.prefaulted * 10, f.fresh) << "against " << f.fresh << " on fresh memory";
  }
}

// Each test runs in a process of its own under ctest; run in one process (the binary alone, or
// --gtest_repeat) an earlier prefault skips this one.
TEST(AllocatorTuning, PrefaultedHeapMemoryIsReusedWithoutPageFaults) {
#if defined(UAFUSION_SANITIZED_ALLOCATOR)
  GTEST_SKIP() << "a sanitizer's allocator takes no mallopt";
#elif defined(__GLIBC__) && defined(__linux__)
  ASSERT_TRUE(KeepFreedMemoryForReuse());
  const size_t bytes = 64u << 20;
  const size_t added = PrefaultHeap(bytes);
  if (added == 0)
    GTEST_SKIP() << "nothing prefaulted: this kernel cannot populate memory "
                    "(MADV_POPULATE_WRITE), or this process prefaulted before";
  EXPECT_EQ(added, bytes);
  EXPECT_EQ(PrefaultHeap(bytes / 2), 0u);  // prefaulted already
  ExpectFewFaults(WriteFaults{}, "prefaulted heap");
  // Growing it prefaults the rest; the size is capped at 256 MiB.
  EXPECT_EQ(PrefaultHeap(bytes + (16u << 20)), 16u << 20);
  EXPECT_LE(PrefaultHeap(size_t{8} << 30), (size_t{256} << 20) - bytes - (16u << 20));
#endif
}

// The same with the mapping on another thread, as `pose` starts it before loading its model: the
// blocks still come from this thread's heap, and a prefault it covers does not wait for it.
TEST(AllocatorTuning, PrefaultStartedOnAnotherThreadIsReusedWithoutPageFaults) {
#if defined(UAFUSION_SANITIZED_ALLOCATOR)
  GTEST_SKIP() << "a sanitizer's allocator takes no mallopt";
#elif defined(__GLIBC__) && defined(__linux__)
  ASSERT_TRUE(KeepFreedMemoryForReuse());
  const size_t bytes = 64u << 20;
  const size_t started = StartPrefaultHeap(bytes);
  if (started == 0) GTEST_SKIP() << "nothing prefaulted: this process prefaulted before";
  EXPECT_EQ(started, bytes);
  EXPECT_EQ(StartPrefaultHeap(bytes), 0u);  // started already: nothing more to map
  EXPECT_EQ(PrefaultHeap(bytes / 2), 0u);   // the mapping under way covers it: no wait
  FinishPrefault();
  const WriteFaults faults;  // measured before the growth below maps everything anyway
  // Growing it maps the rest, and says whether the kernel took the background mapping: after a
  // refusal nothing is counted as prefaulted, and nothing is ever added again.
  if (PrefaultHeap(bytes + (16u << 20)) != 16u << 20)
    GTEST_SKIP() << "this kernel cannot populate memory (MADV_POPULATE_WRITE)";
  ExpectFewFaults(faults, "heap prefaulted on another thread");
#endif
}

// A held span stays out of malloc's reach until ReleaseHeldPrefault: a 24 MiB block written
// meanwhile is fresh memory, and one written after the release is the prefaulted span.
TEST(AllocatorTuning, HeldPrefaultKeepsItsSpanUntilReleased) {
#if defined(UAFUSION_SANITIZED_ALLOCATOR)
  GTEST_SKIP() << "a sanitizer's allocator takes no mallopt";
#elif defined(__GLIBC__) && defined(__linux__)
  ASSERT_TRUE(KeepFreedMemoryForReuse());
  const size_t bytes = 48u << 20, block = 24u << 20;
  const size_t started = StartHeldPrefaultHeap(bytes);
  if (started == 0) GTEST_SKIP() << "nothing prefaulted: this process prefaulted before";
  EXPECT_EQ(started, bytes);
  FinishPrefault();
  const auto write = [](unsigned char* p, size_t n) {
    const long faults = MinorFaults();
    std::memset(p, 7, n);
    asm volatile("" : : "r"(p) : "memory");
    return MinorFaults() - faults;
  };
  auto* while_held = static_cast<unsigned char*>(std::malloc(block));
  ASSERT_NE(while_held, nullptr);
  const long held_faults = write(while_held, block);  // kept allocated: not reused below
  EXPECT_EQ(StartPrefaultHeap(bytes), 0u);            // covered already: nothing more to map
  ReleaseHeldPrefault();
  auto* after = static_cast<unsigned char*>(std::malloc(block));
  ASSERT_NE(after, nullptr);
  const long after_faults = write(after, block);
  std::free(after);
  std::free(while_held);
  if (PrefaultHeap(bytes + (16u << 20)) != 16u << 20)
    GTEST_SKIP() << "this kernel cannot populate memory (MADV_POPULATE_WRITE)";
  EXPECT_LT(after_faults, 64) << "page faults writing 24 MiB of the released span";
  if (held_faults > 640) {  // huge pages everywhere (THP "always") fault little even unprefaulted
    EXPECT_LT(after_faults * 10, held_faults) << "against " << held_faults << " while held";
  }
  RecordProperty("faults_while_held", static_cast<int>(held_faults));
  RecordProperty("faults_after", static_cast<int>(after_faults));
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
