// SIFT matching of one pair, call after call in one process: how much of its time is the page
// faults of freshly mapped memory (its image pyramid is tens of MB). The first call faults every
// page in; later ones do again wherever glibc gave the freed blocks back to the kernel.
//
//   sift_memory_bench IMG0 IMG1 [--calls 4] [--keep-freed-memory [--prefault]]
//
// --keep-freed-memory: what the CLI does at start-up (util/allocator_tuning.h). --prefault: and
// what the pipeline then does before the first SIFT (PrefaultHeapForSift),
// counted in the first call's time. Huge pages can
// only be asked for from the environment (GLIBC_TUNABLES=glibc.malloc.hugetlb=1);
// bench/allocator_bench.sh runs all three settings.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "uafusion/features/sift_matcher.h"
#include "uafusion/util/allocator_tuning.h"
#include "uafusion/util/timer.h"

using namespace uafusion;

int main(int argc, char** argv) {
  CLI::App app{"SIFT matching time, call after call in one process"};
  std::string img0, img1;
  int calls = 4;
  bool keep = false, prefault = false;
  app.add_option("img0", img0, "First image")->required();
  app.add_option("img1", img1, "Second image")->required();
  app.add_option("--calls", calls, "Calls in this process")->capture_default_str();
  app.add_flag("--keep-freed-memory", keep, "Keep freed memory in the heap, as the CLI does");
  app.add_flag("--prefault", prefault,
               "And prefault the heap before the first call, as the pipeline then does");
  CLI11_PARSE(app, argc, argv);
  if (prefault && !keep) {
    std::fprintf(stderr, "sift_memory_bench: --prefault needs --keep-freed-memory\n");
    return 2;
  }
  if (keep && !KeepFreedMemoryForReuse()) {
    std::fprintf(stderr, "sift_memory_bench: this allocator takes no mallopt\n");
    return 2;
  }
  const cv::Mat a = cv::imread(img0), b = cv::imread(img1);
  if (a.empty() || b.empty()) {
    std::fprintf(stderr, "sift_memory_bench: cannot read the images\n");
    return 2;
  }
  std::printf("%s:", prefault ? "memory kept, heap prefaulted"
                     : keep   ? "memory kept"
                              : "glibc defaults");
  for (int k = 0; k < calls; ++k) {
    const Timer timer;
    if (prefault && k == 0 && PrefaultHeapForSift(a, b) == 0)
      std::printf(" (nothing prefaulted: the kernel refused)");
    const SiftMatchResult r = MatchSift(a, b, SiftMatcherOptions{});
    std::printf(" %.1f ms%s", timer.ElapsedMs(), k == 0 ? " (first)," : "");
    if (r.matches.empty()) std::printf(" (no matches)");
  }
  std::printf("\n");
  return 0;
}
