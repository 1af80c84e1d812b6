#include "uafusion/features/sift_matcher.h"

#include <algorithm>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "uafusion/util/allocator_tuning.h"

namespace uafusion {

void SiftMatcherOptions::Check() const {
  if (max_features < 0) throw std::invalid_argument("SiftMatcherOptions: max_features < 0");
  if (!(ratio > 0.0 && ratio <= 1.0))
    throw std::invalid_argument("SiftMatcherOptions: ratio must be in (0, 1]");
  if (!(contrast_threshold > 0.0))
    throw std::invalid_argument("SiftMatcherOptions: contrast_threshold must be > 0");
}

namespace {

cv::Mat ToGray(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return gray;
}

// For each query descriptor, its ratio-test-passing match in train (-1: none) and that match's
// distance ratio to the second nearest (0 where there is no second).
struct RatioMatch {
  int train = -1;
  double ratio = 1.0;
};
std::vector<RatioMatch> RatioMatches(const cv::BFMatcher& matcher, const cv::Mat& query,
                                     const cv::Mat& train, double ratio) {
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(query, train, knn, 2);
  std::vector<RatioMatch> best(query.rows);
  for (const auto& m : knn) {
    if (m.empty()) continue;
    if (m.size() == 1) {
      best[m[0].queryIdx] = {m[0].trainIdx, 0.0};
      continue;
    }
    if (!(m[0].distance < ratio * m[1].distance)) continue;
    best[m[0].queryIdx] = {m[0].trainIdx, m[0].distance / m[1].distance};
  }
  return best;
}

}  // namespace

size_t SiftWorkingSetBytes(int width, int height) {
  if (width <= 0 || height <= 0) return 0;
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  constexpr size_t kFloat = sizeof(float), kImagesPerOctave = 6 + 5;
  const size_t scale_space = 4 * pixels * kFloat * kImagesPerOctave * 4 / 3;
  return scale_space + pixels * (1 + 4 * kFloat);
}

namespace {

// The two images are detected one after the other, so the larger one's working set serves both.
size_t PairWorkingSetBytes(const cv::Size& size0, const cv::Size& size1) {
  return std::max(SiftWorkingSetBytes(size0.width, size0.height),
                  SiftWorkingSetBytes(size1.width, size1.height));
}

}  // namespace

size_t PrefaultHeapForSift(const cv::Mat& image0, const cv::Mat& image1) {
  return PrefaultHeap(PairWorkingSetBytes(image0.size(), image1.size()));
}

size_t StartPrefaultHeapForSift(const cv::Size& size0, const cv::Size& size1) {
  return StartPrefaultHeap(PairWorkingSetBytes(size0, size1));
}

void ToRootSift(cv::Mat* descriptors) {
  if (descriptors->empty()) return;
  if (descriptors->type() != CV_32F)
    throw std::invalid_argument("ToRootSift: descriptors must be CV_32F");
  for (int i = 0; i < descriptors->rows; ++i) {
    cv::Mat row = descriptors->row(i);
    const double l1 = cv::norm(row, cv::NORM_L1);
    if (l1 > 0) row *= 1.0 / l1;
    cv::sqrt(row, row);
  }
}

SiftMatchResult MatchSift(const cv::Mat& image0, const cv::Mat& image1,
                          const SiftMatcherOptions& options) {
  options.Check();
  if (image0.empty() || image1.empty()) throw std::invalid_argument("MatchSift: empty image");
  auto sift = cv::SIFT::create(options.max_features, 3, options.contrast_threshold);
  std::vector<cv::KeyPoint> kp0, kp1;
  cv::Mat d0, d1;
  sift->detectAndCompute(ToGray(image0), cv::noArray(), kp0, d0);
  sift->detectAndCompute(ToGray(image1), cv::noArray(), kp1, d1);
  if (options.root_sift) {
    ToRootSift(&d0);
    ToRootSift(&d1);
  }
  SiftMatchResult result;
  result.num_keypoints0 = static_cast<int>(kp0.size());
  result.num_keypoints1 = static_cast<int>(kp1.size());
  for (const cv::KeyPoint& k : kp0) result.keypoints0.emplace_back(k.pt.x, k.pt.y);
  for (const cv::KeyPoint& k : kp1) result.keypoints1.emplace_back(k.pt.x, k.pt.y);
  result.match_of0.assign(kp0.size(), -1);
  if (kp0.size() < 2 || kp1.size() < 2) return result;

  cv::BFMatcher matcher(cv::NORM_L2);
  const std::vector<RatioMatch> fwd = RatioMatches(matcher, d0, d1, options.ratio);
  std::vector<RatioMatch> bwd;
  if (options.mutual_check) bwd = RatioMatches(matcher, d1, d0, 1.0);
  for (size_t i = 0; i < fwd.size(); ++i) {
    const int j = fwd[i].train;
    if (j < 0) continue;
    if (options.mutual_check && bwd[j].train != static_cast<int>(i)) continue;
    result.match_of0[i] = j;
    // The score is the ratio test's margin, 1 - d1/d2 (higher: more distinctive), which is what
    // orders PROSAC's draws (estimators/lo_ransac.h).
    result.matches.Add({kp0[i].pt.x, kp0[i].pt.y}, {kp1[j].pt.x, kp1[j].pt.y}, 1.0 - fwd[i].ratio);
  }
  return result;
}

}  // namespace uafusion
