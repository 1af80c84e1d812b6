#include "uafusion/estimators/essential_ransac.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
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
  if (min_iterations < 1 || min_iterations > max_iterations)
    throw std::invalid_argument(
        "EssentialRansacOptions: need 1 <= min_iterations <= max_iterations");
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

// The matches in each camera's normalized coordinates (K^-1 x), as OpenCV's solvers take them.
void NormalizedPoints(const Correspondences& m, const Camera& c0, const Camera& c1,
                      std::vector<cv::Point2d>* p0, std::vector<cv::Point2d>* p1) {
  p0->resize(m.size());
  p1->resize(m.size());
  for (size_t i = 0; i < m.size(); ++i) {
    const Eigen::Vector2d a = c0.Normalize(m.x0[i]);
    const Eigen::Vector2d b = c1.Normalize(m.x1[i]);
    (*p0)[i] = {a.x(), a.y()};
    (*p1)[i] = {b.x(), b.y()};
  }
}

// Near pure rotation recoverPose's cheirality test rejects about half of the inliers (or all):
// their depth sign is noise. Chooses among the four decompositions of E the one that puts the
// most RANSAC inliers in front or within the noise of zero parallax.
void BestDecompositionNearRotation(const cv::Mat& E, const std::vector<cv::Point2d>& p0,
                                   const std::vector<cv::Point2d>& p1, const cv::Mat& ransac_mask,
                                   double noise_parallax_deg, EssentialRansacResult* result) {
  const size_t n = p0.size();
  cv::Mat R1, R2, tc;
  cv::decomposeEssentialMat(E, R1, R2, tc);
  int best = -1;
  for (const cv::Mat& Rc : {R1, R2})
    for (double sign : {1.0, -1.0}) {
      RelativePose cand;
      cv::cv2eigen(Rc, cand.R);
      Eigen::Vector3d te;
      cv::cv2eigen(tc, te);
      cand.t = sign * te.normalized();
      std::vector<bool> m(n, false);
      int count = 0;
      for (size_t i = 0; i < n; ++i) {
        if (!ransac_mask.at<uchar>(static_cast<int>(i))) continue;
        const auto X = TriangulatePointAnyDepth(cand, {p0[i].x, p0[i].y}, {p1[i].x, p1[i].y});
        m[i] = X && (X->in_front || X->parallax_deg < noise_parallax_deg);
        count += m[i];
      }
      if (count > best) {
        best = count;
        result->pose = cand;
        result->inlier_mask = m;
      }
    }
  result->num_inliers = best;
}

// The cheirality test on E: OpenCV's recoverPose, or for our own RANSAC the same test without
// OpenCV (solvers/essential_decomposition.h, 4 ms less at n = 500). Where it keeps too few of
// RANSAC's inliers (near pure rotation), the decomposition that fits best instead.
void RecoverPose(const cv::Mat& E, const std::vector<cv::Point2d>& p0,
                 const std::vector<cv::Point2d>& p1, cv::Mat mask, double threshold, bool own,
                 EssentialRansacResult* result) {
  const size_t n = p0.size();
  const cv::Mat ransac_mask = mask.clone();
  result->inlier_mask.assign(n, false);
  RelativePose pose;
  int good = 0;
  if (own) {
    std::vector<Eigen::Vector3d> x0(n), x1(n);
    std::vector<bool> m(n);
    for (size_t i = 0; i < n; ++i) {
      x0[i] = {p0[i].x, p0[i].y, 1.0};
      x1[i] = {p1[i].x, p1[i].y, 1.0};
      m[i] = mask.at<uchar>(static_cast<int>(i)) != 0;
    }
    Eigen::Matrix3d Ee;
    cv::cv2eigen(E, Ee);
    std::vector<bool> in_front;
    pose = MostPointsInFront(Ee, x0, x1, m, kRecoverPoseMaxDepth, &in_front);
    for (size_t i = 0; i < n; ++i) mask.at<uchar>(static_cast<int>(i)) = in_front[i] ? 1 : 0;
    good = cv::countNonZero(mask);
  } else {
    cv::Mat R, t;
    good = cv::recoverPose(E, p0, p1, cv::Mat::eye(3, 3, CV_64F), R, t, mask);
    cv::cv2eigen(R, pose.R);
    Eigen::Vector3d te;
    cv::cv2eigen(t, te);
    pose.t = te.normalized();
  }
  if (good >= 5 && good >= result->num_ransac_inliers / 2) {
    result->pose = pose;
    for (size_t i = 0; i < n; ++i)
      result->inlier_mask[i] = mask.at<uchar>(static_cast<int>(i)) != 0;
    result->num_inliers = good;
  } else {
    BestDecompositionNearRotation(E, p0, p1, ransac_mask, threshold * 180.0 / M_PI, result);
  }
}

