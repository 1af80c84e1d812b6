// The weighted eight-point head's ceiling on a training cache (NetConfig::pose_solver): the mean
// translation and rotation errors, on the rows where geometry succeeded, of the eight-point pose
// with the true inliers as weights (Sampson distance under the ground truth below the model's
// inlier_threshold), with the solver's inlier flags as weights, with the model's learned weights
// (the network's theta_d), and of the geometric pose, all on the same subset of correspondences
// the network sees. So it separates what the head could reach from what the weights give. With
// pose_solver regression_and_eight_point, each head's pose and their fusion too.
//   eight_point_bench --model M.pt --cache C.h5 [--rows N]
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "uafusion/data/training_cache.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/net/model_io.h"
#include "uafusion/net/weighted_eight_point.h"
#include "uafusion/train/cache_batch.h"

namespace uafusion {
namespace {

PoseVector Vec(const torch::Tensor& t) {
  PoseVector v;
  for (int k = 0; k < 5; ++k) v[k] = t[k].item<double>();
  return v;
}

// Mean errors in degrees, t as eval's min(e, 180 - e).
struct Sums {
  double t = 0, R = 0;
  void Add(const torch::Tensor& theta, const torch::Tensor& theta_gt) {
    const RelativePose a = PoseFromTheta(Vec(theta)), b = PoseFromTheta(Vec(theta_gt));
    const double et = TranslationAngleErrorDeg(a.t, b.t);
    t += std::min(et, 180.0 - et);
    R += RotationErrorDeg(a.R, b.R);
  }
};

torch::Tensor EightPointTheta(const PoseBatch& b, const torch::Tensor& weights) {
  const torch::Tensor E = WeightedEightPoint(b.input.points, weights, b.input.mask);
  const EssentialPose pose = DecomposeEssential(E, b.input.points, weights);
  return ThetaFromRotationTranslation(pose.R, pose.t);
}

int Run(const std::string& model_path, const std::string& cache_path, int rows) {
  std::string error;
  std::optional<PoseNet> net = LoadModel(model_path, &error);
  std::optional<TrainingCacheReader> cache = TrainingCacheReader::Open(cache_path, &error);
  if (!net || !cache) {
    std::fprintf(stderr, "eight_point_bench: %s\n", error.c_str());
    return 1;
  }
  const NetConfig& c = (*net)->config();
  if (!c.eight_point_head()) {
    std::fprintf(stderr, "eight_point_bench: %s has no eight-point head\n", model_path.c_str());
    return 1;
  }
  (*net)->eval();
  torch::NoGradGuard no_grad;
  const bool both = c.pose_solver == PoseSolver::kBoth;
  Sums oracle, flags, learned, geometric, regression_head, eight_point_head;
  int n = 0;
  const int64_t total = rows > 0 ? std::min<int64_t>(rows, cache->size()) : cache->size();
  for (int64_t i = 0; i < total; ++i) {
    std::optional<CachedPair> pair = cache->Read(i, &error);
    if (!pair) {
      std::fprintf(stderr, "eight_point_bench: %s\n", error.c_str());
      return 1;
    }
    if (!pair->geometry_ok()) continue;
    const PoseBatch b = MakePoseBatch(std::vector<CachedPair>{*pair}, c, nullptr);
    const torch::Tensor truth = TrueInliers(b.theta_gt, b.input.points, c.inlier_threshold);
    // The flags the network saw (column 4 of its points).
    const torch::Tensor solver = b.input.points.select(2, 4).to(torch::kFloat64);
    oracle.Add(EightPointTheta(b, truth)[0], b.theta_gt[0]);
    if (c.inlier_input) flags.Add(EightPointTheta(b, solver)[0], b.theta_gt[0]);
    const PoseNetOutput out = (*net)->forward(b.input);
    learned.Add(out.theta[0], b.theta_gt[0]);
    if (both) regression_head.Add(out.theta_regression[0], b.theta_gt[0]);
    if (both) eight_point_head.Add(out.theta_eight_point[0], b.theta_gt[0]);
    geometric.Add(b.theta_g[0], b.theta_gt[0]);
    ++n;
  }
  std::printf("%s: %d rows where geometry succeeded (of %lld read)\n", cache_path.c_str(), n,
              static_cast<long long>(total));
  std::printf("%-36s %10s %10s\n", "pose", "t mean", "R mean");
  auto line = [n](const char* name, const Sums& s) {
    std::printf("%-36s %10.2f %10.2f\n", name, s.t / n, s.R / n);
  };
  line("eight-point, true inliers", oracle);
  if (c.inlier_input) line("eight-point, solver's inlier flags", flags);
  if (both) {
    line("regression head", regression_head);
    line("eight-point, learned weights", eight_point_head);
    line("both heads fused (dnn)", learned);
  } else {
    line("eight-point, learned weights (dnn)", learned);
  }
  line("geometric (5-point, BA)", geometric);
  return 0;
}

}  // namespace
}  // namespace uafusion

int main(int argc, char** argv) {
  CLI::App app("The weighted eight-point head's ceiling on a training cache");
  std::string model, cache;
  int rows = 0;
  app.add_option("--model", model, "A model with an eight-point head (pose_solver)")->required();
  app.add_option("--cache", cache, "A training cache (prepare or gencorr)")->required();
  app.add_option("--rows", rows, "Read at most this many rows (0: all)");
  CLI11_PARSE(app, argc, argv);
  return uafusion::Run(model, cache, rows);
}
