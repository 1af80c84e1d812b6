#include "uafusion/train/distributed.h"

#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <map>

namespace uafusion {

std::optional<ParallelContext> MakeGlooContext(const std::string& rendezvous, int rank,
                                               int world_size, std::string* error) {
  if (world_size < 1 || rank < 0 || rank >= world_size) {
    *error = "rank must be in [0, world_size)";
    return std::nullopt;
  }
  try {
    c10::intrusive_ptr<c10d::Store> store;
    if (rendezvous.rfind("file:", 0) == 0) {
      store = c10::make_intrusive<c10d::FileStore>(rendezvous.substr(5), world_size);
    } else if (rendezvous.rfind("tcp:", 0) == 0) {
      const std::string hp = rendezvous.substr(4);
      const size_t colon = hp.rfind(':');
      if (colon == std::string::npos) throw std::invalid_argument("tcp: needs HOST:PORT");
      c10d::TCPStoreOptions opts;
      opts.port = static_cast<uint16_t>(std::stoi(hp.substr(colon + 1)));
      opts.isServer = rank == 0;
      opts.numWorkers = world_size;
      store = c10::make_intrusive<c10d::TCPStore>(hp.substr(0, colon), opts);
    } else {
      *error = "rendezvous must be file:PATH or tcp:HOST:PORT, got '" + rendezvous + "'";
      return std::nullopt;
    }
    auto options = c10d::ProcessGroupGloo::Options::create();
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    auto group = std::make_shared<c10d::ProcessGroupGloo>(store, rank, world_size, options);
    ParallelContext ctx;
    ctx.rank = rank;
    ctx.world_size = world_size;
    // One allreduce per dtype, over the tensors flattened into one buffer.
    ctx.all_reduce_sum = [group](std::vector<torch::Tensor>& tensors) {
      std::map<c10::ScalarType, std::vector<size_t>> by_type;
      for (size_t i = 0; i < tensors.size(); ++i) by_type[tensors[i].scalar_type()].push_back(i);
      for (auto& [type, idx] : by_type) {
        std::vector<torch::Tensor> flat;
        for (size_t i : idx) flat.push_back(tensors[i].reshape({-1}));
        std::vector<torch::Tensor> buffer{torch::cat(flat)};
        group->allreduce(buffer)->wait();
        int64_t offset = 0;
        for (size_t i : idx) {
          const int64_t n = tensors[i].numel();
          tensors[i].copy_(buffer[0].slice(0, offset, offset + n).view_as(tensors[i]));
          offset += n;
        }
      }
    };
    return ctx;
  } catch (const std::exception& e) {
    *error = "cannot form the Gloo group (" + std::string(e.what()).substr(0, 200) + ")";
    return std::nullopt;
  }
}

}  // namespace uafusion
