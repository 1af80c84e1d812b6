#include "uafusion/train/inference.h"

#include <chrono>

#include "uafusion/train/pose_step.h"

namespace uafusion {

namespace {
PoseVector Row(const torch::Tensor& t) {
  const torch::Tensor d = t.to(torch::kFloat64).contiguous();
  PoseVector v;
  for (int j = 0; j < 5; ++j) v[j] = d[j].item<double>();
  return v;
}
}  // namespace

NetworkEstimate EstimateWithNetwork(PoseNet& net, const CachedPair& pair) {
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  net->eval();
  const PoseBatch b = MakePoseBatch({pair}, net->config(), nullptr);
  const PoseStep s = RunPoseStep(net, b);
  NetworkEstimate e;
  e.theta_d = Row(s.net.theta[0]);
  e.lambda_d = Row(torch::exp(s.net.log_lambda[0]));
  e.theta_f = Row(s.theta_output[0]);
  e.lambda_f = Row(torch::exp(s.fused.log_lambda[0]));
  e.weight_g = Row(s.fused.weight_g[0]);
  e.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

}  // namespace uafusion
