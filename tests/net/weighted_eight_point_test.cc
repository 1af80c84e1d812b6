#include "uafusion/net/weighted_eight_point.h"

#include <gtest/gtest.h>

#include <random>

#include "torch_util.h"
#include "uafusion/fusion/bayes_fusion.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/net/pose_net.h"
#include "uafusion/train/pose_loss.h"

namespace uafusion {
namespace {

struct Problem {
  PoseVector theta;
  torch::Tensor points;  // [1, N, 4] K-normalized x0 y0 x1 y1, float64
  torch::Tensor inlier;  // [1, N] bool
};

// N points in front of both cameras of a random pose; `outliers` of them with x1 replaced by a
// random position.
Problem MakeProblem(int n, int outliers, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Problem p;
  p.theta << 1.2 + 0.4 * u(rng), 0.3 * u(rng), 0.2 * u(rng), 0.1 * u(rng), 0.1 * u(rng);
  const RelativePose pose = PoseFromTheta(p.theta);
  p.points = torch::zeros({1, n, 4}, torch::kFloat64);
  p.inlier = torch::ones({1, n}, torch::kBool);
  for (int i = 0; i < n; ++i) {
    // The last coordinate drawn first: see util/random.h.
    const double z = 5.0 + 2 * u(rng), y = 1.5 * u(rng);
    const Eigen::Vector3d X(2 * u(rng), y, z);
    const Eigen::Vector3d X1 = pose.R * X + 0.5 * pose.t;
    double x1 = X1.x() / X1.z(), y1 = X1.y() / X1.z();
    if (i < outliers) {
      x1 = 0.5 * u(rng);
      y1 = 0.5 * u(rng);
      p.inlier[0][i] = false;
    }
    p.points[0][i] = torch::tensor({X.x() / X.z(), X.y() / X.z(), x1, y1}, torch::kFloat64);
  }
  return p;
}

torch::Tensor ThetaOf(const torch::Tensor& points, const torch::Tensor& w) {
  const torch::Tensor mask = torch::ones_like(w, torch::kBool);
  const torch::Tensor E = WeightedEightPoint(points, w, mask);
  const EssentialPose pose = DecomposeEssential(E, points, w);
  return ThetaFromRotationTranslation(pose.R, pose.t);
}

double MaxAbsDiff(const torch::Tensor& a, const PoseVector& b) {
  double m = 0;
  for (int k = 0; k < 5; ++k) m = std::max(m, std::abs(a[0][k].item<double>() - b[k]));
  return m;
}

TEST(WeightedEightPoint, RecoversAnExactPose) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const Problem p = MakeProblem(40, 0, seed);
    const torch::Tensor theta = ThetaOf(p.points, torch::ones({1, 40}, torch::kFloat64));
    EXPECT_LT(MaxAbsDiff(theta, p.theta), 1e-7) << seed;
    // E equals [t]x R up to sign.
    const torch::Tensor E = WeightedEightPoint(p.points, torch::ones({1, 40}, torch::kFloat64),
                                               torch::ones({1, 40}, torch::kBool));
    const torch::Tensor E_gt = EssentialFromTheta(
        torch::tensor({p.theta[0], p.theta[1], p.theta[2], p.theta[3], p.theta[4]}, torch::kFloat64)
            .view({1, 5}));
    const double d =
        std::min((E - E_gt).abs().max().item<double>(), (E + E_gt).abs().max().item<double>());
    EXPECT_LT(d, 1e-8) << seed;
  }
}

TEST(WeightedEightPoint, ZeroWeightsRemoveOutliersAndUniformWeightsDoNot) {
  const Problem p = MakeProblem(60, 24, 7);
  const torch::Tensor on_inliers = ThetaOf(p.points, p.inlier.to(torch::kFloat64));
  EXPECT_LT(MaxAbsDiff(on_inliers, p.theta), 1e-7);
  const torch::Tensor uniform = ThetaOf(p.points, torch::ones({1, 60}, torch::kFloat64));
  EXPECT_GT(MaxAbsDiff(uniform, p.theta), 1e-2);  // the control: outliers matter
  // Masked rows count for nothing whatever their weight and content.
  torch::Tensor padded = torch::cat({p.points, 1e3 * torch::ones({1, 5, 4}, torch::kFloat64)}, 1);
  const torch::Tensor w =
      torch::cat({p.inlier.to(torch::kFloat64), torch::ones({1, 5}, torch::kFloat64)}, 1);
  const torch::Tensor mask =
      torch::cat({torch::ones({1, 60}, torch::kBool), torch::zeros({1, 5}, torch::kBool)}, 1);
  const torch::Tensor E = WeightedEightPoint(padded, w, mask);
  const EssentialPose pose = DecomposeEssential(E, padded, w * mask.to(torch::kFloat64));
  EXPECT_LT(MaxAbsDiff(ThetaFromRotationTranslation(pose.R, pose.t), p.theta), 1e-7);
}

