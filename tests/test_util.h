// Helpers shared by the tests: seeded synthetic problems and their BA optimum.
#pragma once

#include <unistd.h>

#include <filesystem>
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

}  // namespace uafusion::testing
