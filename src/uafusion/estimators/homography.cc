#include "uafusion/estimators/homography.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace uafusion {

std::vector<bool> HomographyInlierMask(const Correspondences& matches,
                                       const std::vector<bool>& mask, const Eigen::Matrix3d& H_px,
                                       double threshold_px) {
  std::vector<bool> out(matches.size(), false);
  for (size_t i = 0; i < matches.size(); ++i) {
    if (!mask[i]) continue;
    const Eigen::Vector3d y = H_px * matches.x0[i].homogeneous();
    out[i] = (y.hnormalized() - matches.x1[i]).norm() < threshold_px;
  }
  return out;
}

double HomographyInlierRatio(const Correspondences& m, const std::vector<bool>& mask,
                             double threshold_px, Eigen::Matrix3d* H_px, int max_iterations) {
  std::vector<cv::Point2f> a, b;
  for (size_t i = 0; i < m.size(); ++i)
    if (mask[i]) {
      a.emplace_back(m.x0[i].x(), m.x0[i].y());
      b.emplace_back(m.x1[i].x(), m.x1[i].y());
    }
  if (a.size() < 4) return 0.0;
  cv::Mat hmask;
  const cv::Mat H =
      cv::findHomography(a, b, cv::USAC_FAST, threshold_px, hmask, max_iterations, 0.99);
  if (H.empty()) return 0.0;
  cv::cv2eigen(H, *H_px);
  // The mask OpenCV gives may be that of a model before its final refinement (plain RANSAC's is
  // the best minimal sample's: on a plane at 1 px 70-96% where the refined one fits ~99%): count
  // with the returned homography too, and keep the larger.
  const std::vector<bool> refined = HomographyInlierMask(m, mask, *H_px, threshold_px);
  const int inliers = static_cast<int>(std::count(refined.begin(), refined.end(), true));
  return static_cast<double>(std::max(inliers, cv::countNonZero(hmask))) / a.size();
}

std::vector<RelativePose> HomographyDecompositions(const Eigen::Matrix3d& H_px,
                                                   const Camera& camera0, const Camera& camera1) {
  const Eigen::Matrix3d Hn = camera1.K().inverse() * H_px * camera0.K();
  cv::Mat Hcv;
  cv::eigen2cv(Hn, Hcv);
  std::vector<cv::Mat> Rs, ts, ns;
  cv::decomposeHomographyMat(Hcv, cv::Mat::eye(3, 3, CV_64F), Rs, ts, ns);
  std::vector<RelativePose> out;
  for (size_t k = 0; k < Rs.size(); ++k) {
    RelativePose pose;
    cv::cv2eigen(Rs[k], pose.R);
    cv::cv2eigen(ts[k], pose.t);
    if (!(pose.t.norm() > 1e-9)) continue;
    pose.t.normalize();
    out.push_back(pose);
  }
  return out;
}

}  // namespace uafusion
