// Labelled problems for fitting and checking a SigmaCorrection (pipeline/sigma_correction.h):
// seeded correspondence-level samples (data/correspondence_generator.h) solved by the geometric
// solver with its first-order sigma, each kept with the features, the errors and the information
// the fit and its report need.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "uafusion/data/correspondence_generator.h"
#include "uafusion/pipeline/sigma_correction.h"

namespace uafusion {

struct SigmaFitProblem {
  uint64_t seed = 0;  // DrawCorrespondenceSample's
  CorrespondenceMotion motion = CorrespondenceMotion::kHandheld;
  bool ok = false;  // the solver gave a pose; nothing below is set otherwise
  TwoViewConfiguration configuration = TwoViewConfiguration::kUndefined;
  bool plane_model = false;  // the plane model was taken: its sigma is not corrected (below)
  PoseVector error = PoseVector::Zero();               // ThetaDifference(truth, estimate), radians
  PoseMatrix information = PoseMatrix::Zero();         // first-order S
  double parallax_snr = std::numeric_limits<double>::quiet_NaN();  // the result's (floor's rho)
  std::array<SigmaFeatures, kNumPoseParams> features;  // GeometricSigmaFeatures per parameter
};

struct SigmaFitProblemOptions {
  int64_t count = 4000;              // problems, drawn from CorrespondenceSampleSeed(seed, i)
  uint64_t seed = 7000;              // not a training-cache seed (gencorr's default is 0)
  int num_threads = 2;               // solver threads
  CorrespondenceSceneOptions scene;  // the problems' distribution
  GeometricPoseOptions geometric;    // the solver (its sigma_correction is ignored: first order)
  void Check() const;
};

// The problems in index order (deterministic for the options, whatever the thread count).
// progress(done, total) is called from the workers, under a lock.
std::vector<SigmaFitProblem> SolveSigmaFitProblems(
    const SigmaFitProblemOptions& options,
    const std::function<void(int64_t, int64_t)>& progress = {});

// The fitting samples of parameter k over the problems that succeeded with the free-point model
// (the correction leaves the plane model's sigma alone: see SigmaCorrection::SigmaScale).
std::vector<SigmaSample> SigmaSamplesOf(const std::vector<SigmaFitProblem>& problems, int k);

// The correction's sigma factors for one problem.
PoseVector SigmaScaleOf(const SigmaCorrection& c, const SigmaFitProblem& p);

}  // namespace uafusion

namespace uafusion {

// How honest sigma is on problems that succeeded, with the correction applied (an empty one: the
// first-order sigma), per configuration ("all", "general", "planar", "low_parallax", and
// "plane_model": those the plane model was taken on): problems,
// per parameter the share within 1 and 2 sigma and the median z^2, and the NEES e^T S' e (mean,
// median; 5 for an honest sigma) with S' = D^-1 S D^-1.
nlohmann::json SigmaCoverageReport(const std::vector<SigmaFitProblem>& problems,
                                   const SigmaCorrection& correction);

}  // namespace uafusion
