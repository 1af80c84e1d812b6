// Keeps the memory a process frees for its next allocation. Every pair allocates and frees tens of
// MB (SIFT's image pyramid, the BA problem); glibc hands each block above its mmap threshold back
// to the kernel, and the next pair faults it in again page by page. On a virtual machine the page
// faults are most of SIFT's time: on this project's 2-core VM a 640x480 image takes ~30 ms to
// detect with the memory kept and ~80 ms without (bench/allocator_bench.sh measures eval both
// ways). For programs that own their process (the CLI): a library should not retune its host's
// allocator, so the Python module does not call it.
#pragma once

namespace uafusion {

// mallopt: blocks up to 32 MiB (glibc's largest mmap threshold) come from the heap, and freed
// heap memory is trimmed back to the kernel only above 1 GiB. Returns false where glibc refused
// (or another C library is in use); the process then runs as before. The environment variable
// UAFUSION_DEFAULT_MALLOC=1 leaves the allocator alone (for measuring the difference).
bool KeepFreedMemoryForReuse();

}  // namespace uafusion
