// Data-parallel training over processes with LibTorch's own c10d ProcessGroupGloo: each process
// takes a slice of every global batch, and the gradients are summed with allreduce before each
// optimizer step (train/trainer.cc scales each slice's loss by its share, so the sum is the
// global batch's mean). Rendezvous through a FileStore on a shared filesystem or a TCPStore.
#pragma once

#include <optional>
#include <string>

#include "uafusion/train/trainer.h"

namespace uafusion {

// rendezvous: "file:PATH" (every process gives the same path; remove it between runs) or
// "tcp:HOST:PORT" (rank 0 listens). nullopt with *error when the group cannot be formed.
std::optional<ParallelContext> MakeGlooContext(const std::string& rendezvous, int rank,
                                               int world_size, std::string* error);

}  // namespace uafusion
