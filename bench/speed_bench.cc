// Speed of the geometric core per pair, for n = 100, 500 and 2000 inliers (25% outliers on
// top), with the baselines measured in the same run:
//   uncertainty (per-point QR Schur complement) vs the normal-equation Schur complement and
//   ceres::Covariance (SPARSE_QR) on the same problem at the same optimum;
//   the whole pipeline vs OpenCV findEssentialMat + recoverPose alone;
//   our LO-RANSAC (estimators/lo_ransac.h, the default) + recoverPose vs OpenCV's RANSAC and
//   MAGSAC++, and the pipeline with MAGSAC++;
//   our BA solver (refine/two_view_lm.h, the default) vs Ceres' DENSE_SCHUR on the same problem
//   from the same start, and the pipeline with Ceres' BA;
//   the minimal 5-point solve (solvers/essential_five_point.h) with the action matrix's real
//   eigenvalues by Sturm roots (the default) and by Eigen's EigenSolver, and OpenCV's
//   findEssentialMat on the same 5 points.
// Ratios to the baselines are printed after the table.
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/calib3d.hpp>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/refine/reprojection_cost.h"
#include "uafusion/solvers/essential_five_point.h"

using namespace uafusion;

namespace {

struct Fixture {
  SyntheticTwoView problem;
  GeometricPoseResult solved;  // the pipeline's result, for BA and uncertainty inputs
  Correspondences inliers;
};

const Fixture& Get(int n_inliers) {
  static std::map<int, Fixture> cache;
  auto it = cache.find(n_inliers);
  if (it != cache.end()) return it->second;
  Fixture f;
  SyntheticTwoViewOptions o;
  o.num_points = static_cast<int>(n_inliers / 0.75);
  o.outlier_ratio = 0.25;
  o.seed = 42;
  f.problem = MakeSyntheticTwoView(o);
  f.solved = EstimateGeometricPose(f.problem.matches, f.problem.camera0, f.problem.camera1,
                                   GeometricPoseOptions{});
  f.inliers = f.problem.matches.Select(f.solved.inlier_mask);
  return cache.emplace(n_inliers, std::move(f)).first->second;
}

void BM_Magsac(benchmark::State& state) {
  const Fixture& f = Get(state.range(0));
  EssentialRansacOptions o;
  o.method = RansacMethod::kUsacMagsac;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        EstimateEssentialRansac(f.problem.matches, f.problem.camera0, f.problem.camera1, o));
}

void BundleAdjustment(benchmark::State& state, BaSolver solver) {
  const Fixture& f = Get(state.range(0));
  // Start from the RANSAC pose with the refined points: one BA as the pipeline's last round runs
  // it.
  const PoseVector start = ThetaFromPose(f.solved.ransac_pose);
  TwoViewBAOptions o;
  o.solver = solver;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        RefineTwoView(f.inliers, f.problem.camera0, f.problem.camera1, start, f.solved.points, o));
}
void BM_BundleAdjustment(benchmark::State& s) { BundleAdjustment(s, BaSolver::kSchurLm); }
void BM_BundleAdjustmentCeres(benchmark::State& s) { BundleAdjustment(s, BaSolver::kCeres); }

void Uncertainty(benchmark::State& state, PointElimination e) {
  const Fixture& f = Get(state.range(0));
  PoseUncertaintyOptions o;
  o.elimination = e;
  for (auto _ : state)
    benchmark::DoNotOptimize(ComputePoseUncertainty(f.inliers, f.problem.camera0, f.problem.camera1,
                                                    f.solved.theta, f.solved.points, o));
}
void BM_UncertaintyQR(benchmark::State& s) { Uncertainty(s, PointElimination::kQR); }
void BM_UncertaintyNormalEquations(benchmark::State& s) {
  Uncertainty(s, PointElimination::kNormalEquations);
}

void BM_CeresCovariance(benchmark::State& state) {
  const Fixture& f = Get(state.range(0));
  const PoseVector& th = f.solved.theta;
  for (auto _ : state) {
    double rot[3] = {th[kYaw], th[kPitch], th[kRoll]}, tr[2] = {th[kAlpha], th[kBeta]};
    std::vector<Eigen::Vector3d> pts = f.solved.points;
    ceres::Problem problem;
    for (size_t i = 0; i < f.inliers.size(); ++i)
      problem.AddResidualBlock(TwoViewReprojectionCost::Create(f.problem.camera0, f.problem.camera1,
                                                               f.inliers.x0[i], f.inliers.x1[i]),
                               nullptr, rot, tr, pts[i].data());
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    ceres::Covariance cov(co);
    const std::vector<std::pair<const double*, const double*>> blocks = {
        {rot, rot}, {rot, tr}, {tr, tr}};
    benchmark::DoNotOptimize(cov.Compute(blocks, &problem));
    double out[4];
    cov.GetCovarianceBlock(tr, tr, out);
    benchmark::DoNotOptimize(out[0]);
  }
}

