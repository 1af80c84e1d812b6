// What the first write to a page costs on this machine, fresh and after each way of mapping it
// ahead (util/allocator_tuning.h's prefault): a fresh anonymous mapping, one populated with
// MADV_POPULATE_WRITE, and one populated and then read a byte a page on another thread, as the
// prefault does. On a VM whose hypervisor keeps page tables of its own (shadow paging), a
// populated page still costs several microseconds at its first user-mode access; a read from any
// thread of the process pays that cost for all. Prints the median of ROUNDS rounds (default 5),
// microseconds a 4 KiB page, for 20,000 pages.
//   ./build/bench/page_touch_bench [ROUNDS]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace {

#if defined(__linux__)
#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23  // Linux 5.14's value, for older headers
#endif

constexpr size_t kPages = 20000;

double Now() {
  return std::chrono::duration<double, std::micro>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

enum class Ahead { kNothing, kPopulate, kPopulateAndRead };

// Microseconds a page: mapping ahead (on this thread or another), then the first writes.
std::pair<double, double> Round(Ahead ahead, size_t page) {
  const size_t bytes = kPages * page;
  auto* p = static_cast<unsigned char*>(
      mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
  if (p == MAP_FAILED) return {-1, -1};
  const double t0 = Now();
  bool ok = true;
  if (ahead != Ahead::kNothing) ok = madvise(p, bytes, MADV_POPULATE_WRITE) == 0;
  if (ok && ahead == Ahead::kPopulateAndRead) {
    std::thread reader([&] {
      unsigned char any = 0;
      for (size_t i = 0; i < kPages; ++i) any |= __atomic_load_n(p + i * page, __ATOMIC_RELAXED);
      asm volatile("" : : "r"(any));
    });
    reader.join();
  }
  const double t1 = Now();
  for (size_t i = 0; i < kPages; ++i) p[i * page] = 1;
  asm volatile("" : : "r"(p) : "memory");
  const double t2 = Now();
  munmap(p, bytes);
  if (!ok) return {-1, -1};
  return {(t1 - t0) / kPages, (t2 - t1) / kPages};
}
#endif

}  // namespace

int main(int argc, char** argv) {
#if defined(__linux__)
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  const char* names[] = {"fresh", "MADV_POPULATE_WRITE", "populated, then read on another thread"};
  fmt::print("first write to {} pages of {} bytes, median of {} rounds, us a page\n", kPages, page,
             rounds);
  for (int a = 0; a < 3; ++a) {
    std::vector<double> ahead, write;
    for (int r = 0; r < rounds; ++r) {
      const auto [m, w] = Round(static_cast<Ahead>(a), page);
      ahead.push_back(m);
      write.push_back(w);
    }
    std::sort(ahead.begin(), ahead.end());
    std::sort(write.begin(), write.end());
    if (write[rounds / 2] < 0) {
      fmt::print("{}: this kernel cannot populate memory\n", names[a]);
      continue;
    }
    fmt::print("{:<40} mapping ahead {:6.3f}  first write {:6.3f}  total {:6.3f}\n", names[a],
               ahead[rounds / 2], write[rounds / 2], ahead[rounds / 2] + write[rounds / 2]);
  }
#else
  (void)argc;
  (void)argv;
  fmt::print("page_touch_bench: Linux only\n");
#endif
  return 0;
}
