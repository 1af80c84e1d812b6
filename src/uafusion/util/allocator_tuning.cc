#include "uafusion/util/allocator_tuning.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>
#include <utility>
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

using Span = std::pair<uintptr_t, uintptr_t>;
std::atomic<unsigned char> g_read_sink{0};  // PopulateSpan's reads end here

// Maps every page of [begin, end) (rounded inward to the page size) in one call, and with `read`
// then reads a byte of each page. No huge pages are asked for: on a VM whose balloon reports free
// memory to the host (virtio's free page reporting, which works on 2 MiB blocks), a fresh huge
// page is memory the host must back anew, and populating 80 MiB of them took 157-315 ms in 4 of 5
// runs against 30-50 ms in 4 KiB pages (docs/results.md). The reads are for a hypervisor that
// keeps page tables of its own (shadow paging) and fills them only on a user-mode access: on such
// a VM a page written after MADV_POPULATE_WRITE still took 4.7 us, against 0.02 us after one read
// (bench/page_touch_bench). They pay off only off the caller's thread: on it, they cost what the
// caller's own first touches would, and for every page of the span, used or not. The loads are
// atomic and their values dropped, so other threads may be writing the same pages meanwhile.
// False where the kernel cannot populate (before 5.14, or a sandbox that refuses the call).
bool PopulateSpan(const Span& span, bool read) {
  const uintptr_t page = static_cast<uintptr_t>(sysconf(_SC_PAGESIZE));
  const uintptr_t begin = (span.first + page - 1) & ~(page - 1), end = span.second & ~(page - 1);
  if (end <= begin) return true;
  if (madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE) != 0) return false;
  if (!read) return true;
  unsigned char any = 0;
  for (uintptr_t a = begin; a < end; a += page)
    any |= __atomic_load_n(reinterpret_cast<const unsigned char*>(a), __ATOMIC_RELAXED);
  g_read_sink.fetch_or(any, std::memory_order_relaxed);  // keeps the loads
  return true;
}

bool PopulateSpans(const std::vector<Span>& spans, bool read) {
  for (const Span& span : spans)
    if (!PopulateSpan(span, read)) return false;
  return true;
}

// Allocates `bytes` from the calling thread's heap in blocks below the mmap threshold, frees them
// (the trim threshold keeps them in the heap), and returns the spans they covered, adjacent blocks
// merged. *reserved: the bytes allocated (less than asked where malloc ran out). Populating the
// spans afterwards is safe while other allocations reuse them: MADV_POPULATE_WRITE maps pages
// without writing to them.
std::vector<Span> ReserveHeapSpans(size_t bytes, size_t* reserved, std::vector<void*>* held) {
  constexpr size_t kBlock = kMmapThreshold / 2;  // from the heap, not a mapping of its own
  const size_t count = (bytes + kBlock - 1) / kBlock;
  // Reserved before the first block, so that no small allocation of theirs falls between two
  // blocks (it would cut the span, and keep the freed blocks from joining into one).
  std::vector<Span> blocks, spans;
  blocks.reserve(count);
  for (size_t k = 0; k < count; ++k) {
    void* p = std::malloc(kBlock);
    if (!p) break;
    blocks.emplace_back(reinterpret_cast<uintptr_t>(p), reinterpret_cast<uintptr_t>(p) + kBlock);
  }
  *reserved = blocks.size() * kBlock;
  for (const Span& b : blocks) {
    if (held)
      held->push_back(reinterpret_cast<void*>(b.first));
    else
      std::free(reinterpret_cast<void*>(b.first));
  }
  std::sort(blocks.begin(), blocks.end());
  for (const Span& b : blocks) {
    // glibc's chunk header lies between adjacent blocks: 64 bytes of slack join them.
    if (!spans.empty() && b.first <= spans.back().second + 64)
      spans.back().second = b.second;
    else
      spans.push_back(b);
  }
  return spans;
}

