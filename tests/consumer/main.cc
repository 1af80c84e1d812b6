// The "use from C++" example of the README, whose PrintPose is copied here word for word
// (run.sh checks it): the geometric pose of a seeded synthetic pair through the installed package.
// Prints the pose, its sigma and its errors, and exits non-zero when the errors are not small.
#include <cmath>
#include <cstdio>
#include <random>

#include "uafusion/eval/pose_metrics.h"
#include "uafusion/pipeline/geometric_pose.h"

// matches: pixel correspondences (matches.Add(p0, p1) for each); camera: {fx, fy, cx, cy}.
void PrintPose(const uafusion::Correspondences& matches, const uafusion::Camera& camera) {
  const uafusion::GeometricPoseResult r =
      uafusion::EstimateGeometricPose(matches, camera, camera, {});
  if (!r.ok()) return (void)std::printf("no pose: %s\n", r.message.c_str());
  // cam1_from_cam0 (x1 = R x0 + t) and the 5x5 covariance of theta (alpha beta yaw pitch roll).
  std::printf("t = %f %f %f, sigma_yaw = %f rad\n", r.pose.t.x(), r.pose.t.y(), r.pose.t.z(),
              std::sqrt(r.uncertainty.covariance(uafusion::kYaw, uafusion::kYaw)));
}

int main() {
  using namespace uafusion;
  const Camera camera{500.0, 500.0, 320.0, 240.0};
  RelativePose truth;  // cam1_from_cam0: x1 = R x0 + t
  truth.R = RotationFromEuler(EulerAngles{0.1, -0.05, 0.02});
  truth.t = Eigen::Vector3d(0.8, 0.1, 0.3).normalized();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  Correspondences matches;
  for (int i = 0; i < 300; ++i) {
    // One draw a statement, the last coordinate first: the order GCC gave the arguments of
    // Vector3d(u(rng), u(rng), u(rng)), which C++ leaves unspecified (clang goes the other way).
    const double z = 6 + 2 * u(rng), y = 2 * u(rng), x = 2 * u(rng);
    const double n0y = noise(rng), n0x = noise(rng), n1y = noise(rng), n1x = noise(rng);
    const Eigen::Vector3d x0(x, y, z);
    const Eigen::Vector2d n0(n0x, n0y), n1(n1x, n1y);
    matches.Add(camera.Project(x0) + n0, camera.Project(truth.R * x0 + truth.t) + n1);
  }
  PrintPose(matches, camera);
  const GeometricPoseResult r = EstimateGeometricPose(matches, camera, camera, {});
  if (!r.ok()) return 1;
  const PoseErrors e = ComputePoseErrors(r.pose, truth);
  std::printf("inliers %d  err_R %.4f deg  err_t %.4f deg\n", r.num_inliers, e.rot_deg,
              e.trans_deg);
  return e.rot_deg < 0.5 && e.trans_deg < 2.0 ? 0 : 1;
}
