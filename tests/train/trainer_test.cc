#include "uafusion/train/trainer.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "torch_util.h"
#include "uafusion/net/model_io.h"

namespace uafusion {
namespace {

namespace fs = std::filesystem;

fs::path Dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("uafusion_train_test_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TrainOptions Tiny(const fs::path& d, const std::string& train) {
  TrainOptions o;
  o.train_cache = train;
  o.out_dir = d.string();
  o.net = testing::TinyNet();
  o.batch_size = 4;
  o.epochs = 1;
  o.threads = 1;
  o.seed = 5;
  return o;
}

TEST(Trainer, EveryAblationTrainsOneStep) {
  const fs::path d = Dir("ablations");
  const std::string cache = testing::WriteSyntheticCache(d / "c.h5", 4);
  std::vector<std::pair<std::string, std::function<void(NetConfig&)>>> variants = {
      {"ours", [](NetConfig&) {}},
      {"aleatoric", [](NetConfig& c) { c.uncertainty = UncertaintyMode::kAleatoric; }},
      {"no_uncertainty", [](NetConfig& c) { c.uncertainty = UncertaintyMode::kNone; }},
      {"median", [](NetConfig& c) { c.uncertainty = UncertaintyMode::kMedian; }},
      {"no_attention", [](NetConfig& c) { c.point_encoder = PointEncoder::kMeanGnn; }},
      {"discontinuity", [](NetConfig& c) { c.translation = TranslationOutput::kAngles; }},
      {"no_resnet", [](NetConfig& c) { c.use_resnet = false; }},
      {"no_gnn", [](NetConfig& c) { c.point_encoder = PointEncoder::kNone; }},
      {"pointnet", [](NetConfig& c) { c.point_encoder = PointEncoder::kPointNet; }},
  };
  for (auto& [name, edit] : variants) {
    TrainOptions o = Tiny(d / name, cache);
    edit(o.net);
    std::string err;
    const auto r = Train(o, nullptr, &err);
    ASSERT_TRUE(r) << name << ": " << err;
    ASSERT_EQ(r->epochs.size(), 1u);
    EXPECT_TRUE(std::isfinite(r->epochs[0].train_loss)) << name;
    const auto model = LoadModel(r->model_path, &err);
    ASSERT_TRUE(model) << name << ": " << err;
    if (name == "median") {
      EXPECT_NE((*model)->config().median_log_lambda[0], 0.0);
    }
  }
}

TEST(Trainer, OverfitsSixteenPairs) {
  const fs::path d = Dir("overfit");
  TrainOptions o = Tiny(d, testing::WriteSyntheticCache(d / "c.h5", 16));
  o.batch_size = 16;
  o.epochs = 150;
  o.lr = 3e-3;
  std::vector<double> losses;
  std::string err;
  const auto r = Train(
      o, [&](int, int, int, double loss) { losses.push_back(loss); }, &err);
  ASSERT_TRUE(r) << err;
  ASSERT_EQ(losses.size(), 150u);
  EXPECT_LT(losses.back(), 0.2 * losses.front()) << losses.front() << " -> " << losses.back();
}

TEST(Trainer, ResumeAfterAStopMatchesAnUninterruptedRun) {
  const fs::path d = Dir("resume");
  const std::string cache = testing::WriteSyntheticCache(d / "c.h5", 10);
  const std::string val = testing::WriteSyntheticCache(d / "v.h5", 4, 100);
  std::string err;
  TrainOptions straight = Tiny(d / "straight", cache);
  straight.val_cache = val;
  straight.epochs = 4;
  ASSERT_TRUE(Train(straight, nullptr, &err)) << err;
  TrainOptions part = straight;
  part.out_dir = (d / "resumed").string();
  part.stop_after_epochs = 2;  // stands in for a kill after epoch 2's checkpoint
  ASSERT_TRUE(Train(part, nullptr, &err)) << err;
  part.stop_after_epochs = 0;
  part.resume = true;
  const auto r = Train(part, nullptr, &err);
  ASSERT_TRUE(r) << err;
  EXPECT_EQ(r->epochs.size(), 4u);
  torch::serialize::InputArchive a, b, ma, mb;
  a.load_from((d / "straight/checkpoint.pt").string());
  b.load_from((d / "resumed/checkpoint.pt").string());
  a.read("model", ma);
  b.read("model", mb);
  PoseNet na(straight.net), nb(straight.net);
  na->load(ma);
  nb->load(mb);
  const auto pa = na->named_parameters(), pb = nb->named_parameters();
  for (const auto& item : pa) EXPECT_TRUE(torch::equal(item.value(), pb[item.key()])) << item.key();
}

}  // namespace
}  // namespace uafusion
