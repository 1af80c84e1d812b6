// How honest a sigma is: z-scores of errors against their predicted sigma, the share of errors
// within k sigma against a Gaussian's (the reliability diagram), and a robust per-parameter scale
// of sigma fitted to labelled data (what `uafusion calibrate` stores).
//
// Conventions: z = e / sigma = e * sqrt(lambda), with e the wrapped error of one pose parameter
// (ThetaDifference) and lambda its inverse variance. A Gaussian gives P(|z| <= k) = erf(k / sqrt
// 2): 68.3% within 1 sigma, 95.4% within 2, and median z^2 = 0.4549 (the median of chi^2 with 1
// dof).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

inline constexpr double kMedianChiSquare1 = 0.45493642311957283;  // chi2.ppf(0.5, df=1)

// P(|z| <= k) for a standard normal z.
double NormalCoverage(double k);
// The k with NormalCoverage(k) = p, for p in (0, 1).
double NormalQuantileForCoverage(double p);

// The coverage levels of the reliability diagram: 0.1, 0.2, ..., 0.9 and 0.95.
std::vector<double> ReliabilityLevels();

// The share of |z| within NormalQuantileForCoverage(level), for each level; NaN without samples.
std::vector<double> ObservedCoverage(const std::vector<double>& z,
                                     const std::vector<double>& levels);
// The share of |z| <= k; NaN without samples.
double ShareWithin(const std::vector<double>& z, double k);

// The factor s by which sigma must be multiplied so that the median of (z / s)^2 is a Gaussian's:
// s = sqrt(median(z^2) / kMedianChiSquare1). The median ignores up to half of the samples, so
// gross failures do not decide it. NaN without samples; a finite positive number otherwise (z = 0
// everywhere gives the smallest positive double's root, not 0).
double FitSigmaScale(const std::vector<double>& z);

// Per-parameter scales of sigma fitted on a user's labelled pairs (`uafusion calibrate`), stored
// in the model file with the data they came from. A calibrated inverse variance is
// lambda / scale^2. By default only the reported sigma change: the fusion keeps its weights w
// (and the pose its value), its sigma is that of the weighted mean under the calibrated branches
// (fusion/corrected_fusion.h), and the fused scale corrects what remains. With `reweight`, the
// geometric and network scales apply before the fusion (Bayes' rule wants honest inputs, so the
// weights change) and the fused scale corrects what remains. Reweighting is only as good as the
// data it was fitted on: fitted on one domain and used on another it can move the weight to the
// wrong branch (docs/results.md measures it).
struct SigmaCalibration {
  PoseVector geometric_scale = PoseVector::Ones();  // of sigma_g, per parameter
  PoseVector network_scale = PoseVector::Ones();    // of sigma_d
  PoseVector fused_scale = PoseVector::Ones();      // of sigma_f where geometry gave a pose (where
                                                    // it gave none sigma_f is the network's)
  // of sigma_d where geometry gave no pose, fitted apart (`calibrate --network-per-regime`): there
  // the network is on its own, on the pairs geometry finds hard, and one scale for both regimes
  // is decided by the many pairs where geometry works. Absent: network_scale everywhere.
  std::optional<PoseVector> network_scale_without_geometry;
  bool reweight = false;  // the branch scales also change the fusion weights (see above)
  std::string source;     // the pairs or dataset it was fitted on
  // The geometric sigma its geometric and fused scales were fitted on (io/calibration_geometry.h
  // writes and compares them): the --ransac name, and the sigma correction ("sha256:" and its
  // file's checksum, or "none" / "none, unscaled"). Empty: not recorded (files from before them).
  std::string geometric_ransac;
  std::string geometric_sigma_correction;
  int fit_pairs = 0;      // pairs in the fitting split
  nlohmann::json report = nlohmann::json::object();  // coverage before/after on the held-out split

  void Check() const;  // throws on a scale that is not finite and positive
  // The scale of sigma_d on a pair where geometry gave a pose (geometry_ok) or did not.
  const PoseVector& NetworkScale(bool geometry_ok) const {
    return !geometry_ok && network_scale_without_geometry ? *network_scale_without_geometry
                                                          : network_scale;
  }
};

// lambda / scale^2 per parameter; 0 stays 0 (a failed or unobservable parameter).
PoseVector ScaleInverseVariances(const PoseVector& lambda, const PoseVector& sigma_scale);

nlohmann::json ToJson(const SigmaCalibration& c);
// Throws std::invalid_argument naming the field on a malformed object.
SigmaCalibration SigmaCalibrationFromJson(const nlohmann::json& j);

}  // namespace uafusion