TEST(WeightedEightPoint, GradientMatchesFiniteDifferences) {
  const Problem p = MakeProblem(30, 6, 11);
  torch::Tensor w = (0.2 + 0.8 * torch::rand({1, 30}, torch::kFloat64)).requires_grad_(true);
  const torch::Tensor mask = torch::ones({1, 30}, torch::kBool);
  const torch::Tensor c = torch::randn({1, 3, 3}, torch::kFloat64);
  // A function of E that does not depend on its arbitrary sign.
  auto f = [&](const torch::Tensor& weights) {
    return (WeightedEightPoint(p.points, weights, mask) * c).sum().pow(2);
  };
  f(w).backward();
  const torch::Tensor grad = w.grad().clone();
  ASSERT_TRUE(torch::isfinite(grad).all().item<bool>());
  torch::NoGradGuard no_grad;
  const double h = 1e-6;
  for (int i : {0, 3, 10, 29}) {
    torch::Tensor wp = w.detach().clone(), wm = w.detach().clone();
    wp[0][i] += h;
    wm[0][i] -= h;
    const double fd = (f(wp) - f(wm)).item<double>() / (2 * h);
    EXPECT_NEAR(grad[0][i].item<double>(), fd, 1e-5 * std::max(1.0, std::abs(fd))) << i;
  }
}

TEST(WeightedEightPoint, ThetaFromRotationTranslationInvertsPoseFromTheta) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    PoseVector theta;
    theta << 1.5 + 1.4 * u(rng), 3.0 * u(rng), 3.0 * u(rng), 1.4 * u(rng), 3.0 * u(rng);
    const RelativePose pose = PoseFromTheta(theta);
    torch::Tensor R = torch::zeros({1, 3, 3}, torch::kFloat64),
                  t = torch::zeros({1, 3}, torch::kFloat64);
    for (int i = 0; i < 3; ++i) {
      t[0][i] = pose.t[i];
      for (int j = 0; j < 3; ++j) R[0][i][j] = pose.R(i, j);
    }
    EXPECT_LT(MaxAbsDiff(ThetaFromRotationTranslation(R, t), theta), 1e-9) << k;
  }
}

TEST(WeightedEightPoint, FewOrNoPointsGiveAFinitePose) {
  for (int n : {0, 3, 7}) {
    const Problem p = MakeProblem(std::max(n, 1), 0, 5);
    const torch::Tensor points = p.points.slice(1, 0, n);
    const torch::Tensor w = torch::ones({1, n}, torch::kFloat64);
    const torch::Tensor theta = ThetaOf(points, w);
    EXPECT_TRUE(torch::isfinite(theta).all().item<bool>()) << n;
  }
}

TEST(EightPointLoss, LabelsFollowTheTruePoseAndTheLossRewardsThem) {
  const Problem p = MakeProblem(50, 20, 13);
  const torch::Tensor theta_gt =
      torch::tensor({p.theta[0], p.theta[1], p.theta[2], p.theta[3], p.theta[4]}).view({1, 5});
  const torch::Tensor mask = torch::ones({1, 50}, torch::kBool);
  const torch::Tensor points = p.points.to(torch::kFloat32);
  const torch::Tensor good_logits = (p.inlier.to(torch::kFloat32) * 2 - 1) * 8;
  const torch::Tensor E_good = WeightedEightPoint(points, torch::sigmoid(good_logits), mask);
  const torch::Tensor bad_logits = -good_logits;
  const torch::Tensor E_bad = WeightedEightPoint(points, torch::sigmoid(bad_logits), mask);
  const double good =
      EightPointLoss(good_logits, mask, points, E_good, theta_gt, 5e-3, 0.5).item<double>();
  const double bad =
      EightPointLoss(bad_logits, mask, points, E_bad, theta_gt, 5e-3, 0.5).item<double>();
  EXPECT_LT(good, 0.01);  // right labels and (nearly) the true E
  EXPECT_GT(bad, 4.0);    // every label wrong by 8 logits
}