// What PrefaultHeap and StartPrefaultHeap share. `pending` populates on a thread of its own and
// never takes `mutex`: whoever joins it (under `mutex`) reads `pending_failed`.
struct PrefaultState {
  std::mutex mutex;
  size_t prefaulted = 0;
  bool refused = false;  // the kernel cannot populate: not asked again
  std::thread pending;
  bool pending_failed = false;
  std::vector<void*> held;  // StartHeldPrefaultHeap's blocks, until ReleaseHeldPrefault
  ~PrefaultState() { JoinPending(); }
  void ReleaseHeld() {
    for (void* p : held) std::free(p);
    held.clear();
  }
  void JoinPending() {
    if (!pending.joinable()) return;
    pending.join();
    if (pending_failed) {
      refused = true;
      prefaulted = 0;
    }
  }
};

PrefaultState& State() {
  static PrefaultState state;
  return state;
}

// With state.mutex held: returns 0 where a pending mapping covers `bytes`; else waits for it,
// then reserves the spans of a prefault of `bytes`, counts them as prefaulted, and returns the
// bytes that adds (0, *spans empty: nothing to do). The whole size again, not the difference: the
// heap's free memory is where malloc will look, and pages mapped before are not faulted twice.
size_t ReservePrefault(PrefaultState& state, size_t bytes, std::vector<Span>* spans, bool hold) {
  // Well under the trim threshold, or freeing it would hand it straight back.
  bytes = std::min(bytes, static_cast<size_t>(kTrimThreshold) / 4);
  // A mapping under way that covers the request serves it as it goes: malloc hands out the span
  // from its start, where the mapping began, and a page either thread touches first is mapped
  // for both.
  if (state.pending.joinable() && bytes <= state.prefaulted) return 0;
  state.JoinPending();
  const char* off = std::getenv("UAFUSION_NO_PREFAULT");
  if (!g_freed_memory_kept || (off && std::strcmp(off, "1") == 0) || state.refused) return 0;
  if (bytes <= state.prefaulted) return 0;
  size_t reserved = 0;
  *spans = ReserveHeapSpans(bytes, &reserved, hold ? &state.held : nullptr);
  if (reserved <= state.prefaulted) {
    spans->clear();
    return 0;
  }
  const size_t added = reserved - state.prefaulted;
  state.prefaulted = reserved;
  return added;
}
#endif

// PrefaultHeap (mapped here) and StartPrefaultHeap (mapped on a thread of its own).
size_t Prefault(size_t bytes, bool background, bool hold) {
#if defined(__GLIBC__) && defined(__linux__)
  PrefaultState& state = State();
  const std::lock_guard<std::mutex> lock(state.mutex);
  std::vector<Span> spans;
  const size_t added = ReservePrefault(state, bytes, &spans, hold);
  if (added == 0) return 0;
  if (background) {
    // Counted as prefaulted already: JoinPending takes it back if the kernel refuses.
    state.pending_failed = false;
    state.pending = std::thread([&state, spans = std::move(spans)] {
      state.pending_failed = !PopulateSpans(spans, /*read=*/true);
    });
    return added;
  }
  if (PopulateSpans(spans, /*read=*/false)) return added;
  state.refused = true;
  state.prefaulted = 0;
  return 0;
#else
  (void)bytes;
  (void)background;
  (void)hold;
  return 0;
#endif
}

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

size_t PrefaultHeap(size_t bytes) { return Prefault(bytes, /*background=*/false, /*hold=*/false); }

size_t StartPrefaultHeap(size_t bytes) {
  return Prefault(bytes, /*background=*/true, /*hold=*/false);
}

size_t StartHeldPrefaultHeap(size_t bytes) {
  return Prefault(bytes, /*background=*/true, /*hold=*/true);
}

void ReleaseHeldPrefault() {
#if defined(__GLIBC__) && defined(__linux__)
  PrefaultState& state = State();
  const std::lock_guard<std::mutex> lock(state.mutex);
  state.ReleaseHeld();
#endif
}

void FinishPrefault() {
#if defined(__GLIBC__) && defined(__linux__)
  PrefaultState& state = State();
  const std::lock_guard<std::mutex> lock(state.mutex);
  state.JoinPending();
#endif
}

}  // namespace uafusion
