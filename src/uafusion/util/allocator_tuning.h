// Keeps the memory a process frees for its next allocation. Every pair allocates and frees tens of
// MB (SIFT's image pyramid, the BA problem); glibc hands each block above its mmap threshold back
// to the kernel, and the next pair faults it in again page by page. On a virtual machine the page
// faults are most of SIFT's time: on this project's 2-core VM a 640x480 image takes ~30 ms to
// detect with the memory kept and ~80 ms without (bench/allocator_bench.sh measures eval both
// ways). For programs that own their process (the CLI): a library should not retune its host's
// allocator, so the Python module calls it only when the script asks (keep_freed_memory()).
#pragma once

#include <cstddef>

namespace uafusion {

// mallopt: blocks up to 32 MiB (glibc's largest mmap threshold) come from the heap, and freed
// heap memory is trimmed back to the kernel only above 1 GiB. Returns false where glibc refused
// (or another C library is in use); the process then runs as before. The environment variable
// UAFUSION_DEFAULT_MALLOC=1 leaves the allocator alone (for measuring the difference).
bool KeepFreedMemoryForReuse();

// The first pair of a process still touches every page of its pyramid for the first time, one
// fault at a time (on this VM ~7 us a 4 KiB page, and more for the hypervisor's own page tables,
// which the guest counts as user time: the first 640x480 SIFT took 186 ms against 30 ms later).
// This grows the heap by `bytes` in one step instead: the span is populated in one call
// (MADV_POPULATE_WRITE, Linux 5.14), in 4 KiB pages (no huge pages: see the .cc), then freed, so
// the next allocations reuse memory that is mapped already. Only in a process whose freed memory
// stays in the heap (after KeepFreedMemoryForReuse succeeded: else glibc would trim it straight
// back), only the part above what earlier calls prefaulted, and at most 256 MiB (a quarter of the
// trim threshold). It serves the allocations of the calling thread's heap, the main one in the
// CLI: what other threads allocate (OpenCV's workers build SIFT's difference-of-Gaussian images)
// still faults as before, and so does a block above the mmap threshold (a doubled image over 2
// megapixels). Returns the bytes newly prefaulted (a multiple of 16 MiB); 0 where nothing was
// done, and after a kernel refused once, always. A request that a StartPrefaultHeap still running
// covers returns 0 at once: its pages are mapped as the caller goes (it mapped the span's start
// first, where malloc hands it out from). A larger one waits for it. Thread-safe. The environment
// variable UAFUSION_NO_PREFAULT=1 turns it off (for measuring the difference in one build).
size_t PrefaultHeap(size_t bytes);

// PrefaultHeap's work with the page mapping on a thread of its own, so that the caller goes on
// meanwhile, and with a byte of each page read there after the mapping (a hypervisor with page
// tables of its own fills them only on such an access: see the .cc). `pose` loads its model
// while the mapping runs on the other core; SolveImagePair starts one just before its SIFT, which
// then works behind the mapping's front. The blocks come from the calling thread's heap. Returns
// the bytes it started to prefault (0 as PrefaultHeap); a later PrefaultHeap or StartPrefaultHeap
// that asks for more waits for it, and so does the process's exit.
size_t StartPrefaultHeap(size_t bytes);

// StartPrefaultHeap over blocks it keeps allocated until ReleaseHeldPrefault frees them: for a
// process that maps its first pair's memory while its shared libraries initialize, whose own
// allocations would otherwise take pieces of the span (cli/main.cc calls it from .preinit_array,
// before LibTorch's registrations, and releases it first thing in main). Call
// KeepFreedMemoryForReuse first. Returns the bytes it started to prefault.
size_t StartHeldPrefaultHeap(size_t bytes);
void ReleaseHeldPrefault();  // the span's pages stay mapped: malloc reuses them from here on

// Waits for a StartPrefaultHeap still running (for a caller that measures what it mapped).
void FinishPrefault();

}  // namespace uafusion