TEST(PoseNet, EightPointHeadLearnsToWeighOutliersDown) {
  NetConfig c = testing::TinyNet();
  c.use_resnet = false;
  c.pose_solver = PoseSolver::kWeightedEightPoint;
  c.inlier_input = false;
  torch::manual_seed(2);
  PoseNet net(c);
  std::vector<Problem> problems;
  for (uint64_t s = 0; s < 8; ++s) problems.push_back(MakeProblem(40, 16, 100 + s));
  PoseNetInput in;
  std::vector<torch::Tensor> pts, th;
  for (const Problem& p : problems) {
    pts.push_back(p.points[0].to(torch::kFloat32));
    th.push_back(torch::tensor({p.theta[0], p.theta[1], p.theta[2], p.theta[3], p.theta[4]}));
  }
  in.points = torch::stack(pts);
  in.mask = torch::ones({8, 40}, torch::kBool);
  const torch::Tensor theta_gt = torch::stack(th).to(torch::kFloat32);
  auto loss_of = [&]() {
    const PoseNetOutput o = net->forward(in);
    return EightPointLoss(o.weight_logits, in.mask, in.points, o.essential, theta_gt, 5e-3, 0.5);
  };
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(3e-3));
  const double before = loss_of().item<double>();
  for (int step = 0; step < 150; ++step) {
    adam.zero_grad();
    torch::Tensor loss = loss_of();
    loss.backward();
    adam.step();
  }
  const double after = loss_of().item<double>();
  EXPECT_LT(after, 0.5 * before);
  const PoseNetOutput o = net->forward(in);
  EXPECT_TRUE(torch::isfinite(o.theta).all().item<bool>());
  EXPECT_TRUE(torch::isfinite(o.log_lambda).all().item<bool>());
  EXPECT_EQ(o.weight_logits.sizes(), (std::vector<int64_t>{8, 40}));
}

// Both heads: theta_d is the circular Bayes fusion of the regression and the eight-point pose by
// their own sigma, so an eight-point fit the uncertainty branch trusts little (here its log lambda
// set to -50 through the last layer's bias) leaves the regression's pose, and one it trusts much
// gives the fit's.
TEST(PoseNet, BothHeadsAreFusedByTheirOwnSigma) {
  NetConfig c = testing::TinyNet();
  c.use_resnet = false;
  c.pose_solver = PoseSolver::kBoth;
  torch::manual_seed(3);
  PoseNet net(c);
  net->eval();
  const Problem p = MakeProblem(40, 8, 7);
  PoseNetInput in;
  in.points = p.points.to(torch::kFloat32);
  in.points = torch::cat({in.points, torch::ones({1, 40, 1})}, -1);  // the inlier flags
  in.mask = torch::ones({1, 40}, torch::kBool);
  const PoseNetOutput o = net->forward(in);
  const FusedPose expected = FusePose(o.theta_eight_point, o.log_lambda_eight_point,
                                      o.theta_regression, o.log_lambda_regression);
  EXPECT_LT((o.theta - expected.theta).abs().max().item<double>(), 1e-6);
  EXPECT_LT((o.log_lambda - expected.log_lambda).abs().max().item<double>(), 1e-6);
  EXPECT_TRUE(o.theta_regression.requires_grad());
  EXPECT_FALSE(o.theta_eight_point.requires_grad());
  auto last = [&]() {
    auto seq = net->named_modules()["uncertainty_head"]->as<torch::nn::Sequential>();
    return (*seq)[seq->size() - 1]->as<torch::nn::Linear>();
  };
  for (const double log_lambda_8 : {-50.0, 50.0}) {
    {
      torch::NoGradGuard no_grad;
      last()->weight.zero_();
      last()->bias.zero_();
      last()->bias.slice(0, 5, 10).fill_(log_lambda_8 - std::log(100.0));
    }
    const PoseNetOutput q = net->forward(in);
    const torch::Tensor& follows = log_lambda_8 < 0 ? q.theta_regression : q.theta_eight_point;
    // The angles compared on the circle (beta and the Euler angles).
    const torch::Tensor d = WrapAngle(q.theta - follows);
    EXPECT_LT(d.abs().max().item<double>(), 1e-5) << log_lambda_8;
  }
}

TEST(NetConfig, EightPointNeedsAGnnAndRoundTrips) {
  NetConfig c;
  c.pose_solver = PoseSolver::kWeightedEightPoint;
  c.inlier_threshold = 2e-3;
  const NetConfig back = NetConfigFromJson(ToJson(c));
  EXPECT_EQ(back.pose_solver, PoseSolver::kWeightedEightPoint);
  EXPECT_EQ(back.inlier_threshold, 2e-3);
  c.point_encoder = PointEncoder::kPointNet;
  EXPECT_THROW(c.Check(), std::invalid_argument);
  // A regression config's JSON has no eight-point fields (its model files stay as they were).
  EXPECT_FALSE(ToJson(NetConfig()).contains("pose_solver"));
}

}  // namespace
}  // namespace uafusion
