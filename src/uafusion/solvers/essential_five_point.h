// The minimal 5-point solver for the essential matrix (Nister 2004, in Stewenius' Groebner-basis
// form): the epipolar constraints of five correspondences leave a 4-dimensional null space
// E = x X + y Y + z Z + W; det(E) = 0 and the trace constraint 2 E E^T E - tr(E E^T) E = 0 are
// ten cubics in (x, y, z), whose ten cubic monomials are eliminated (Gauss-Jordan), so that
// multiplication by x acts on the ten monomials of degree at most 2 as a 10x10 matrix. Its real
// eigenvalues are the solutions' x (y and z follow linearly): up to ten essential matrices.
//
// Convention: x1^T E x0 = 0 for cam1_from_cam0 (E = [t]x R, x1 = R x0 + t), with x0 and x1 the
// normalized image coordinates K^-1 (u, v, 1) of each camera (or any bearing vectors).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace uafusion {

using EssentialMatrices = std::vector<Eigen::Matrix3d>;

// How the action matrix's real eigenvalues are found.
enum class ActionEigenvalues {
  kSturm,        // real roots of its characteristic polynomial (util/polynomial.h): the default,
                 // about 1.3x faster per solve (bench/speed_bench's five-point line)
  kEigenSolver,  // Eigen's EigenSolver, all ten, the real ones kept: the reference
};

// The essential matrices that fit five correspondences exactly, each of unit Frobenius norm
// (up to ten; none for a degenerate sample, e.g. repeated points). The result is appended to
// *solutions after clearing it; returns their number.
int SolveEssentialFivePoint(const std::array<Eigen::Vector3d, 5>& x0,
                            const std::array<Eigen::Vector3d, 5>& x1, EssentialMatrices* solutions,
                            ActionEigenvalues method = ActionEigenvalues::kSturm);

}  // namespace uafusion
