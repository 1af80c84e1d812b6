#include <glog/logging.h>

#include <cstdio>
#include <string>

#include "commands.h"
#include "uafusion/features/sift_matcher.h"
#include "uafusion/util/allocator_tuning.h"

namespace {

// Not under a sanitizer, whose allocator takes no mallopt (and starts in .preinit_array itself).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UAFUSION_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define UAFUSION_SANITIZED 1
#endif
#endif
#if defined(__linux__) && defined(__GLIBC__) && !defined(UAFUSION_SANITIZED)
// The commands whose first image pair pays its memory's first touches (util/allocator_tuning.h):
// `pose`, `geometric` and `eval`, unless given matches (no SIFT runs then).
bool SolvesImagePairs(int argc, char** argv) {
  int command = 0;
  for (int i = 1; i < argc && command == 0; ++i) {
    const std::string arg = argv[i];
    if (arg == "pose" || arg == "geometric" || arg == "eval")
      command = i;
    else if (arg.empty() || arg[0] != '-')
      return false;  // another subcommand
  }
  if (command == 0) return false;
  for (int i = command + 1; i < argc; ++i)
    if (std::string(argv[i]).rfind("--matches", 0) == 0) return false;
  return true;
}

// `name=1` in envp. Before the C library's own initializer has run, getenv does not see the
// environment yet, so the switches that turn the mapping off are read here.
bool Switched(char** envp, const std::string& name) {
  for (char** e = envp; e && *e; ++e)
    if (*e == name + "=1") return true;
  return false;
}

// Runs before the shared libraries' initializers (.preinit_array): LibTorch's registrations take
// ~0.45 s on one core, and the first pair's heap is mapped and read on the other core meanwhile:
// SIFT's working set for 640x480 (the common case; a larger pair maps the rest when its size is
// known) and 16 MiB for what the command allocates before it (the model, the decoded images),
// which takes the span's first pages. Its blocks stay allocated until main starts, so that the
// libraries' own allocations do not take pieces of the span. docs/results.md has what it saves.
void MapTheFirstPairsHeapEarly(int argc, char** argv, char** envp) {
  if (!SolvesImagePairs(argc, argv) || Switched(envp, "UAFUSION_NO_PREFAULT") ||
      Switched(envp, "UAFUSION_DEFAULT_MALLOC") || !uafusion::KeepFreedMemoryForReuse())
    return;
  constexpr size_t kBeforeSift = 16u << 20;
  uafusion::StartHeldPrefaultHeap(uafusion::SiftWorkingSetBytes(640, 480) + kBeforeSift);
}

// The dynamic loader calls the executable's .preinit_array before any library's initializer.
using PreinitFunction = void (*)(int, char**, char**);
[[gnu::section(".preinit_array"), gnu::used]] PreinitFunction g_preinit =
    &MapTheFirstPairsHeapEarly;
#endif

}  // namespace

int main(int argc, char** argv) {
  // Freed pyramids and BA problems stay in the heap for the next pair (util/allocator_tuning.h).
  uafusion::KeepFreedMemoryForReuse();
  uafusion::ReleaseHeldPrefault();  // MapTheFirstPairsHeapEarly's span, for the command to use
  // Ceres logs recoverable solver events (a damped step that failed) through glog; a user of the
  // CLI gets the result's report instead.
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_logtostderr = true;
  CLI::App app{
      "uafusion: relative camera pose from geometry and learning, each with its uncertainty"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "uafusion 0.1.0");
  int exit_code = 0;
  uafusion::cli::AddPoseCommand(app, &exit_code);
  uafusion::cli::AddGeometricCommand(app, &exit_code);
  uafusion::cli::AddEvalCommand(app, &exit_code);
  uafusion::cli::AddSynthCommand(app, &exit_code);
  uafusion::cli::AddPrepareCommand(app, &exit_code);
  uafusion::cli::AddGencorrCommand(app, &exit_code);
  uafusion::cli::AddFitSigmaCommand(app, &exit_code);
  uafusion::cli::AddAnalyzeCommand(app, &exit_code);
#ifdef UAFUSION_WITH_TORCH
  uafusion::cli::AddTrainCommand(app, &exit_code);
  uafusion::cli::AddAblateCommand(app, &exit_code);
  uafusion::cli::AddCalibrateCommand(app, &exit_code);
  uafusion::cli::AddModelCommand(app, &exit_code);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other error.
    std::fprintf(stderr, "uafusion: error: %s (see --help)\n", e.what());
    return e.get_exit_code();
  } catch (const uafusion::cli::CommandError& e) {
    std::fprintf(stderr, "uafusion: error: %s\n", e.what());
    return 1;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "uafusion: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uafusion: internal error: %s\n", e.what());
    return 3;
  }
  return exit_code;
}
