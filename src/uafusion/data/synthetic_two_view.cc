#include "uafusion/data/synthetic_two_view.h"

#include <Eigen/Geometry>
#include <random>
#include <stdexcept>

#include "uafusion/util/random.h"

namespace uafusion {

void SyntheticTwoViewOptions::Check() const {
  if (num_points < 1) throw std::invalid_argument("SyntheticTwoViewOptions: num_points < 1");
  if (!(outlier_ratio >= 0.0 && outlier_ratio < 1.0))
    throw std::invalid_argument("SyntheticTwoViewOptions: outlier_ratio must be in [0, 1)");
  if (!(noise_px >= 0.0)) throw std::invalid_argument("SyntheticTwoViewOptions: noise_px < 0");
  if (width < 16 || height < 16)
    throw std::invalid_argument("SyntheticTwoViewOptions: image too small");
  if (!(focal_px > 0.0)) throw std::invalid_argument("SyntheticTwoViewOptions: focal_px <= 0");
  if (!(min_depth > 0.0 && max_depth > min_depth))
    throw std::invalid_argument("SyntheticTwoViewOptions: bad depth range");
  if (!(planar_fraction >= 0.0 && planar_fraction <= 1.0))
    throw std::invalid_argument("SyntheticTwoViewOptions: planar_fraction must be in [0, 1]");
}

namespace {

// Camera 1's centre in camera 0's frame, in units of the baseline, for the motion type.
Eigen::Vector3d DrawCameraCentre(SyntheticMotion motion, std::mt19937_64& rng) {
  switch (motion) {
    case SyntheticMotion::kGeneral:
      return RandomUnitVector(rng);
    case SyntheticMotion::kForward:
      return (Eigen::Vector3d::UnitZ() + 0.1 * RandomUnitVector(rng)).normalized();
    case SyntheticMotion::kSideways:
      return (Eigen::Vector3d::UnitX() + 0.1 * RandomUnitVector(rng)).normalized();
    case SyntheticMotion::kRotationOnly:
      return 0.02 * RandomUnitVector(rng);
  }
  throw std::invalid_argument("MakeSyntheticTwoView: unknown motion");
}

}  // namespace

SyntheticTwoView MakeSyntheticTwoView(const SyntheticTwoViewOptions& o) {
  o.Check();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> G(0.0, 1.0);
  SyntheticTwoView p;
  p.camera0 = p.camera1 = Camera{o.focal_px, o.focal_px, 0.5 * (o.width - 1), 0.5 * (o.height - 1)};

  // Rotation: random axis, angle in [0, max]; the baseline direction from the motion type, in
  // camera 0's frame (camera centre c1), then t = -R c1.
  const double angle = U(rng) * o.max_rotation_deg * M_PI / 180.0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, RandomUnitVector(rng)).toRotationMatrix();
  const Eigen::Vector3d c1 = DrawCameraCentre(o.motion, rng);
  p.cam1_from_cam0.R = R;
  const Eigen::Vector3d t = -R * c1;
  p.cam1_from_cam0.t = t.normalized();
  p.t_metric = t;

  // A random plane facing camera 0 for the planar share.
  const Eigen::Vector3d plane_n =
      (Eigen::Vector3d::UnitZ() + 0.3 * RandomUnitVector(rng)).normalized();
  const double plane_d = 0.5 * (o.min_depth + o.max_depth);

  const int n_out = static_cast<int>(std::round(o.outlier_ratio * o.num_points));
  const int n_in = o.num_points - n_out;
  std::vector<int> order(o.num_points);
  for (int i = 0; i < o.num_points; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  p.matches.x0.resize(o.num_points);
  p.matches.x1.resize(o.num_points);
  p.matches.score.assign(o.num_points, 1.0);
  p.is_inlier.assign(o.num_points, false);
  p.points.assign(o.num_points, Eigen::Vector3d::Zero());

  int made = 0;
  for (int tries = 0; made < n_in && tries < 1000 * o.num_points; ++tries) {
    const double y = U(rng) * (o.height - 1);  // y before x: see util/random.h
    const Eigen::Vector2d px(U(rng) * (o.width - 1), y);
    const Eigen::Vector3d ray =
        Eigen::Vector3d(p.camera0.Normalize(px).x(), p.camera0.Normalize(px).y(), 1.0);
    double depth;
    if (U(rng) < o.planar_fraction) {
      const double denom = plane_n.dot(ray);
      if (denom <= 1e-6) continue;
      depth = plane_d / denom;  // z of the ray's hit with n.X = d
    } else {
      depth = o.min_depth + U(rng) * (o.max_depth - o.min_depth);
    }
    const Eigen::Vector3d X = depth * ray;
    const Eigen::Vector3d Y = R * X + t;
    if (Y.z() < 0.1 * o.min_depth) continue;
    const Eigen::Vector2d px1 = p.camera1.Project(Y);
    if (px1.x() < 0 || px1.y() < 0 || px1.x() > o.width - 1 || px1.y() > o.height - 1) continue;
    const int k = order[made++];
    p.matches.x0[k] = px + o.noise_px * DrawLastFirst<2>([&] { return G(rng); });
    p.matches.x1[k] = px1 + o.noise_px * DrawLastFirst<2>([&] { return G(rng); });
    p.is_inlier[k] = true;
    p.points[k] = X;
  }
  if (made < n_in) throw std::runtime_error("MakeSyntheticTwoView: the views do not overlap");
  for (int j = n_in; j < o.num_points; ++j) {
    const int k = order[j];
    p.matches.x0[k] = {U(rng) * (o.width - 1), U(rng) * (o.height - 1)};
    p.matches.x1[k] = {U(rng) * (o.width - 1), U(rng) * (o.height - 1)};
  }
  return p;
}

Correspondences RedrawNoise(const SyntheticTwoView& p, double noise_px, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> G(0.0, noise_px);
  Correspondences c = p.matches;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!p.is_inlier[i]) continue;
    const Eigen::Vector3d Y = p.cam1_from_cam0.R * p.points[i] + p.t_metric;
    c.x0[i] = p.camera0.Project(p.points[i]) + DrawLastFirst<2>([&] { return G(rng); });
    c.x1[i] = p.camera1.Project(Y) + DrawLastFirst<2>([&] { return G(rng); });
  }
  return c;
}

}  // namespace uafusion