// OpenCV's findEssentialMat on normalized points; false with result->message on failure.
bool OpenCvRansac(const std::vector<cv::Point2d>& p0, const std::vector<cv::Point2d>& p1,
                  double threshold, const EssentialRansacOptions& options, cv::Mat* E,
                  cv::Mat* mask, EssentialRansacResult* result) {
  try {
    *E = cv::findEssentialMat(p0, p1, cv::Mat::eye(3, 3, CV_64F), OpenCvMethod(options.method),
                              options.confidence, threshold, options.max_iterations, *mask);
  } catch (const cv::Exception& e) {
    result->message = std::string("findEssentialMat failed: ") + e.what();
    return false;
  }
  if (E->empty() || E->rows < 3 || mask->empty()) {
    result->message = "RANSAC found no essential matrix (every hypothesis was rejected)";
    return false;
  }
  return true;
}

// The project's LO-RANSAC, its model and mask in OpenCV's form for recoverPose.
bool OwnRansac(const Correspondences& matches, const Camera& camera0, const Camera& camera1,
               const EssentialRansacOptions& options, cv::Mat* E, cv::Mat* mask,
               EssentialRansacResult* result) {
  LoRansacOptions o;
  o.threshold_px = options.threshold_px;
  o.confidence = options.confidence;
  o.min_iterations = options.min_iterations;
  o.max_iterations = options.max_iterations;
  o.seed = options.seed;
  const LoRansacResult lo = EstimateEssentialLoRansac(matches, camera0, camera1, o);
  result->iterations = lo.report.iterations;
  if (!lo.success) {
    result->message = "RANSAC found no essential matrix (no sample gave a model)";
    return false;
  }
  cv::eigen2cv(lo.E, *E);
  *mask = cv::Mat(static_cast<int>(matches.size()), 1, CV_8U);
  for (size_t i = 0; i < matches.size(); ++i)
    mask->at<uchar>(static_cast<int>(i)) = lo.inlier_mask[i] ? 1 : 0;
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
  if (matches.size() < 5) {
    result.message = "fewer than 5 matches (" + std::to_string(matches.size()) + ")";
    return result;
  }
  std::vector<cv::Point2d> p0, p1;
  NormalizedPoints(matches, camera0, camera1, &p0, &p1);
  const double focal = 0.5 * (camera0.MeanFocal() + camera1.MeanFocal());
  const double threshold = options.threshold_px / focal;
  cv::Mat mask;
  cv::Mat E;
  if (options.method == RansacMethod::kLoRansac) {
    if (!OwnRansac(matches, camera0, camera1, options, &E, &mask, &result)) return result;
  } else if (!OpenCvRansac(p0, p1, threshold, options, &E, &mask, &result)) {
    return result;
  }
  // findEssentialMat may stack several solutions; recoverPose takes the first 3x3.
  E = E.rowRange(0, 3).clone();
  result.num_ransac_inliers = cv::countNonZero(mask);
  RecoverPose(E, p0, p1, mask, threshold, options.method == RansacMethod::kLoRansac, &result);
  if (result.num_inliers < 5) {
    result.message = "too few RANSAC inliers in front of both cameras (" +
                     std::to_string(result.num_inliers) + ")";
    return result;
  }
  result.success = true;
  return result;
}

std::vector<double> SampsonDistancesPx(const Correspondences& matches, const Camera& camera0,
                                       const Camera& camera1, const RelativePose& pose) {
  const Eigen::Matrix3d E = Skew(pose.t) * pose.R;
  const Eigen::Matrix3d F = camera1.K().inverse().transpose() * E * camera0.K().inverse();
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
