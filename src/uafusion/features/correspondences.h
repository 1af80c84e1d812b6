// Point correspondences between image 0 and image 1, in pixels of each image.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace uafusion {

struct Correspondences {
  std::vector<Eigen::Vector2d> x0;  // pixel in image 0
  std::vector<Eigen::Vector2d> x1;  // matching pixel in image 1
  std::vector<double> score;        // matcher confidence, higher is better; may be empty

  size_t size() const { return x0.size(); }
  bool empty() const { return x0.empty(); }
  void Add(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, double s = 1.0) {
    x0.push_back(p0);
    x1.push_back(p1);
    score.push_back(s);
  }
  // Keeps the correspondences whose index has mask[i] true.
  Correspondences Select(const std::vector<bool>& mask) const;
};

}  // namespace uafusion