void Pipeline(benchmark::State& state, const GeometricPoseOptions& o) {
  const Fixture& f = Get(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        EstimateGeometricPose(f.problem.matches, f.problem.camera0, f.problem.camera1, o));
}
void BM_Pipeline(benchmark::State& s) { Pipeline(s, GeometricPoseOptions{}); }
void BM_PipelineMagsac(benchmark::State& s) {
  GeometricPoseOptions o;
  o.ransac.method = RansacMethod::kUsacMagsac;
  Pipeline(s, o);
}
void BM_PipelineCeresBa(benchmark::State& s) {
  GeometricPoseOptions o;
  o.ba.solver = BaSolver::kCeres;
  Pipeline(s, o);
}

void BM_LoRansac(benchmark::State& state) {
  const Fixture& f = Get(state.range(0));
  EssentialRansacOptions o;
  o.method = RansacMethod::kLoRansac;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        EstimateEssentialRansac(f.problem.matches, f.problem.camera0, f.problem.camera1, o));
}

void BM_OpenCvFindEssentialRecoverPose(benchmark::State& state) {
  const Fixture& f = Get(state.range(0));
  const EssentialRansacOptions o = OpenCvDefaultRansacOptions();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        EstimateEssentialRansac(f.problem.matches, f.problem.camera0, f.problem.camera1, o));
}

// 64 five-point samples of the n = 500 problem's true inliers, in normalized coordinates.
struct FivePointSamples {
  std::vector<std::array<Eigen::Vector3d, 5>> x0, x1;
};
const FivePointSamples& Samples() {
  static const FivePointSamples samples = [] {
    const Fixture& f = Get(500);
    FivePointSamples s;
    std::vector<int> inliers;
    for (size_t i = 0; i < f.problem.matches.size(); ++i)
      if (f.problem.is_inlier[i]) inliers.push_back(static_cast<int>(i));
    for (size_t k = 0; k < 64; ++k) {
      std::array<Eigen::Vector3d, 5> a, b;
      for (size_t j = 0; j < 5; ++j) {
        const int i = inliers[(7 * k + 13 * j) % inliers.size()];
        a[j] = f.problem.camera0.Normalize(f.problem.matches.x0[i]).homogeneous();
        b[j] = f.problem.camera1.Normalize(f.problem.matches.x1[i]).homogeneous();
      }
      s.x0.push_back(a);
      s.x1.push_back(b);
    }
    return s;
  }();
  return samples;
}

void FivePoint(benchmark::State& state, ActionEigenvalues method) {
  const FivePointSamples& s = Samples();
  EssentialMatrices solutions;
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SolveEssentialFivePoint(s.x0[k], s.x1[k], &solutions, method));
    k = (k + 1) % s.x0.size();
  }
}
void BM_FivePoint(benchmark::State& s) { FivePoint(s, ActionEigenvalues::kSturm); }
void BM_FivePointEigenSolver(benchmark::State& s) { FivePoint(s, ActionEigenvalues::kEigenSolver); }

// OpenCV's 5-point solver on exactly five points: findEssentialMat returns all its solutions.
void BM_OpenCvFivePoint(benchmark::State& state) {
  const FivePointSamples& s = Samples();
  std::vector<std::vector<cv::Point2d>> p0(s.x0.size()), p1(s.x0.size());
  for (size_t k = 0; k < s.x0.size(); ++k)
    for (int j = 0; j < 5; ++j) {
      p0[k].emplace_back(s.x0[k][j].x(), s.x0[k][j].y());
      p1[k].emplace_back(s.x1[k][j].x(), s.x1[k][j].y());
    }
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cv::findEssentialMat(p0[k], p1[k], K, cv::RANSAC));
    k = (k + 1) % p0.size();
  }
}

