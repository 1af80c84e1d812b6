// Helpers shared by the tests: seeded synthetic problems and their BA optimum.
#pragma once

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/refine/two_view_ba.h"

namespace uafusion::testing {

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
