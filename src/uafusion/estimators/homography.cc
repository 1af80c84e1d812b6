#include "uafusion/estimators/homography.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace uafusion {

double HomographyInlierRatio(const Correspondences& m, const std::vector<bool>& mask,
                             double threshold_px, Eigen::Matrix3d* H_px) {
  std::vector<cv::Point2f> a, b;
  for (size_t i = 0; i < m.size(); ++i)
    if (mask[i]) {
      a.emplace_back(m.x0[i].x(), m.x0[i].y());
      b.emplace_back(m.x1[i].x(), m.x1[i].y());
    }
  if (a.size() < 4) return 0.0;
  cv::Mat hmask;
  const cv::Mat H = cv::findHomography(a, b, cv::RANSAC, threshold_px, hmask, 500, 0.99);
  if (H.empty()) return 0.0;
  cv::cv2eigen(H, *H_px);
  // OpenCV's mask is that of the best minimal sample's homography, which it then refines on
  // those inliers: count with the refined one (on a plane at 1 px the sample's own count is
  // 70-96%; the refined one's ~99%).
  int inliers = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d y = *H_px * Eigen::Vector3d(a[i].x, a[i].y, 1.0);
    inliers += (y.hnormalized() - Eigen::Vector2d(b[i].x, b[i].y)).norm() < threshold_px;
  }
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