#define UAF_SIZES ->Arg(100)->Arg(500)->Arg(2000)->Unit(benchmark::kMillisecond)
BENCHMARK(BM_Magsac) UAF_SIZES;
BENCHMARK(BM_BundleAdjustment) UAF_SIZES;
BENCHMARK(BM_BundleAdjustmentCeres) UAF_SIZES;
BENCHMARK(BM_UncertaintyQR) UAF_SIZES;
BENCHMARK(BM_UncertaintyNormalEquations) UAF_SIZES;
BENCHMARK(BM_CeresCovariance) UAF_SIZES;
BENCHMARK(BM_Pipeline) UAF_SIZES;
BENCHMARK(BM_OpenCvFindEssentialRecoverPose) UAF_SIZES;
BENCHMARK(BM_LoRansac) UAF_SIZES;
BENCHMARK(BM_PipelineMagsac) UAF_SIZES;
BENCHMARK(BM_PipelineCeresBa) UAF_SIZES;
BENCHMARK(BM_FivePoint)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FivePointEigenSolver)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvFivePoint)->Unit(benchmark::kMicrosecond);

// Keeps each run's time per iteration so that ratios can be printed at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred)
        ms_[r.benchmark_name()] = r.GetAdjustedRealTime() * Milliseconds(r.time_unit);
    ConsoleReporter::ReportRuns(runs);
  }
  // A run's time in ms; NaN where it did not run (filtered out).
  double Ms(const std::string& name) const {
    const auto it = ms_.find(name);
    return it == ms_.end() ? std::nan("") : it->second;
  }
  static double Milliseconds(benchmark::TimeUnit unit) {
    switch (unit) {
      case benchmark::kSecond:
        return 1e3;
      case benchmark::kMillisecond:
        return 1.0;
      case benchmark::kMicrosecond:
        return 1e-3;
      default:
        return 1e-6;  // nanoseconds
    }
  }
  void PrintRatios() const {
    std::printf("\nratios (same run):\n");
    const auto us = [&](const char* name) { return 1e3 * Ms(name); };
    std::printf(
        "five-point solve %.2f us (Sturm roots) | with EigenSolver %.2f us = %.2fx | OpenCV "
        "findEssentialMat on 5 points %.1f us = %.1fx\n",
        us("BM_FivePoint"), us("BM_FivePointEigenSolver"),
        us("BM_FivePointEigenSolver") / us("BM_FivePoint"), us("BM_OpenCvFivePoint"),
        us("BM_OpenCvFivePoint") / us("BM_FivePoint"));
    for (int n : {100, 500, 2000}) {
      const auto at = [&](const char* name) {
        return Ms(std::string(name) + "/" + std::to_string(n));
      };
      const double qr = at("BM_UncertaintyQR");
      std::printf(
          "n=%4d  uncertainty %.3f ms | ceres::Covariance / ours %.1fx | normal-equations / ours "
          "%.2fx | "
          "pipeline %.1f ms = %.2fx OpenCV findEssentialMat+recoverPose (%.1f ms)\n",
          n, qr, at("BM_CeresCovariance") / qr, at("BM_UncertaintyNormalEquations") / qr,
          at("BM_Pipeline"), at("BM_Pipeline") / at("BM_OpenCvFindEssentialRecoverPose"),
          at("BM_OpenCvFindEssentialRecoverPose"));
      const double cv = at("BM_OpenCvFindEssentialRecoverPose");
      std::printf(
          "n=%4d  lo-ransac (ours) + recoverPose %.2f ms: OpenCV RANSAC / ours %.1fx, MAGSAC++ / "
          "ours "
          "%.1fx | pipeline with MAGSAC++ %.1f ms = %.2fx OpenCV findEssentialMat+recoverPose\n",
          n, at("BM_LoRansac"), cv / at("BM_LoRansac"), at("BM_Magsac") / at("BM_LoRansac"),
          at("BM_PipelineMagsac"), at("BM_PipelineMagsac") / cv);
      const double ba = at("BM_BundleAdjustment");
      std::printf(
          "n=%4d  BA (ours) %.2f ms: Ceres / ours %.1fx | pipeline with Ceres' BA %.1f ms = %.2fx "
          "OpenCV findEssentialMat+recoverPose; with ours / with Ceres' %.2fx\n",
          n, ba, at("BM_BundleAdjustmentCeres") / ba, at("BM_PipelineCeresBa"),
          at("BM_PipelineCeresBa") / cv, at("BM_Pipeline") / at("BM_PipelineCeresBa"));
    }
  }

 private:
  std::map<std::string, double> ms_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
