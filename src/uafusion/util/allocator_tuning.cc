#include "uafusion/util/allocator_tuning.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace uafusion {

namespace {

constexpr int kMmapThreshold = 32 << 20;  // glibc's maximum on 64-bit (HEAP_MAX_SIZE / 2)
constexpr int kTrimThreshold = 1 << 30;
std::atomic<bool> g_freed_memory_kept{false};

#if defined(__GLIBC__) && defined(__linux__)
#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23  // Linux 5.14's value, for older headers
#endif

// Asks for huge pages on [begin, end) rounded inward to 2 MiB, then maps every page of it in one
// call (rounded inward to the page size). False where the kernel cannot populate (before 5.14,
// or a sandbox that refuses the call).
bool PopulateSpan(uintptr_t begin, uintptr_t end) {
  constexpr uintptr_t kHuge = (2u << 20) - 1;
  const uintptr_t page = static_cast<uintptr_t>(sysconf(_SC_PAGESIZE)) - 1;
  const uintptr_t huge_begin = (begin + kHuge) & ~kHuge, huge_end = end & ~kHuge;
  if (huge_end > huge_begin)  // a hint: refused (THP off) it changes nothing
    madvise(reinterpret_cast<void*>(huge_begin), huge_end - huge_begin, MADV_HUGEPAGE);
  const uintptr_t page_begin = (begin + page) & ~page, page_end = end & ~page;
  return page_end <= page_begin || madvise(reinterpret_cast<void*>(page_begin),
                                           page_end - page_begin, MADV_POPULATE_WRITE) == 0;
}

// Allocates `bytes` from the heap in blocks below the mmap threshold, populates the spans they
// cover (adjacent blocks merged, so their huge pages are not cut at block edges), frees them.
// Returns the bytes populated: 0 where the kernel refused, less than asked where malloc ran out.
size_t PopulateHeapBlocks(size_t bytes) {
  constexpr size_t kBlock = kMmapThreshold / 2;  // from the heap, not a mapping of its own
  const size_t count = (bytes + kBlock - 1) / kBlock;
  // Reserved before the first block, so that no small allocation of theirs falls between two
  // blocks (it would cut the span, and keep the freed blocks from joining into one).
  std::vector<std::pair<uintptr_t, uintptr_t>> spans;
  std::vector<void*> blocks;
  spans.reserve(count);
  blocks.reserve(count);
  for (size_t k = 0; k < count; ++k) {
    void* p = std::malloc(kBlock);
    if (!p) break;
    blocks.push_back(p);
    spans.emplace_back(reinterpret_cast<uintptr_t>(p), reinterpret_cast<uintptr_t>(p) + kBlock);
  }
  std::sort(spans.begin(), spans.end());
  bool ok = true;
  for (size_t i = 0; i < spans.size() && ok;) {
    size_t j = i;
    // glibc's chunk header lies between adjacent blocks: 64 bytes of slack join them.
    while (j + 1 < spans.size() && spans[j + 1].first <= spans[j].second + 64) ++j;
    ok = PopulateSpan(spans[i].first, spans[j].second);
    i = j + 1;
  }
  for (void* p : blocks) std::free(p);
  return ok ? blocks.size() * kBlock : 0;
}
#endif

}  // namespace

bool KeepFreedMemoryForReuse() {
  const char* off = std::getenv("UAFUSION_DEFAULT_MALLOC");
  if (off && std::strcmp(off, "1") == 0) return false;
#if defined(__GLIBC__)
  const bool kept = mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 1 &&
                    mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1;
  if (kept) g_freed_memory_kept = true;
  return kept;
#else
  return false;
#endif
}

size_t PrefaultHeap(size_t bytes) {
#if defined(__GLIBC__) && defined(__linux__)
  const char* off = std::getenv("UAFUSION_NO_PREFAULT");
  if (!g_freed_memory_kept || (off && std::strcmp(off, "1") == 0)) return 0;
  static std::mutex mutex;
  static size_t prefaulted = 0;
  static bool refused = false;  // the kernel cannot populate: not asked again
  const std::lock_guard<std::mutex> lock(mutex);
  // Well under the trim threshold, or freeing it would hand it straight back.
  bytes = std::min(bytes, static_cast<size_t>(kTrimThreshold) / 4);
  if (refused || bytes <= prefaulted) return 0;
  // The whole size again, not the difference: the heap's free memory is where malloc will look,
  // and pages mapped before are not faulted twice.
  const size_t populated = PopulateHeapBlocks(bytes);
  if (populated == 0) refused = true;
  if (populated <= prefaulted) return 0;
  const size_t added = populated - prefaulted;
  prefaulted = populated;
  return added;
#else
  (void)bytes;
  return 0;
#endif
}

}  // namespace uafusion
