#include "uafusion/data/sigma_fit_problems.h"

#include <mutex>
#include <stdexcept>

#include "uafusion/eval/sigma_calibration.h"
#include "uafusion/util/parallel_for.h"
#include "uafusion/util/statistics.h"

namespace uafusion {

void SigmaFitProblemOptions::Check() const {
  if (count < 0) throw std::invalid_argument("SigmaFitProblemOptions: count < 0");
  if (num_threads < 1) throw std::invalid_argument("SigmaFitProblemOptions: num_threads < 1");
  scene.Check();
  geometric.Check();
}

namespace {

SigmaFitProblem SolveOne(const SigmaFitProblemOptions& o, const GeometricPoseOptions& first_order,
                         int64_t index) {
  SigmaFitProblem p;
  p.seed = CorrespondenceSampleSeed(o.seed, index);
  const CorrespondenceSample s = DrawCorrespondenceSample(o.scene, p.seed);
  p.motion = s.motion;
  const GeometricPoseResult r = EstimateGeometricPose(s.matches, s.camera0, s.camera1, first_order);
  p.ok = r.ok() && r.uncertainty.valid;
  if (!p.ok) return p;
  p.configuration = r.configuration;
  p.plane_model = r.planar_model_taken;
  p.error = ThetaDifference(ThetaFromPose(s.cam1_from_cam0), r.theta);
  p.information = r.uncertainty.information;
  p.parallax_snr = r.parallax_snr;
  for (int k = 0; k < kNumPoseParams; ++k) p.features[k] = GeometricSigmaFeatures(r, k);
  return p;
}

}  // namespace

std::vector<SigmaFitProblem> SolveSigmaFitProblems(
    const SigmaFitProblemOptions& o, const std::function<void(int64_t, int64_t)>& progress) {
  o.Check();
  GeometricPoseOptions first_order = o.geometric;
  if (o.num_threads > 1) first_order.num_threads = 1;  // the problems run side by side already
  first_order.sigma_correction = SigmaCorrection();
  std::vector<SigmaFitProblem> out(static_cast<size_t>(o.count));
  std::mutex mu;
  int64_t done = 0;
  ParallelFor(o.count, o.num_threads, [&](int64_t i) {
    out[static_cast<size_t>(i)] = SolveOne(o, first_order, i);
    std::lock_guard<std::mutex> lock(mu);
    ++done;
    if (progress) progress(done, o.count);
  });
  return out;
}

std::vector<SigmaSample> SigmaSamplesOf(const std::vector<SigmaFitProblem>& problems, int k) {
  std::vector<SigmaSample> samples;
  for (const SigmaFitProblem& p : problems) {
    if (!p.ok || p.plane_model) continue;
    const double e = p.error[k];
    // z^2 with the first-order sigma: sigma_k^2 = 1 / lambda_k (the feature's own log sigma).
    const double log_sigma = p.features[k][kSigmaFeatures - 1];
    samples.push_back({p.features[k], e * e * std::exp(-2.0 * log_sigma), p.parallax_snr});
  }
  return samples;
}

PoseVector SigmaScaleOf(const SigmaCorrection& c, const SigmaFitProblem& p) {
  return p.plane_model ? PoseVector::Ones() : c.SigmaScale(p.features, p.parallax_snr);
}

namespace {

nlohmann::json GroupReport(const std::vector<const SigmaFitProblem*>& group,
                           const SigmaCorrection& c) {
  std::vector<double> nees;
  std::array<std::vector<double>, kNumPoseParams> z;
  for (const SigmaFitProblem* p : group) {
    const PoseVector inv_s = SigmaScaleOf(c, *p).cwiseInverse();
    const PoseMatrix info = inv_s.asDiagonal() * p->information * inv_s.asDiagonal();
    nees.push_back(p->error.dot(info * p->error));
    for (int k = 0; k < kNumPoseParams; ++k) {
      const double lambda = 1.0 / std::exp(2.0 * p->features[k][kSigmaFeatures - 1]);
      z[k].push_back(p->error[k] * std::sqrt(lambda) * inv_s[k]);
    }
  }
  nlohmann::json params = nlohmann::json::array();
  for (int k = 0; k < kNumPoseParams; ++k) {
    std::vector<double> z2;
    for (double v : z[k]) z2.push_back(v * v);
    params.push_back({{"within_1", ShareWithin(z[k], 1.0)},
                      {"within_2", ShareWithin(z[k], 2.0)},
                      {"median_z2", z2.empty() ? 0.0 : Median(z2)}});
  }
  return {{"problems", group.size()},
          {"nees_mean", nees.empty() ? 0.0 : Mean(nees)},
          {"nees_median", nees.empty() ? 0.0 : Median(nees)},
          {"parameters", params}};
}

}  // namespace

nlohmann::json SigmaCoverageReport(const std::vector<SigmaFitProblem>& problems,
                                   const SigmaCorrection& c) {
  nlohmann::json out = nlohmann::json::object();
  for (const std::string name : {"all", "general", "planar", "low_parallax", "plane_model"}) {
    std::vector<const SigmaFitProblem*> group;
    for (const SigmaFitProblem& p : problems)
      if (p.ok && (name == "all" || ToString(p.configuration) == name ||
                   (name == "plane_model" && p.plane_model)))
        group.push_back(&p);
    out[name] = GroupReport(group, c);
  }
  return out;
}

}  // namespace uafusion
