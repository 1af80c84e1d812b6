// A guard for libraries that crash on damaged input: the work runs in a forked child process, and
// only its fate comes back. libhdf5 1.10 (Debian 12's) dies of SIGSEGV inside H5Literate on some
// damaged files (fuzzing found one); the reader cannot check for it first, so it asks a child to
// read the file before the process itself does.
#pragma once

#include <functional>
#include <optional>
#include <string>

namespace uafusion {

// Runs work() in a child process (fork; its stdout and stderr go to /dev/null, its results and
// exceptions are discarded) and waits at most timeout_s seconds. nullopt when work() returned or
// threw; otherwise what ended the child ("signal 11 (Segmentation fault)", "no end after 300 s",
// or "exit 1" from a sanitizer's report). Fork copies only the calling thread: call it before starting threads, and
// let work() use nothing that another thread may hold locked. Throws std::runtime_error when no
// child can be started.
std::optional<std::string> CrashInChildProcess(const std::function<void()>& work, int timeout_s);

}  // namespace uafusion
