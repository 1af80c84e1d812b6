// Summary statistics shared by the solver, evaluation and training. One definition each, and one
// answer on empty input: NaN (an empty sample has no mean or median; callers that need a number
// test for it).
#pragma once

#include <vector>

namespace uafusion {

double Mean(const std::vector<double>& v);
// The median: the middle element, or the mean of the two middle ones at even size.
double Median(std::vector<double> v);
// The element of rank size/2 (Python's statistics.median_high): always a sample of v, so a
// threshold test on it asks about a real element. The solver's median parallax uses it.
double MedianHigh(std::vector<double> v);

// The chi-square distribution with dof degrees of freedom (1 to 64), in closed form (the sums for
// odd and even dof, exact to rounding): its CDF at x >= 0, and its p-quantile for p in (0, 1) by
// bisection. Throws std::invalid_argument outside these ranges. The fusion's consistency gate
// (fusion/fusion_gate.h) thresholds an innovation with it.
double ChiSquareCdf(double x, int dof);
double ChiSquareQuantile(double p, int dof);

}  // namespace uafusion
