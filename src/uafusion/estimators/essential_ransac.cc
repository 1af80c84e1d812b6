#include "uafusion/estimators/essential_ransac.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>

#include "uafusion/estimators/lo_ransac.h"
#include "uafusion/geometry/skew.h"
#include "uafusion/geometry/triangulation.h"
#include "uafusion/solvers/essential_decomposition.h"

namespace uafusion {

std::optional<RansacMethod> RansacMethodFromString(const std::string& name) {
  return EnumFromString(kRansacMethodNames, name);
}

std::string ToString(RansacMethod method) { return EnumToString(kRansacMethodNames, method); }

void EssentialRansacOptions::Check() const {
  if (!(threshold_px > 0.0))
    throw std::invalid_argument("EssentialRansacOptions: threshold_px <= 0");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("EssentialRansacOptions: confidence must be in (0, 1)");
  if (max_iterations < 1) throw std::invalid_argument("EssentialRansacOptions: max_iterations < 1");
  if (min_iterations < 1 || min_iterations > lo_max_iterations)
    throw std::invalid_argument(
        "EssentialRansacOptions: need 1 <= min_iterations <= lo_max_iterations");
}

EssentialRansacReport EssentialRansacReport::Configured(const EssentialRansacOptions& options) {
  EssentialRansacReport r;
  r.method = options.method;
  r.threshold_px = options.threshold_px;
  r.confidence = options.confidence;
  return r;
}

EssentialRansacOptions OpenCvDefaultRansacOptions() {
  EssentialRansacOptions o;
  o.method = RansacMethod::kRansac;
  o.threshold_px = 1.0;
  o.confidence = 0.999;
  o.max_iterations = 1000;
  return o;
}

namespace {

// recoverPose's distanceThresh: farther points (in baselines) carry no depth sign.
constexpr double kRecoverPoseMaxDepth = 50.0;

int OpenCvMethod(RansacMethod m) {
  switch (m) {
    case RansacMethod::kRansac:
      return cv::RANSAC;
    case RansacMethod::kLmeds:
      return cv::LMEDS;
    case RansacMethod::kUsacDefault:
      return cv::USAC_DEFAULT;
    case RansacMethod::kUsacMagsac:
      return cv::USAC_MAGSAC;
    case RansacMethod::kUsacAccurate:
      return cv::USAC_ACCURATE;
    case RansacMethod::kLoRansac:
      break;  // not OpenCV's
  }
  return cv::RANSAC;
}

// The normalized matches as OpenCV's solvers take them.
std::vector<cv::Point2d> CvPoints(const std::vector<Eigen::Vector3d>& x) {
  std::vector<cv::Point2d> p(x.size());
  for (size_t i = 0; i < x.size(); ++i) p[i] = {x[i].x(), x[i].y()};
  return p;
}

// decomposeEssentialMat's four factorizations, in its order.
std::array<RelativePose, 4> OpenCvDecompositions(const cv::Mat& E) {
  cv::Mat R1, R2, tc;
  cv::decomposeEssentialMat(E, R1, R2, tc);
  Eigen::Vector3d te;
  cv::cv2eigen(tc, te);
  std::array<RelativePose, 4> c;
  int k = 0;
  for (const cv::Mat& Rc : {R1, R2})
    for (double sign : {1.0, -1.0}) {
      cv::cv2eigen(Rc, c[k].R);
      c[k++].t = sign * te.normalized();
    }
  return c;
}

// Near pure rotation the cheirality test rejects about half of the inliers (or all): their depth
// sign is noise. Chooses among the four factorizations of E the one that puts the most RANSAC
// inliers in front or within the noise of zero parallax. Where several tie (every inlier within
// the noise is common), with `in_front_breaks_ties` the one with the most truly in front wins:
// the refinement's own cheirality test keeps only those, and the first of the order could put
// nearly every point behind a camera (a failure with hundreds of RANSAC inliers). Without it the
// first in the order wins.
void BestDecompositionNearRotation(const std::array<RelativePose, 4>& candidates,
                                   const NormalizedCorrespondences& n,
                                   const std::vector<bool>& ransac_mask, double noise_parallax_deg,
                                   bool in_front_breaks_ties, EssentialRansacResult* result) {
  std::pair<int, int> best{-1, -1};  // (in front or within the noise, in front)
  std::vector<bool> m(n.size());
  for (const RelativePose& cand : candidates) {
    std::pair<int, int> count{0, 0};
    for (size_t i = 0; i < n.size(); ++i) {
      m[i] = false;
      if (!ransac_mask[i]) continue;
      const auto X = TriangulatePointAnyDepth(cand, n.x0[i].head<2>(), n.x1[i].head<2>());
      m[i] = X && (X->in_front || X->parallax_deg < noise_parallax_deg);
      count.first += m[i];
      count.second += in_front_breaks_ties && X && X->in_front;
    }
    if (count > best) {
      best = count;
      result->pose = cand;
      result->inlier_mask = m;
    }
  }
  result->num_inliers = best.first;
}

// The pose whose cheirality test kept in_front of RANSAC's inliers, where it kept enough of them;
// else (near pure rotation) the factorization that BestDecompositionNearRotation chooses. Both
// RANSAC paths end here, each with its own pose, mask and factorization order.
void TakeCheiralPose(const RelativePose& pose, const std::vector<bool>& in_front,
                     const std::array<RelativePose, 4>& factorizations,
                     const NormalizedCorrespondences& n, const std::vector<bool>& ransac_mask,
                     double threshold, bool in_front_breaks_ties, EssentialRansacResult* result) {
  const int good = static_cast<int>(std::count(in_front.begin(), in_front.end(), true));
  if (good < 5 || good < result->num_ransac_inliers / 2) {
    BestDecompositionNearRotation(factorizations, n, ransac_mask, threshold * 180.0 / M_PI,
                                  in_front_breaks_ties, result);
    return;
  }
  result->pose = pose;
  result->inlier_mask = in_front;
  result->num_inliers = good;
}

// OpenCV's findEssentialMat and recoverPose on normalized points; false with result->message
// where it found no model.
bool OpenCvRansacPose(const NormalizedCorrespondences& n, double threshold,
                      const EssentialRansacOptions& options, EssentialRansacResult* result) {
  const std::vector<cv::Point2d> p0 = CvPoints(n.x0), p1 = CvPoints(n.x1);
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat E, mask;
  try {
    E = cv::findEssentialMat(p0, p1, K, OpenCvMethod(options.method), options.confidence, threshold,
                             options.max_iterations, mask);
  } catch (const cv::Exception& e) {
    result->message = std::string("findEssentialMat failed: ") + e.what();
    return false;
  }
  if (E.empty() || E.rows < 3 || mask.empty()) {
    result->message = "RANSAC found no essential matrix (every hypothesis was rejected)";
    return false;
  }
  // findEssentialMat may stack several solutions; recoverPose takes the first 3x3.
  E = E.rowRange(0, 3).clone();
  result->num_ransac_inliers = cv::countNonZero(mask);
  std::vector<bool> ransac_mask(n.size());
  for (size_t i = 0; i < n.size(); ++i) ransac_mask[i] = mask.at<uchar>(static_cast<int>(i)) != 0;
  cv::Mat R, t;
  cv::recoverPose(E, p0, p1, K, R, t, mask);
  RelativePose pose;
  cv::cv2eigen(R, pose.R);
  Eigen::Vector3d te;
  cv::cv2eigen(t, te);
  pose.t = te.normalized();
  std::vector<bool> in_front(n.size());
  for (size_t i = 0; i < n.size(); ++i) in_front[i] = mask.at<uchar>(static_cast<int>(i)) != 0;
  // OpenCV's methods keep the first factorization of a tie, as every documented result with
  // MAGSAC++ (the default until 2026-12-24) was measured: the tie-break moves about 6 near-pure
  // rotations of the 300-400 rendered validation and test pairs there (their t is chance either
  // way; one failure fewer, AUC 0.1-0.4 lower).
  TakeCheiralPose(pose, in_front, OpenCvDecompositions(E), n, ransac_mask, threshold,
                  /*in_front_breaks_ties=*/false, result);
  return true;
}

// The project's LO-RANSAC and recoverPose's test without OpenCV (solvers/
// essential_decomposition.h, 4 ms less at n = 500), all on the same normalized points.
bool OwnRansacPose(const NormalizedCorrespondences& n, double threshold,
                   const EssentialRansacOptions& options, EssentialRansacResult* result) {
  LoRansacOptions o;
  o.threshold_px = options.threshold_px;
  o.confidence = options.confidence;
  o.min_iterations = options.min_iterations;
  o.max_iterations = options.lo_max_iterations;
  o.seed = options.seed;
  const LoRansacResult lo = EstimateEssentialLoRansac(n, o);
  result->report.lo_ransac = lo.report;
  if (!lo.success) {
    result->message = "RANSAC found no essential matrix (no sample gave a model)";
    return false;
  }
  result->num_ransac_inliers = lo.report.num_inliers;
  std::vector<bool> in_front;
  const RelativePose pose =
      MostPointsInFront(lo.E, n.x0, n.x1, lo.inlier_mask, kRecoverPoseMaxDepth, &in_front);
  TakeCheiralPose(pose, in_front, DecomposeEssential(lo.E), n, lo.inlier_mask, threshold,
                  /*in_front_breaks_ties=*/true, result);
  return true;
}

}  // namespace

EssentialRansacResult EstimateEssentialRansac(const Correspondences& matches, const Camera& camera0,
                                              const Camera& camera1,
                                              const EssentialRansacOptions& options) {
  options.Check();
  camera0.Check();
  camera1.Check();
  EssentialRansacResult result;
  result.report = EssentialRansacReport::Configured(options);
  if (matches.size() < 5) {
    result.message = "fewer than 5 matches (" + std::to_string(matches.size()) + ")";
    return result;
  }
  const NormalizedCorrespondences n = NormalizedCorrespondences::Of(matches, camera0, camera1);
  // The threshold in normalized units, for OpenCV and for the parallax of the noise.
  const double threshold =
      options.threshold_px / (0.5 * (camera0.MeanFocal() + camera1.MeanFocal()));
  const bool found = options.method == RansacMethod::kLoRansac
                         ? OwnRansacPose(n, threshold, options, &result)
                         : OpenCvRansacPose(n, threshold, options, &result);
  if (!found) return result;
  if (result.num_inliers < 5) {
    result.message = "too few RANSAC inliers in front of both cameras (" +
                     std::to_string(result.num_inliers) + ")";
    return result;
  }
  result.success = true;
  return result;
}

Eigen::Matrix3d FundamentalFromPose(const Camera& camera0, const Camera& camera1,
                                    const RelativePose& cam1_from_cam0) {
  const Eigen::Matrix3d E = Skew(cam1_from_cam0.t) * cam1_from_cam0.R;
  return camera1.K().inverse().transpose() * E * camera0.K().inverse();
}

std::vector<double> SampsonDistancesPx(const Correspondences& matches, const Camera& camera0,
                                       const Camera& camera1, const RelativePose& pose) {
  const Eigen::Matrix3d F = FundamentalFromPose(camera0, camera1, pose);
  std::vector<double> d(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    const Eigen::Vector3d a = matches.x0[i].homogeneous();
    const Eigen::Vector3d b = matches.x1[i].homogeneous();
    const Eigen::Vector3d Fa = F * a, Ftb = F.transpose() * b;
    const double num = b.dot(Fa);
    const double den = Fa.head<2>().squaredNorm() + Ftb.head<2>().squaredNorm();
    d[i] = den > 0 ? std::abs(num) / std::sqrt(den) : std::numeric_limits<double>::infinity();
  }
  return d;
}

}  // namespace uafusion
