#include "uafusion/util/child_process.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <stdexcept>

namespace uafusion {
namespace {

TEST(ChildProcess, ACrashOrAHangIsReportedAndTheParentGoesOn) {
  EXPECT_EQ(CrashInChildProcess([] {}, 10), std::nullopt);
  EXPECT_EQ(CrashInChildProcess([] { throw std::runtime_error("not a crash"); }, 10), std::nullopt);
  const auto killed = CrashInChildProcess([] { raise(SIGKILL); }, 10);
  ASSERT_TRUE(killed.has_value());
  EXPECT_EQ(killed->rfind("signal 9 (", 0), 0u) << *killed;
  EXPECT_EQ(CrashInChildProcess([] { _exit(1); }, 10), "exit 1");
  EXPECT_EQ(CrashInChildProcess([] { pause(); }, 1), "no end after 1 s");
  // The child's writes do not reach the parent's memory.
  int x = 1;
  EXPECT_EQ(CrashInChildProcess([&] { x = 2; }, 10), std::nullopt);
  EXPECT_EQ(x, 1);
}

}  // namespace
}  // namespace uafusion
