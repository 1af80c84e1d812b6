// Two `uafusion train` processes over Gloo (FileStore rendezvous, loopback) against one process
// on the same global batches: the models must agree to float tolerance.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "torch_util.h"
#include "uafusion/net/model_io.h"

namespace uafusion {
namespace {

namespace fs = std::filesystem;

int RunCli(const std::string& args) {
  return std::system((std::string("'") + UAFUSION_CLI + "' " + args + " > /dev/null 2>&1").c_str());
}

TEST(Distributed, TwoGlooProcessesEqualOne) {
  const fs::path d = fs::temp_directory_path() / ("uafusion_dist_test_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string cache = testing::WriteSyntheticCache(d / "c.h5", 12);
  {
    std::ofstream cfg(d / "cfg.json");
    cfg << nlohmann::json{{"net", ToJson(testing::TinyNet())},
                          {"train",
                           {{"epochs", 2}, {"batch_size", 6}, {"threads", 1}, {"seed", 3}}}}
               .dump();
  }
  const std::string common =
      "train --train '" + cache + "' --config '" + (d / "cfg.json").string() + "' --quiet ";
  ASSERT_EQ(RunCli(common + "--out '" + (d / "one").string() + "'"), 0);
  const std::string rdv = "--world-size 2 --rendezvous file:" + (d / "store").string();
  int rc1 = -1;
  std::thread second(
      [&] { rc1 = RunCli(common + "--out '" + (d / "two").string() + "' --rank 1 " + rdv); });
  const int rc0 = RunCli(common + "--out '" + (d / "two").string() + "' --rank 0 " + rdv);
  second.join();
  ASSERT_EQ(rc0, 0);
  ASSERT_EQ(rc1, 0);
  std::string err;
  const auto one = LoadModel((d / "one/model.pt").string(), &err);
  const auto two = LoadModel((d / "two/model.pt").string(), &err);
  ASSERT_TRUE(one && two) << err;
  const auto pa = (*one)->named_parameters(), pb = (*two)->named_parameters();
  double worst = 0;
  for (const auto& item : pa)
    worst = std::max(worst, (item.value() - pb[item.key()]).abs().max().item<double>());
  EXPECT_LT(worst, 1e-4);
  // And they did train: the parameters moved from the seed's initial values.
  torch::manual_seed(3);
  PoseNet init(testing::TinyNet());
  double moved = 0;
  for (const auto& item : init->named_parameters())
    moved = std::max(moved, (item.value() - pa[item.key()]).abs().max().item<double>());
  EXPECT_GT(moved, 1e-3);
}

}  // namespace
}  // namespace uafusion
