#include "uafusion/util/allocator_tuning.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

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
