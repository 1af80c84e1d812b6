// Prints a hash of every parameter of a PoseNet built after torch::manual_seed(2), bit for bit,
// for four configs (the regression head, the weighted eight-point head, both, and PointNet with
// angle outputs). scripts/seeded_draws.sh builds it with GCC and with the network's modules
// compiled by clang and compares: one seed must give one network (net/mlp.h).
#include <torch/torch.h>

#include <cstdio>

#include "seeded_hash.h"
#include "uafusion/net/pose_net.h"

using namespace uafusion;

namespace {

NetConfig Config(int k) {
  NetConfig c;
  c.resnet_width = 8;
  c.gnn_dim = 32;
  c.head_hidden = 32;
  if (k == 1) c.pose_solver = PoseSolver::kWeightedEightPoint;
  if (k == 2) c.pose_solver = PoseSolver::kBoth;
  if (k == 3) {
    c.point_encoder = PointEncoder::kPointNet;
    c.translation = TranslationOutput::kAngles;
  }
  return c;
}

}  // namespace

int main() {
  for (int k = 0; k < 4; ++k) {
    torch::manual_seed(2);
    PoseNet net(Config(k));
    SeededHash h;
    for (const auto& p : net->named_parameters()) {
      const torch::Tensor t = p.value().contiguous().to(torch::kFloat64);
      const double* d = t.data_ptr<double>();
      for (int64_t i = 0; i < t.numel(); ++i) h.Add(d[i]);
    }
    std::printf("network config %d: %zu tensors %016lx\n", k, net->named_parameters().size(), h.h);
  }
}
