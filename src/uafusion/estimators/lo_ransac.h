// LO-RANSAC for the essential matrix on the project's own 5-point solver (solvers/): MSAC scoring
// of the Sampson error in pixels, PROSAC ordering by match score, local optimization (Gauss-Newton
// on the Sampson error of the inliers of each sample's model that beats the best unrefined model
// so far, re-selected a few rounds; the refined best is kept apart), the standard adaptive
// stopping rule, and an exact early exit from scoring a hypothesis once its partial cost exceeds
// the bar it must beat. Deterministic for a seed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "uafusion/estimators/normalized_correspondences.h"
#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"

namespace uafusion {

struct LoRansacOptions {
  double threshold_px = 1.0;   // inlier threshold and MSAC truncation on the Sampson error, pixels
  double confidence = 0.9999;  // stop once an all-inlier sample was drawn with this probability
  int min_iterations = 100;    // samples drawn at least: the rule trusts an early inlier ratio
  int max_iterations = 100000;  // samples drawn at most (PoseLib's cap): at a low inlier share
                                // the rule asks for more than 10,000, and a sample costs ~15 us
  int lo_rounds = 4;            // inlier re-selection rounds of one local optimization
  int lo_steps = 5;             // Gauss-Newton steps per round
  double lo_threshold_factor = 4.0;  // the first round selects within this x threshold, the last
                                     // within the threshold: a rough model's basin is widened
                                     // enough to reach a neighbouring, lower one (2x could not)
  bool prosac = true;  // draw the best-scored matches first (PROSAC) where the scores differ
  int prosac_growth = 10000;  // samples over which PROSAC's prefix grows to every match (its T_N;
                              // kept apart from max_iterations, so the cap leaves the order alone)
  bool sample_cheirality = true;  // drop a model unless its 5 points can lie in front of both
                                  // cameras (else a non-physical E may win on few inliers)
  bool optimize_against_minimal = true;  // optimize locally each sample's model that beats the
                                         // best unrefined one (as PoseLib does), not only one that
                                         // beats the refined best: a refined local minimum then
                                         // cannot hide a better basin (DTU, see docs/results.md)
  uint64_t seed = 0;              // every random draw comes from this

  void Check() const;
};

struct LoRansacReport {
  int iterations = 0;           // samples drawn
  int models = 0;               // essential matrices scored (up to 10 a sample, those that
                                // pass the sample's cheirality test)
  int local_optimizations = 0;  // runs of the local optimization
  int num_inliers = 0;          // of the final model, within threshold_px
  double cost = 0.0;            // its MSAC cost, pixels^2 (sum of min(d^2, threshold^2))
  double ms = 0.0;              // wall time
  bool prosac = false;          // the scores differed and PROSAC ordered the draws
};

struct LoRansacResult {
  bool success = false;  // false: fewer than 5 matches, or no sample gave a model
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();  // in normalized coordinates, x1^T E x0 = 0
  std::vector<bool> inlier_mask;                // Sampson error within threshold_px
  LoRansacReport report;
};

LoRansacResult EstimateEssentialLoRansac(const NormalizedCorrespondences& matches,
                                         const LoRansacOptions& options);
// The same on pixel matches, normalized by the cameras first.
LoRansacResult EstimateEssentialLoRansac(const Correspondences& matches, const Camera& camera0,
                                         const Camera& camera1, const LoRansacOptions& options);

// The standard stopping rule: the samples needed so that one is all inliers with probability
// `confidence`, for an inlier ratio w: log(1 - confidence) / log(1 - w^sample_size), rounded up.
// Returns max_iterations where w^sample_size underflows or w = 0.
int RansacIterationsNeeded(double inlier_ratio, int sample_size, double confidence,
                           int max_iterations);

// The PROSAC schedule (Chum and Matas 2005): draws sample_size indices of [0, n) from a growing
// prefix of a list ordered best first, reaching uniform sampling over all n by growth_limit draws.
// Not progressive: uniform over all n from the first draw (plain RANSAC).
class ProsacSampler {
 public:
  ProsacSampler(int n, int sample_size, int growth_limit, uint64_t seed, bool progressive = true);
  void Draw(std::vector<int>* sample);  // the next sample, distinct indices
  int prefix() const { return prefix_; }

 private:
  void DrawDistinct(int count, int from, std::vector<int>* sample);
  int n_, m_, prefix_, t_ = 0;
  bool progressive_;
  double T_n_ = 0.0, T_prime_ = 1.0;
  uint64_t state_;
};

}  // namespace uafusion
