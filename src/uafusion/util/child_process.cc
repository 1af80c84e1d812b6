#include "uafusion/util/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <stdexcept>

namespace uafusion {

std::optional<std::string> CrashInChildProcess(const std::function<void()>& work, int timeout_s) {
  const pid_t pid = fork();
  if (pid < 0)
    throw std::runtime_error(std::string("cannot start a child process: ") + strerror(errno));
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) {
      dup2(null, STDOUT_FILENO);
      dup2(null, STDERR_FILENO);
    }
    alarm(static_cast<unsigned>(timeout_s));  // SIGALRM ends a child that hangs
    try {
      work();
    } catch (...) {
    }
    _exit(0);  // no atexit handlers, no flush of the parent's copied buffers
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + strerror(errno));
  if (WIFEXITED(status))  // work's end is exit 0; a sanitizer's report exits 1
    return WEXITSTATUS(status) == 0
               ? std::nullopt
               : std::optional<std::string>("exit " + std::to_string(WEXITSTATUS(status)));
  const int sig = WTERMSIG(status);
  if (sig == SIGALRM) return "no end after " + std::to_string(timeout_s) + " s";
  return "signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
}

}  // namespace uafusion
