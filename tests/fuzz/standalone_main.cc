// A libFuzzer-compatible driver for builds without libFuzzer (GCC, the default build): runs every
// seed of the corpus, then a fixed number of seeded mutations of them (bit flips, interesting
// bytes and numbers, inserted and erased runs, spliced seeds). It is the ctest smoke run; the
// coverage-guided runs are scripts/fuzz.sh's, built with clang's -fsanitize=fuzzer.
//   TARGET [-runs=N] [-seed=S] CORPUS_DIR_OR_FILE...
// A crash, a sanitizer report or an escaped exception ends the process abnormally (the test
// fails); the input that did it is saved as crash-input in the working folder first.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

namespace fs = std::filesystem;

std::vector<std::string> ReadCorpus(const std::vector<std::string>& paths) {
  std::vector<fs::path> files;
  for (const std::string& p : paths) {
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
    } else {
      files.emplace_back(p);
    }
  }
  std::sort(files.begin(), files.end());  // the run depends on the seed only
  std::vector<std::string> corpus;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    corpus.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return corpus;
}

// Byte strings that parsers of numbers, text and headers tend to get wrong.
const std::vector<std::string>& Tokens() {
  static const std::vector<std::string> t = {"nan",
                                             "inf",
                                             "-inf",
                                             "1e308",
                                             "-1e308",
                                             "1e-320",
                                             "-1",
                                             "0",
                                             "2147483648",
                                             "9223372036854775808",
                                             "99999999999999999999999",
                                             "\xef\xbb\xbf",
                                             "\n",
                                             "\r\n",
                                             " ",
                                             "#",
                                             ",",
                                             ":",
                                             "=",
                                             "(",
                                             ")",
                                             "'",
                                             "\"",
                                             "{",
                                             "}",
                                             "[",
                                             "]",
                                             std::string(1, '\0'),
                                             std::string("\xff\xff\xff\xff", 4),
                                             std::string("\x00\x00\x00\x80", 4)};
  return t;
}

std::string Mutate(std::string s, const std::vector<std::string>& corpus, std::mt19937_64& rng) {
  auto pick = [&](size_t n) { return n == 0 ? size_t(0) : size_t(rng() % n); };
  const int count = 1 + int(rng() % 4);
  for (int m = 0; m < count; ++m) {
    switch (rng() % 7) {
      case 0:  // flip a bit
        if (!s.empty()) s[pick(s.size())] ^= char(1u << (rng() % 8));
        break;
      case 1:  // an interesting byte
        if (!s.empty()) s[pick(s.size())] = "\x00\xff\x7f\x80-9.e\n "[rng() % 10];
        break;
      case 2:  // insert a token
        s.insert(pick(s.size() + 1), Tokens()[pick(Tokens().size())]);
        break;
      case 3: {  // erase a run
        if (s.empty()) break;
        const size_t at = pick(s.size());
        s.erase(at, 1 + pick(std::min<size_t>(64, s.size() - at)));
        break;
      }
      case 4: {  // duplicate a run
        if (s.empty()) break;
        const size_t at = pick(s.size());
        s.insert(pick(s.size() + 1), s.substr(at, 1 + pick(64)));
        break;
      }
      case 5: {  // splice in part of another seed
        const std::string& o = corpus[pick(corpus.size())];
        if (o.empty()) break;
        const size_t at = pick(o.size());
        s.replace(pick(s.size() + 1), pick(64), o.substr(at, 1 + pick(256)));
        break;
      }
      default:  // truncate
        s.resize(pick(s.size() + 1));
    }
  }
  return s;
}

// The input being run, for the signal handler.
const std::string* g_current = nullptr;

// Saves the input with async-signal-safe calls only, then dies of the same signal.
extern "C" void SaveInputAndDie(int sig) {
  if (g_current != nullptr) {
    const int fd = open("crash-input", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ssize_t ignored = write(fd, g_current->data(), g_current->size());
      (void)ignored;
      close(fd);
    }
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

int main(int argc, char** argv) {
  long runs = 1000;
  uint64_t seed = 1;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("-runs=", 0) == 0)
      runs = std::stol(a.substr(6));
    else if (a.rfind("-seed=", 0) == 0)
      seed = std::stoull(a.substr(6));
    else if (!a.empty() && a[0] == '-')
      continue;  // other libFuzzer flags: ignored here
    else
      paths.push_back(a);
  }
  const std::vector<std::string> corpus = ReadCorpus(paths);
  if (corpus.empty()) {
    std::fprintf(stderr, "%s: no seed inputs in the corpus given\n", argv[0]);
    return 2;
  }
  std::mt19937_64 rng(seed);
  std::string current;
  g_current = &current;
  for (int sig : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, SaveInputAndDie);
  std::set_terminate([] {
    std::fprintf(stderr, "fuzz: an exception escaped the target\n");
    std::abort();
  });
  long executed = 0;
  for (long run = -long(corpus.size()); run < runs; ++run, ++executed) {
    current = run < 0 ? corpus[size_t(run + long(corpus.size()))]
                      : Mutate(corpus[size_t(rng() % corpus.size())], corpus, rng);
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(current.data()), current.size());
  }
  std::printf("%s: %ld executions (%zu seeds, %ld mutations), no crash\n", argv[0], executed,
              corpus.size(), runs);
  return 0;
}
