#include "uafusion/net/pose_net.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "torch_util.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/net/model_io.h"
#include "uafusion/train/cache_batch.h"

namespace uafusion {
namespace {

PoseNetInput RandomInput(int B, int N, const NetConfig& c, int seed) {
  torch::manual_seed(seed);
  PoseNetInput in;
  in.images = torch::randn({B, 6, c.image_height, c.image_width});
  in.points = torch::randn({B, N, c.point_channels()});
  in.mask = torch::ones({B, N}, torch::kBool);
  return in;
}

TEST(PoseNet, PaddingLeavesTheOutputsUnchanged) {
  for (PointEncoder enc :
       {PointEncoder::kAttentionGnn, PointEncoder::kMeanGnn, PointEncoder::kPointNet}) {
    NetConfig c = testing::TinyNet();
    c.point_encoder = enc;
    torch::manual_seed(1);
    PoseNet net(c);
    net->eval();
    torch::NoGradGuard no_grad;
    const PoseNetInput alone = RandomInput(1, 10, c, 2);
    // The same pair padded to 30 beside a pair with 30 real correspondences.
    PoseNetInput batch = RandomInput(2, 30, c, 3);
    batch.images[0] = alone.images[0];
    batch.points[0].slice(0, 0, 10) = alone.points[0];
    batch.points[0].slice(0, 10, 30) = 1e3;  // garbage in the padding
    batch.mask[0].slice(0, 10, 30) = false;
    const PoseNetOutput a = net->forward(alone), b = net->forward(batch);
    EXPECT_TRUE(torch::allclose(a.theta[0], b.theta[0], 1e-4, 1e-5)) << ToString(enc);
    EXPECT_TRUE(torch::allclose(a.log_lambda[0], b.log_lambda[0], 1e-4, 1e-5)) << ToString(enc);
    EXPECT_EQ(b.theta.sizes(), (std::vector<int64_t>{2, 5}));
  }
}

TEST(PoseNet, NoCorrespondencesIsFinite) {
  const NetConfig c = testing::TinyNet();
  PoseNet net(c);
  torch::NoGradGuard no_grad;
  PoseNetInput in = RandomInput(2, 8, c, 4);
  in.mask[1] = false;  // one pair with none, in a batch
  EXPECT_TRUE(torch::isfinite(net->forward(in).theta).all().item<bool>());
  PoseNetInput empty = RandomInput(2, 0, c, 5);  // a batch with none at all
  const PoseNetOutput o = net->forward(empty);
  EXPECT_TRUE(torch::isfinite(o.theta).all().item<bool>());
  EXPECT_TRUE(torch::isfinite(o.log_lambda).all().item<bool>());
}

// geometry_input: the uncertainty branch reads the solver's statistics, the pose branch does not;
// without the ResNet the batch carries no images.
TEST(PoseNet, GeometryInputReachesOnlyTheUncertaintyBranch) {
  NetConfig c = testing::TinyNet();
  c.use_resnet = false;
  c.geometry_input = true;
  torch::manual_seed(3);
  PoseNet net(c);
  net->eval();
  torch::NoGradGuard no_grad;
  const std::vector<CachedPair> pairs = {testing::SyntheticCachedPair(1),
                                         testing::SyntheticCachedPair(3)};  // 3: geometry failed
  PoseBatch b = MakePoseBatch(pairs, c, nullptr);
  EXPECT_FALSE(b.input.images.defined());
  ASSERT_EQ(b.input.geometry.sizes(), (std::vector<int64_t>{2, kGeometryFeatures}));
  EXPECT_NEAR(b.input.geometry[0][0].item<float>(), std::log(400.0) / 10, 1e-5);  // log lambda_g
  EXPECT_EQ(b.input.geometry[0][5].item<float>(), 1.0f);                          // success
  EXPECT_EQ(b.input.geometry[1][0].item<float>(), 0.0f);  // failed: no lambda_g
  EXPECT_EQ(b.input.geometry[1][5].item<float>(), 0.0f);
  const PoseNetOutput a = net->forward(b.input);
  b.input.geometry[0][0] = 2.0f;  // a different lambda_g
  const PoseNetOutput o = net->forward(b.input);
  EXPECT_TRUE(torch::equal(a.theta, o.theta));
  EXPECT_FALSE(torch::equal(a.log_lambda[0], o.log_lambda[0]));
  EXPECT_TRUE(torch::equal(a.log_lambda[1], o.log_lambda[1]));
}

TEST(PoseBatch, InlierDropoutHidesGeometryInTrainingOnly) {
  NetConfig c = testing::TinyNet();
  c.geometry_input = true;
  std::vector<CachedPair> pairs;
  for (int i : {1, 2, 4, 5, 7, 8, 10, 11}) pairs.push_back(testing::SyntheticCachedPair(i));  // ok
  const std::vector<uint64_t> seeds = {1, 2, 3, 4, 5, 6, 7, 8};
  auto flags = [](const PoseBatch& b, int i) { return b.input.points[i].select(1, 4).sum(); };
  c.inlier_dropout = 1.0;
  const PoseBatch all_hidden = MakePoseBatch(pairs, c, &seeds);
  const PoseBatch inference = MakePoseBatch(pairs, c, nullptr);  // never hidden at inference
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(flags(all_hidden, i).item<float>(), 0.0f);
    EXPECT_EQ(all_hidden.input.geometry[i].abs().sum().item<float>(), 0.0f);
    EXPECT_GT(flags(inference, i).item<float>(), 0.0f);
    EXPECT_EQ(inference.input.geometry[i][5].item<float>(), 1.0f);
  }
  c.inlier_dropout = 0.5;
  const PoseBatch half = MakePoseBatch(pairs, c, &seeds);
  int hidden = 0;
  for (int i = 0; i < 8; ++i) hidden += flags(half, i).item<float>() == 0.0f;
  EXPECT_GT(hidden, 0);
  EXPECT_LT(hidden, 8);
  // The same seeds hide the same pairs, and the point subsets do not depend on the dropout.
  const PoseBatch again = MakePoseBatch(pairs, c, &seeds);
  EXPECT_TRUE(torch::equal(half.input.points, again.input.points));
  EXPECT_TRUE(
      torch::equal(half.input.points.slice(2, 0, 4), all_hidden.input.points.slice(2, 0, 4)));
}

// pose_from_geometry: the branch starts as theta_g where geometry gave a pose (the step is zero at
// initialization), is the regression where geometry failed or training hides it, and its step
// is trained.
TEST(PoseNet, PoseFromGeometryStartsAtThetaGAndRegressesWithoutIt) {
  NetConfig plain = testing::TinyNet();
  NetConfig c = plain;
  c.pose_from_geometry = true;
  torch::manual_seed(4);
  PoseNet net(c);
  torch::manual_seed(4);
  PoseNet without(plain);
  net->eval();
  without->eval();
  const std::vector<CachedPair> pairs = {testing::SyntheticCachedPair(1),
                                         testing::SyntheticCachedPair(3)};  // 3: geometry failed
  const PoseBatch b = MakePoseBatch(pairs, c, nullptr);
  ASSERT_EQ(b.input.geometric_pose.sizes(), (std::vector<int64_t>{2, kGeometricPoseFeatures}));
  EXPECT_EQ(b.input.geometric_pose[0][6].item<float>(), 1.0f);
  EXPECT_EQ(b.input.geometric_pose[1][6].item<float>(), 0.0f);
  const PoseNetOutput o = net->forward(b.input);
  for (int j = 0; j < 5; ++j)
    EXPECT_NEAR(o.theta[0][j].item<double>(), pairs[0].theta_g[j], 1e-5) << j;
  // Built last, the new head leaves the other modules' seeded initialization as it was.
  const PoseNetOutput r = without->forward(MakePoseBatch(pairs, plain, nullptr).input);
  EXPECT_TRUE(torch::allclose(o.theta[1], r.theta[1], 1e-5, 1e-6));
  EXPECT_FALSE(torch::allclose(o.theta[0], r.theta[0], 1e-3, 1e-3));
  // Hidden in training (inlier_dropout 1), geometry is not used.
  c.inlier_dropout = 1.0;
  const std::vector<uint64_t> seeds = {1, 2};
  EXPECT_EQ(MakePoseBatch(pairs, c, &seeds).input.geometric_pose.select(1, 6).sum().item<float>(),
            0.0f);
  // The step's last layer gets a gradient from an error of the corrected pose.
  net->train();
  net->zero_grad();
  (net->forward(b.input).theta[0] - 1.0).pow(2).sum().backward();
  double g = 0;
  for (const auto& p : net->named_parameters())
    if (p.key().rfind("correction_head", 0) == 0 && p.value().grad().defined())
      g += p.value().grad().abs().sum().item<double>();
  EXPECT_GT(g, 0.0);
}

TEST(PoseNet, TranslationAnglesFollowTheConventions) {
  torch::manual_seed(6);
  const torch::Tensor t = torch::nn::functional::normalize(
      torch::randn({50, 3}, torch::kFloat64), torch::nn::functional::NormalizeFuncOptions().dim(1));
  const torch::Tensor ab = AlphaBetaFromUnitT(t);
  for (int i = 0; i < 50; ++i) {
    const TranslationAngles ref = TranslationAnglesFromVector(
        {t[i][0].item<double>(), t[i][1].item<double>(), t[i][2].item<double>()});
    EXPECT_NEAR(ab[i][0].item<double>(), ref.alpha, 1e-6);
    EXPECT_NEAR(std::remainder(ab[i][1].item<double>() - ref.beta, 2 * M_PI), 0.0, 1e-6);
  }
  EXPECT_TRUE(torch::allclose(UnitTFromAlphaBeta(ab), t, 1e-6, 1e-6));
}

// One byte flipped inside a parameter's stored bytes: the checksum refuses the file (LibTorch's
// own zip reader does not check its CRCs, and such a file used to load with other numbers).
// A config comes from a model file: sizes beyond any real use (which would exhaust memory when
// the network is built) and non-finite normalisation are refused by Check(), so by LoadModel.
TEST(NetConfig, ValuesBeyondAnyRealUseAreRefused) {
  EXPECT_NO_THROW(testing::TinyNet().Check());
  auto refused = [](auto edit) {
    NetConfig c = testing::TinyNet();
    edit(c);
    EXPECT_THROW(c.Check(), std::invalid_argument);
  };
  refused([](NetConfig& c) { c.head_hidden = 1 << 30; });
  refused([](NetConfig& c) { c.max_points = 1 << 30; });
  refused([](NetConfig& c) { c.image_width = 1 << 20; });
  refused([](NetConfig& c) { c.image_mean[1] = std::numeric_limits<double>::quiet_NaN(); });
  refused([](NetConfig& c) { c.image_std[0] = std::numeric_limits<double>::infinity(); });
  refused([](NetConfig& c) { c.median_log_lambda[4] = std::numeric_limits<double>::infinity(); });
  EXPECT_THROW(NetConfigFromJson(nlohmann::json{{"head_hidden", 1 << 30}}), std::invalid_argument);
  // A float where an integer belongs: refused, not cast (undefined behaviour for 1e300).
  EXPECT_THROW(NetConfigFromJson(nlohmann::json{{"gnn_dim", 1e300}}), std::invalid_argument);
}

TEST(ModelIo, OneFlippedParameterByteIsRefused) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("uafusion_flip_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  torch::manual_seed(9);
  PoseNet net(testing::TinyNet());
  std::string err;
  ASSERT_TRUE(SaveModel(net, (dir / "m.pt").string(), &err)) << err;
  std::filesystem::copy_file(dir / "m.pt", dir / "flipped.pt",
                             std::filesystem::copy_options::overwrite_existing);
  ASSERT_TRUE(testing::FlipBitOfStoredParameter(dir / "flipped.pt", *net, 33));
  EXPECT_FALSE(LoadModel((dir / "flipped.pt").string(), &err));
  EXPECT_NE(err.find("CRC error"), std::string::npos) << err;    // the zip entry's, first
  EXPECT_TRUE(LoadModel((dir / "m.pt").string(), &err)) << err;  // the intact file loads
  // A whole archive (its CRC-32s right) whose parameters are not those its SHA-256 was taken of.
  {
    torch::manual_seed(10);
    PoseNet other(testing::TinyNet());
    torch::serialize::OutputArchive archive;
    other->save(archive);
    archive.write("uafusion_config", c10::IValue(ToJson(other->config()).dump()));
    archive.write("uafusion_sha256", c10::IValue(StoredModelDigest((dir / "m.pt").string())));
    archive.save_to((dir / "swapped.pt").string());
  }
  EXPECT_FALSE(LoadModel((dir / "swapped.pt").string(), &err));
  EXPECT_NE(err.find("checksum mismatch (uafusion_sha256)"), std::string::npos) << err;
}

// What the model fuzz target found: tiny.pt (its seed) with 15 bytes changed (`cmp -l`) made
// LibTorch's TorchScript type parser die of SIGSEGV while it read the archive, before any check of
// ours ran. The zip structure and CRC-32s are now checked first: libzip finds the local headers
// disagreeing with the directory, and the load is a one-line refusal.
TEST(ModelIo, TheArchiveThatCrashedLibTorchsTypeParserIsRefused) {
  std::ifstream in(std::string(UAFUSION_FUZZ_CORPUS) + "/model/tiny.pt", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  ASSERT_EQ(bytes.size(), 272378u) << "the fuzz seed changed: the offsets below are its";
  const std::pair<size_t, unsigned char> kChanged[] = {
      {47971, 0265},  {188169, 0140}, {200645, 0213}, {200646, 0235}, {200647, 0212},
      {200648, 0235}, {200649, 0227}, {200650, 0353}, {200651, 0234}, {200652, 0227},
      {203553, 0205}, {227235, 0123}, {233657, 0176}, {269856, 0241}, {269857, 0310}};
  for (const auto& [at, value] : kChanged) bytes[at] = static_cast<char>(value);
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("uafusion_typeparser_" + std::to_string(getpid()) + ".pt");
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  std::string err;
  EXPECT_FALSE(LoadModel(path.string(), &err));
  EXPECT_NE(err.find("damaged, or not a LibTorch archive"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  std::filesystem::remove(path);
}

TEST(ModelIo, SaveLoadGivesIdenticalOutputsAndBadFilesAMessage) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("uafusion_model_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  NetConfig c = testing::TinyNet();
  c.uncertainty = UncertaintyMode::kMedian;
  c.median_log_lambda = {1, 2, 3, 4, 5};
  c.gate.choose_minimum = true;  // fusion options that are not the default travel with the file
  c.gate.own_minimum_sigma = false;
  torch::manual_seed(7);
  PoseNet net(c);
  net->eval();
  std::string err;
  ASSERT_TRUE(SaveModel(net, (dir / "m.pt").string(), &err)) << err;
  auto loaded = LoadModel((dir / "m.pt").string(), &err);
  ASSERT_TRUE(loaded) << err;
  EXPECT_EQ(ToJson((*loaded)->config()), ToJson(c));
  EXPECT_TRUE((*loaded)->config().gate.choose_minimum);
  EXPECT_FALSE((*loaded)->config().gate.own_minimum_sigma);
  // A config without the key (every model saved before it) gets the default.
  EXPECT_TRUE(NetConfigFromJson(nlohmann::json::object()).gate.own_minimum_sigma);
  torch::NoGradGuard no_grad;
  const PoseNetInput in = RandomInput(3, 12, c, 8);
  EXPECT_TRUE(torch::equal(net->forward(in).theta, (*loaded)->forward(in).theta));

  EXPECT_FALSE(LoadModel((dir / "none.pt").string(), &err));
  EXPECT_NE(err.find("model file not found"), std::string::npos) << err;
  std::ofstream(dir / "junk.pt") << "junk";
  EXPECT_FALSE(LoadModel((dir / "junk.pt").string(), &err));
  EXPECT_NE(err.find("not a LibTorch archive"), std::string::npos) << err;
  {  // A model written by a build with another config version.
    torch::serialize::OutputArchive archive;
    net->save(archive);
    nlohmann::json j = ToJson(c);
    j["version"] = kNetConfigVersion + 1;
    archive.write("uafusion_config", c10::IValue(j.dump()));
    archive.save_to((dir / "v2.pt").string());
  }
  EXPECT_FALSE(LoadModel((dir / "v2.pt").string(), &err));
  EXPECT_NE(err.find("this build reads version"), std::string::npos) << err;
  {  // Parameters of a different architecture under a valid config.
    NetConfig other = c;
    other.gnn_dim = 8;
    PoseNet small(other);
    torch::serialize::OutputArchive archive;
    small->save(archive);
    archive.write("uafusion_config", c10::IValue(ToJson(c).dump()));
    archive.save_to((dir / "mismatch.pt").string());
  }
  EXPECT_FALSE(LoadModel((dir / "mismatch.pt").string(), &err));
  EXPECT_NE(err.find("do not fit"), std::string::npos) << err;
}

}  // namespace
}  // namespace uafusion
