#include "uafusion/net/weighted_eight_point.h"

#include <cmath>

#include "uafusion/net/pose_net.h"

namespace uafusion {

namespace {

// Homogeneous [B, N, 3] of columns (c, c + 1) of points, float64.
torch::Tensor Homogeneous(const torch::Tensor& points, int64_t c) {
  const torch::Tensor xy = points.slice(-1, c, c + 2).to(torch::kFloat64);
  return torch::cat({xy, torch::ones_like(xy.slice(-1, 0, 1))}, -1);
}

// Hartley's normalization of xy [B, N, 2] over the masked rows m [B, N, 1] (no gradient):
// the moved points and the 3x3 transform T with x_normalized = T x.
std::pair<torch::Tensor, torch::Tensor> Hartley(const torch::Tensor& xy, const torch::Tensor& m) {
  torch::NoGradGuard no_grad;
  const torch::Tensor count = m.sum(1).clamp_min(1.0);                        // [B, 1]
  const torch::Tensor centre = (xy * m).sum(1) / count;                       // [B, 2]
  const torch::Tensor moved = xy - centre.unsqueeze(1);                       // [B, N, 2]
  const torch::Tensor spread = (moved.norm(2, -1, true) * m).sum(1) / count;  // [B, 1]
  const torch::Tensor s = std::sqrt(2.0) / spread.clamp_min(1e-12);           // [B, 1]
  torch::Tensor T = torch::zeros({xy.size(0), 3, 3}, xy.options());
  T.select(1, 0).select(1, 0).copy_(s.squeeze(1));
  T.select(1, 1).select(1, 1).copy_(s.squeeze(1));
  T.select(1, 0).select(1, 2).copy_(-s.squeeze(1) * centre.select(1, 0));
  T.select(1, 1).select(1, 2).copy_(-s.squeeze(1) * centre.select(1, 1));
  T.select(1, 2).select(1, 2).fill_(1.0);
  return {moved * s.unsqueeze(1), T};
}

// The skew matrices [B, 3, 3] of v [B, 3]: [v]x w = v x w.
torch::Tensor Skew(const torch::Tensor& v) {
  const torch::Tensor z = torch::zeros_like(v.select(1, 0));
  const torch::Tensor x = v.select(1, 0), y = v.select(1, 1), w = v.select(1, 2);
  return torch::stack(
      {torch::stack({z, -w, y}, 1), torch::stack({w, z, -x}, 1), torch::stack({-y, x, z}, 1)}, 1);
}

// R = Ry(yaw) Rx(pitch) Rz(roll) of yaw, pitch, roll [B], as RotationFromEuler.
torch::Tensor RotationFromEulerTensor(const torch::Tensor& yaw, const torch::Tensor& pitch,
                                      const torch::Tensor& roll) {
  const torch::Tensor cy = yaw.cos(), sy = yaw.sin(), cp = pitch.cos(), sp = pitch.sin();
  const torch::Tensor cr = roll.cos(), sr = roll.sin();
  return torch::stack({torch::stack({cy * cr + sy * sp * sr, -cy * sr + sy * sp * cr, sy * cp}, 1),
                       torch::stack({cp * sr, cp * cr, -sp}, 1),
                       torch::stack({-sy * cr + cy * sp * sr, sy * sr + cy * sp * cr, cy * cp}, 1)},
                      1);
}

// Depths [B, N] of the correspondences in camera 0 and camera 1 under R [B, 3, 3], t [B, 3]:
// from z1 x1 = z0 R x0 + t, crossed with x1 (for z0) and with R x0 (for z1).
std::pair<torch::Tensor, torch::Tensor> Depths(const torch::Tensor& x0, const torch::Tensor& x1,
                                               const torch::Tensor& R, const torch::Tensor& t) {
  const torch::Tensor Rx0 = torch::matmul(x0, R.transpose(1, 2));  // [B, N, 3]
  const torch::Tensor tt = t.unsqueeze(1).expand_as(Rx0);
  const torch::Tensor a = torch::cross(x1, Rx0, -1), b = torch::cross(x1, tt, -1);
  const torch::Tensor z0 = -(a * b).sum(-1) / (a * a).sum(-1).clamp_min(1e-30);
  const torch::Tensor c = torch::cross(Rx0, x1, -1), d = torch::cross(Rx0, tt, -1);
  const torch::Tensor z1 = (c * d).sum(-1) / (c * c).sum(-1).clamp_min(1e-30);
  return {z0, z1};
}

// U and V of E's SVD with det +1 (E's sign is arbitrary, so flipping a column is allowed).
std::pair<torch::Tensor, torch::Tensor> ProperSvd(const torch::Tensor& E) {
  auto [U, S, Vh] = torch::linalg_svd(E, /*full_matrices=*/true, /*driver=*/c10::nullopt);
  torch::Tensor V = Vh.transpose(1, 2).clone();
  U = U.clone();
  const torch::Tensor su = torch::linalg_det(U).sign().clamp_min(0) * 2 - 1;
  const torch::Tensor sv = torch::linalg_det(V).sign().clamp_min(0) * 2 - 1;
  U.select(2, 2).mul_(su.unsqueeze(1));
  V.select(2, 2).mul_(sv.unsqueeze(1));
  return {U, V};
}

}  // namespace

torch::Tensor WeightedEightPoint(const torch::Tensor& points, const torch::Tensor& weights,
                                 const torch::Tensor& mask) {
  const int64_t B = points.size(0), N = points.size(1);
  const torch::Tensor m = mask.to(torch::kFloat64).unsqueeze(-1);
  auto [p0, T0] = Hartley(points.slice(-1, 0, 2).to(torch::kFloat64), m);
  auto [p1, T1] = Hartley(points.slice(-1, 2, 4).to(torch::kFloat64), m);
  const torch::Tensor x0 = Homogeneous(p0, 0), x1 = Homogeneous(p1, 0);
  // A row is kron(x1, x0), so that A e = x1^T E x0 with E flattened row by row.
  const torch::Tensor A = (x1.unsqueeze(-1) * x0.unsqueeze(-2)).reshape({B, N, 9});
  const torch::Tensor w = weights.to(torch::kFloat64).unsqueeze(-1) * m;
  const torch::Tensor M = torch::matmul(A.transpose(1, 2), A * w);          // [B, 9, 9]
  const torch::Tensor e = std::get<1>(torch::linalg_eigh(M)).select(2, 0);  // least eigenvalue
  const torch::Tensor E = torch::matmul(torch::matmul(T1.transpose(1, 2), e.view({B, 3, 3})), T0);
  return E / E.flatten(1).norm(2, 1).clamp_min(1e-30).view({B, 1, 1});
}

EssentialPose DecomposeEssential(const torch::Tensor& E, const torch::Tensor& points,
                                 const torch::Tensor& weights) {
  torch::NoGradGuard no_grad;
  const torch::Tensor E64 = E.to(torch::kFloat64);
  auto [U, V] = ProperSvd(E64);
  torch::Tensor W = torch::zeros({3, 3}, E64.options());
  W[0][1] = -1.0;
  W[1][0] = 1.0;
  W[2][2] = 1.0;
  const torch::Tensor Vt = V.transpose(1, 2);
  const torch::Tensor Ra = torch::matmul(torch::matmul(U, W), Vt);
  const torch::Tensor Rb = torch::matmul(torch::matmul(U, W.t()), Vt);
  const torch::Tensor u3 = U.select(2, 2);
  const torch::Tensor x0 = Homogeneous(points, 0), x1 = Homogeneous(points, 2);
  const torch::Tensor w = weights.to(torch::kFloat64);
  std::vector<torch::Tensor> Rs = {Ra, Ra, Rb, Rb}, ts = {u3, -u3, u3, -u3}, scores;
  for (int k = 0; k < 4; ++k) {
    auto [z0, z1] = Depths(x0, x1, Rs[k], ts[k]);
    scores.push_back((w * (z0 > 0).logical_and(z1 > 0).to(torch::kFloat64)).sum(1));
  }
  const torch::Tensor best = torch::stack(scores, 1).argmax(1);  // [B]
  const torch::Tensor all_R = torch::stack(Rs, 1), all_t = torch::stack(ts, 1);
  const torch::Tensor rows = torch::arange(E.size(0), best.options());
  return {all_R.index({rows, best}), all_t.index({rows, best})};
}

torch::Tensor ThetaFromRotationTranslation(const torch::Tensor& R, const torch::Tensor& t) {
  auto at = [&](int i, int j) { return R.select(1, i).select(1, j); };
  const torch::Tensor pitch = torch::asin((-at(1, 2)).clamp(-1.0, 1.0));
  const torch::Tensor yaw = torch::atan2(at(0, 2), at(2, 2));
  const torch::Tensor roll = torch::atan2(at(1, 0), at(1, 1));
  return torch::cat({AlphaBetaFromUnitT(t), torch::stack({yaw, pitch, roll}, 1)}, 1);
}

torch::Tensor EssentialFromTheta(const torch::Tensor& theta) {
  const torch::Tensor th = theta.to(torch::kFloat64);
  const torch::Tensor t = UnitTFromAlphaBeta(th.slice(1, 0, 2));
  const torch::Tensor R =
      RotationFromEulerTensor(th.select(1, 2), th.select(1, 3), th.select(1, 4));
  return torch::matmul(Skew(t), R) / std::sqrt(2.0);
}

torch::Tensor SampsonSquared(const torch::Tensor& E, const torch::Tensor& points) {
  const torch::Tensor x0 = Homogeneous(points, 0), x1 = Homogeneous(points, 2);
  const torch::Tensor E64 = E.to(torch::kFloat64);
  const torch::Tensor Ex0 = torch::matmul(x0, E64.transpose(1, 2));  // [B, N, 3]
  const torch::Tensor Etx1 = torch::matmul(x1, E64);                 // [B, N, 3] = (E^T x1)^T
  const torch::Tensor r = (x1 * Ex0).sum(-1);
  const torch::Tensor g = Ex0.slice(-1, 0, 2).pow(2).sum(-1) + Etx1.slice(-1, 0, 2).pow(2).sum(-1);
  return r * r / g.clamp_min(1e-30);
}

torch::Tensor TrueInliers(const torch::Tensor& theta_gt, const torch::Tensor& points,
                          double threshold) {
  torch::NoGradGuard no_grad;
  const torch::Tensor d2 = SampsonSquared(EssentialFromTheta(theta_gt), points);
  return (d2 < threshold * threshold).to(torch::kFloat64);
}

}  // namespace uafusion
