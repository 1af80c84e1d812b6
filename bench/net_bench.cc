// Network speed on this machine: inference ms/pair and training pairs/s, at the default config
// and at the paper's (ResNet-34 of width 64, 192x256 images), with the geometric solver on 256
// correspondences measured in the same run as the baseline.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <string>

#include "../tests/torch_util.h"
#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/train/cache_batch.h"
#include "uafusion/train/inference.h"
#include "uafusion/train/pose_step.h"

namespace uafusion {
namespace {

NetConfig Config(int which) {
  NetConfig c;       // 0: the default
  if (which == 1) {  // the paper's
    c.image_width = 256;
    c.image_height = 192;
    c.resnet_depth = 34;
    c.resnet_width = 64;
    c.max_points = 512;
  }
  return c;
}

std::vector<CachedPair> Pairs(int n, const NetConfig& c) {
  std::vector<CachedPair> out;
  for (int i = 0; i < n; ++i) {
    CachedPair p = testing::SyntheticCachedPair(i, 8);
    cv::resize(p.net_image0, p.net_image0, cv::Size(c.image_width, c.image_height));
    cv::resize(p.net_image1, p.net_image1, cv::Size(c.image_width, c.image_height));
    while (static_cast<int>(p.normalized.size()) < c.max_points) {  // a full set of points
      p.normalized.push_back(p.normalized[p.normalized.size() % 10]);
      p.px.push_back(p.px[0]);
      p.inlier.push_back(1);
      p.score.push_back(1.0f);
    }
    out.push_back(p);
  }
  return out;
}

void BM_Inference(benchmark::State& state) {
  torch::set_num_threads(2);
  const NetConfig c = Config(state.range(0));
  PoseNet net(c);
  const CachedPair pair = Pairs(1, c)[0];
  for (auto _ : state) benchmark::DoNotOptimize(EstimateWithNetwork(net, pair));
}

void BM_TrainStep(benchmark::State& state) {
  torch::set_num_threads(2);
  const NetConfig c = Config(state.range(0));
  PoseNet net(c);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-4));
  const std::vector<CachedPair> pairs = Pairs(16, c);
  std::vector<uint64_t> seeds(16, 1);
  for (auto _ : state) {
    const PoseBatch b = MakePoseBatch(pairs, c, &seeds);
    adam.zero_grad();
    const PoseStep s = RunPoseStep(net, b);
    s.loss.backward();
    adam.step();
  }
  state.counters["pairs_per_s"] =
      benchmark::Counter(16.0 * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_GeometricSolver(benchmark::State& state) {
  SyntheticTwoViewOptions o;
  o.num_points = 256;
  o.seed = 4;
  const SyntheticTwoView p = MakeSyntheticTwoView(o);
  const GeometricPoseOptions g;
  for (auto _ : state)
    benchmark::DoNotOptimize(EstimateGeometricPose(p.matches, p.camera0, p.camera1, g));
}

BENCHMARK(BM_GeometricSolver)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Inference)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrainStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred)
        ms_[r.benchmark_name().substr(0, r.benchmark_name().find("/min_time"))] =
            r.GetAdjustedRealTime();
    ConsoleReporter::ReportRuns(runs);
  }
  void PrintRatios() const {
    const auto at = [&](const std::string& n) {
      const auto it = ms_.find(n);
      return it == ms_.end() ? std::nan("") : it->second;
    };
    const double geo = at("BM_GeometricSolver");
    std::printf("\nratios (same run; geometric solver on 256 matches: %.1f ms):\n", geo);
    const char* names[2] = {"default (ResNet-18 w16, 96x128, d=128 x4, 256 points)",
                            "paper   (ResNet-34 w64, 192x256, d=128 x4, 512 points)"};
    for (int k = 0; k < 2; ++k) {
      const double inf = at("BM_Inference/" + std::to_string(k));
      const double step = at("BM_TrainStep/" + std::to_string(k));
      std::printf(
          "%s: inference %.1f ms/pair = %.2fx the geometric solver; training %.1f "
          "pairs/s (batch 16)\n",
          names[k], inf, inf / geo, 16.0 / (step / 1000.0));
    }
  }

 private:
  std::map<std::string, double> ms_;
};

}  // namespace
}  // namespace uafusion

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  uafusion::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
