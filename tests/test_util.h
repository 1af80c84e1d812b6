// Helpers shared by the tests: seeded synthetic problems and their BA optimum.
#pragma once

#include <unistd.h>

#include <ceres/ceres.h>

#include <filesystem>
#include <optional>
#include <string>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/refine/two_view_ba.h"

namespace uafusion::testing {

// An empty folder for one test: ctest runs each test in its own process, in parallel, so the
// process id keeps them apart.
inline std::filesystem::path FreshTestDir(const std::string& suite, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d =
      fs::temp_directory_path() / ("uafusion_" + suite + "_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A problem with only inliers and the BA optimum on them, started from the truth.
struct SolvedProblem {
  SyntheticTwoView problem;
  Correspondences inliers;
  TwoViewBAResult ba;
};

inline SolvedProblem SolveOnTrueInliers(const SyntheticTwoViewOptions& o,
                                        RobustLoss loss = RobustLoss::kNone) {
  SolvedProblem s;
  s.problem = MakeSyntheticTwoView(o);
  s.inliers = s.problem.matches.Select(s.problem.is_inlier);
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < s.problem.points.size(); ++i)
    if (s.problem.is_inlier[i]) pts.push_back(s.problem.points[i] / s.problem.t_metric.norm());
  TwoViewBAOptions bo;
  bo.loss = loss;
  s.ba = RefineTwoView(s.inliers, s.problem.camera0, s.problem.camera1,
                       ThetaFromPose(s.problem.cam1_from_cam0), pts, bo);
  return s;
}

// The 5x5 pose covariance of a BA problem by ceres::Covariance (dense SVD, every singular value
// kept), in theta order (alpha, beta, yaw, pitch, roll), from its rotation (yaw, pitch, roll) and
// translation (alpha, beta) parameter blocks.
inline std::optional<PoseMatrix> CeresPoseCovariance(ceres::Problem* problem, const double* rot,
                                                     const double* tr) {
  ceres::Covariance::Options opts;
  opts.algorithm_type = ceres::DENSE_SVD;
  opts.null_space_rank = -1;  // the problems are full rank; keep every singular value
  ceres::Covariance cov(opts);
  const std::vector<std::pair<const double*, const double*>> blocks = {
      {rot, rot}, {rot, tr}, {tr, tr}};
  if (!cov.Compute(blocks, problem)) return std::nullopt;
  double rr[9], rt[6], tt[4];
  cov.GetCovarianceBlock(rot, rot, rr);
  cov.GetCovarianceBlock(rot, tr, rt);
  cov.GetCovarianceBlock(tr, tr, tt);
  PoseMatrix S;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) S(kAlpha + i, kAlpha + j) = tt[2 * i + j];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) S(kYaw + i, kYaw + j) = rr[3 * i + j];
    for (int j = 0; j < 2; ++j) S(kYaw + i, kAlpha + j) = S(kAlpha + j, kYaw + i) = rt[2 * i + j];
  }
  return S;
}

}  // namespace uafusion::testing
