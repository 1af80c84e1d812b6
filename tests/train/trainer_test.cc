#include "uafusion/train/trainer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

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
      {"geometry_input", [](NetConfig& c) { c.geometry_input = true; }},
      {"pose_from_geometry", [](NetConfig& c) { c.pose_from_geometry = true; }},
      {"weighted_eight_point",
       [](NetConfig& c) {
         c.use_resnet = false;
         c.pose_solver = PoseSolver::kWeightedEightPoint;
       }},
      {"regression_and_eight_point",
       [](NetConfig& c) {
         c.use_resnet = false;
         c.pose_solver = PoseSolver::kBoth;
       }},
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

TEST(Trainer, InitStartsFromAModelsWeightsAndRefusesAnotherArchitecture) {
  const fs::path d = Dir("init");
  const std::string cache = testing::WriteSyntheticCache(d / "c.h5", 4);
  std::string err;
  const auto first = Train(Tiny(d / "first", cache), nullptr, &err);
  ASSERT_TRUE(first) << err;
  const auto a = LoadModel(first->model_path, &err);
  ASSERT_TRUE(a) << err;
  // A step of a vanishing learning rate from the first model's weights keeps them; from a seeded
  // start of another seed it does not.
  auto trained_from = [&](const std::string& init, const std::string& name) {
    TrainOptions o = Tiny(d / name, cache);
    o.init_model = init;
    o.net.inlier_dropout = 0.25;  // training-only: may differ from the model's
    o.seed = 99;
    o.lr = 1e-12;
    const auto r = Train(o, nullptr, &err);
    EXPECT_TRUE(r) << err;
    return *LoadModel(r->model_path, &err);
  };
  auto max_diff = [&](PoseNet& x) {
    double m = 0;
    const auto pa = (*a)->named_parameters();
    for (const auto& p : x->named_parameters())
      m = std::max(m, (p.value() - *pa.find(p.key())).abs().max().item<double>());
    return m;
  };
  PoseNet from_a = trained_from(first->model_path, "from_a");
  EXPECT_LT(max_diff(from_a), 1e-6);
  PoseNet seeded = trained_from("", "seeded");
  EXPECT_GT(max_diff(seeded), 1e-3);
  TrainOptions other = Tiny(d / "other", cache);
  other.net.gnn_dim = 24;
  other.init_model = first->model_path;
  EXPECT_FALSE(Train(other, nullptr, &err));
  EXPECT_NE(err.find("network config differs"), std::string::npos) << err;
  // Adding the eight-point head: what both have is copied, the new head starts fresh.
  TrainOptions both = Tiny(d / "both", cache);
  both.net.pose_solver = PoseSolver::kBoth;
  both.init_model = first->model_path;
  both.lr = 1e-12;
  const auto r = Train(both, nullptr, &err);
  ASSERT_TRUE(r) << err;
  const auto b = LoadModel(r->model_path, &err);
  ASSERT_TRUE(b) << err;
  const auto pb = (*b)->named_parameters(), pa = (*a)->named_parameters();
  int same = 0;
  for (const auto& p : pb) {
    const torch::Tensor* q = pa.find(p.key());
    if (q && q->sizes() == p.value().sizes())
      same += (p.value() - *q).abs().max().item<double>() < 1e-6;
  }
  EXPECT_GT(r->init_fresh, 0);  // the weight head and the uncertainty branch's last layer
  EXPECT_GT(same, 0);
  EXPECT_EQ(same + r->init_fresh, static_cast<int>(pb.size() + (*b)->named_buffers().size()));
  EXPECT_EQ(r->init_copied, same + static_cast<int>((*b)->named_buffers().size()));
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

TEST(Trainer, EpochResultJsonRoundTripsEveryField) {
  EpochResult e;  // every field its own value, so that a swap shows
  e.epoch = 3;
  e.lr = 1e-3;
  e.train_loss = 0.5;
  e.val_loss = 0.25;
  e.val_err_t_g = 1.5;
  e.val_err_t_d = 2.5;
  e.val_err_t_f = 3.5;
  e.val_err_R_g = 4.5;
  e.val_err_R_d = 5.5;
  e.val_err_R_f = 6.5;
  e.seconds = 7.5;
  e.pairs_per_second = 8.5;
  e.best = true;
  // Through text, as the log and the checkpoint hold it.
  const EpochResult r = EpochResult::FromJson(nlohmann::json::parse(e.ToJson().dump()));
  EXPECT_EQ(r.epoch, e.epoch);
  EXPECT_EQ(r.lr, e.lr);
  EXPECT_EQ(r.train_loss, e.train_loss);
  EXPECT_EQ(r.val_loss, e.val_loss);
  EXPECT_EQ(r.val_err_t_g, e.val_err_t_g);
  EXPECT_EQ(r.val_err_t_d, e.val_err_t_d);
  EXPECT_EQ(r.val_err_t_f, e.val_err_t_f);
  EXPECT_EQ(r.val_err_R_g, e.val_err_R_g);
  EXPECT_EQ(r.val_err_R_d, e.val_err_R_d);
  EXPECT_EQ(r.val_err_R_f, e.val_err_R_f);
  EXPECT_EQ(r.seconds, e.seconds);
  EXPECT_EQ(r.pairs_per_second, e.pairs_per_second);
  EXPECT_EQ(r.best, e.best);
  EXPECT_EQ(r.ToJson(), e.ToJson());
  // No validation: NaN is written as null and read back as NaN.
  e.val_loss = e.val_err_t_g = e.val_err_R_f = NAN;
  const EpochResult n = EpochResult::FromJson(e.ToJson());
  EXPECT_TRUE(std::isnan(n.val_loss));
  EXPECT_TRUE(std::isnan(n.val_err_t_g));
  EXPECT_TRUE(std::isnan(n.val_err_R_f));
  EXPECT_EQ(n.val_err_t_d, e.val_err_t_d);
  // The four fields every record has are required.
  nlohmann::json j = e.ToJson();
  j.erase("best");
  EXPECT_THROW(EpochResult::FromJson(j), nlohmann::json::exception);
}

// The checkpoint at `path` written again, its record changed by `edit`: with the SHA-256 it had
// (keep_digest: a rewrite whose zip is whole, every CRC-32 right), or with none, as builds before
// the checksum wrote it.
void RewriteCheckpoint(const std::string& path, const TrainOptions& o,
                       const std::function<void(nlohmann::json&)>& edit, bool keep_digest) {
  torch::serialize::InputArchive in, model_in, optim_in;
  in.load_from(path);
  c10::IValue state_value, digest;
  in.read("state", state_value);
  nlohmann::json state = nlohmann::json::parse(state_value.toStringRef());
  edit(state);
  if (keep_digest) {
    ASSERT_TRUE(in.try_read("uafusion_sha256", digest));
  }
  in.read("model", model_in);
  in.read("optimizer", optim_in);
  PoseNet net(o.net);
  torch::optim::Adam adam(net->parameters(),
                          torch::optim::AdamOptions(o.lr).weight_decay(o.weight_decay));
  net->load(model_in);
  adam.load(optim_in);
  torch::serialize::OutputArchive out, model_out, optim_out;
  net->save(model_out);
  adam.save(optim_out);
  out.write("model", model_out);
  out.write("optimizer", optim_out);
  out.write("state", c10::IValue(state.dump()));
  if (keep_digest) out.write("uafusion_sha256", digest);
  out.save_to(path);
}

// A checkpoint as builds before best_selection_loss wrote it: the same with best_val_loss.
void RenameBestLossKey(const std::string& path, const TrainOptions& o) {
  RewriteCheckpoint(
      path, o,
      [](nlohmann::json& state) {
        ASSERT_TRUE(state.contains("best_selection_loss"));
        state["best_val_loss"] = state["best_selection_loss"];
        state.erase("best_selection_loss");
      },
      false);
}

// A log line that cannot be written (here log.jsonl is a folder; a full disk reads the same) stops
// the run with a message instead of training on without its record.
TEST(Trainer, ALogItCannotWriteStopsTheRun) {
  const fs::path d = Dir("unwritable_log");
  const std::string cache = testing::WriteSyntheticCache(d / "c.h5", 8);
  TrainOptions o = Tiny(d / "run", cache);
  fs::create_directories(d / "run" / "log.jsonl");
  std::string err;
  EXPECT_FALSE(Train(o, nullptr, &err));
  EXPECT_NE(err.find("the training log (Is a directory)"), std::string::npos) << err;
}

// A run of two epochs stopped after the first, its checkpoint written; the options resume it.
TrainOptions StoppedAfterOneEpoch(const fs::path& d) {
  TrainOptions o = Tiny(d / "run", testing::WriteSyntheticCache(d / "c.h5", 8));
  o.epochs = 2;
  o.stop_after_epochs = 1;
  std::string err;
  EXPECT_TRUE(Train(o, nullptr, &err)) << err;
  o.stop_after_epochs = 0;
  o.resume = true;
  return o;
}

// One bit flipped in a stored parameter of the checkpoint: resuming refuses it (its checksum)
// instead of continuing from other weights.
TEST(Trainer, DamagedCheckpointIsRefusedOnResume) {
  const fs::path d = Dir("damaged");
  const TrainOptions o = StoppedAfterOneEpoch(d);
  std::string err;
  // After one epoch the best model is the checkpoint's network.
  auto model = LoadModel((d / "run/model.pt").string(), &err);
  ASSERT_TRUE(model) << err;
  ASSERT_TRUE(testing::FlipBitOfStoredParameter(d / "run/checkpoint.pt", **model, 17));
  EXPECT_FALSE(Train(o, nullptr, &err));
  EXPECT_NE(err.find("CRC error"), std::string::npos) << err;  // the zip entry's, first
}

// A record changed under a whole zip (so no CRC-32 catches it), its SHA-256 kept: the checkpoint's
// own checksum refuses it. The same rewrite with the record unchanged resumes, so the refusal is
// the change's.
TEST(Trainer, ACheckpointWhoseRecordIsNotWhatItsSha256CoversIsRefused) {
  const fs::path d = Dir("digest");
  const TrainOptions o = StoppedAfterOneEpoch(d);
  const fs::path checkpoint = d / "run/checkpoint.pt", intact = d / "intact.pt";
  fs::copy_file(checkpoint, intact, fs::copy_options::overwrite_existing);
  const auto halve_first_loss = [](nlohmann::json& state) {
    auto& loss = state.at("epochs").at(0).at("train_loss");
    loss = 0.5 * loss.get<double>();
  };
  RewriteCheckpoint(checkpoint.string(), o, halve_first_loss, true);
  std::string err;
  EXPECT_FALSE(Train(o, nullptr, &err));
  EXPECT_NE(err.find("checksum mismatch (uafusion_sha256)"), std::string::npos) << err;
  fs::copy_file(intact, checkpoint, fs::copy_options::overwrite_existing);
  RewriteCheckpoint(
      checkpoint.string(), o, [](nlohmann::json&) {}, true);
  const auto resumed = Train(o, nullptr, &err);
  ASSERT_TRUE(resumed) << err;
  EXPECT_EQ(resumed->epochs.size(), 2u);
}

TEST(Trainer, ResumeRestoresTheWholeEpochRecordAlsoFromAnOldCheckpoint) {
  const fs::path d = Dir("record");
  const std::string cache = testing::WriteSyntheticCache(d / "c.h5", 8);
  const std::string val = testing::WriteSyntheticCache(d / "v.h5", 4, 100);
  std::string err;
  TrainOptions straight = Tiny(d / "straight", cache);
  straight.val_cache = val;
  straight.epochs = 3;
  const auto all = Train(straight, nullptr, &err);
  ASSERT_TRUE(all) << err;
  TrainOptions part = straight;
  part.out_dir = (d / "resumed").string();
  part.stop_after_epochs = 2;
  ASSERT_TRUE(Train(part, nullptr, &err)) << err;
  RenameBestLossKey((d / "resumed/checkpoint.pt").string(), part);
  part.stop_after_epochs = 0;
  part.resume = true;
  const auto r = Train(part, nullptr, &err);
  ASSERT_TRUE(r) << err;
  ASSERT_EQ(r->epochs.size(), 3u);
  EXPECT_EQ(r->best_epoch, all->best_epoch);
  EXPECT_EQ(r->best_selection_loss, all->best_selection_loss);
  for (int i = 0; i < 3; ++i) {  // all but the timings, which differ from run to run
    const EpochResult &a = all->epochs[i], &b = r->epochs[i];
    EXPECT_EQ(b.epoch, a.epoch);
    EXPECT_EQ(b.lr, a.lr) << i;
    EXPECT_EQ(b.train_loss, a.train_loss) << i;
    EXPECT_EQ(b.val_loss, a.val_loss) << i;
    EXPECT_EQ(b.val_err_t_g, a.val_err_t_g) << i;
    EXPECT_EQ(b.val_err_t_d, a.val_err_t_d) << i;
    EXPECT_EQ(b.val_err_t_f, a.val_err_t_f) << i;
    EXPECT_EQ(b.val_err_R_g, a.val_err_R_g) << i;
    EXPECT_EQ(b.val_err_R_d, a.val_err_R_d) << i;
    EXPECT_EQ(b.val_err_R_f, a.val_err_R_f) << i;
    EXPECT_EQ(b.best, a.best) << i;
    EXPECT_GT(b.seconds, 0.0) << i;
  }
}

}  // namespace
}  // namespace uafusion
