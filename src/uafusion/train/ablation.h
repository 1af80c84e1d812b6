// The paper's Table 3 at a size this machine can train: each variant trained with the same data,
// seed and schedule, then evaluated on a held-out cache. Resumable per variant: a finished variant
// keeps its result in OUT/<variant>/result.json, an interrupted one resumes from its checkpoint.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/train/trainer.h"

namespace uafusion {

struct AblationVariant {
  std::string name;                      // e.g. "w/o Attention"
  std::string key;                       // folder name, e.g. "no_attention"
  std::function<void(NetConfig&)> edit;  // from the base config
  // Set for a variant that changes only inference (the fusion's gate): it evaluates the model
  // of "ours" with edit applied to its config, instead of training an identical model again.
  bool inference_only = false;
};
std::vector<AblationVariant> Table3Variants();

struct AblationResult {
  std::string name, key;
  double t_mean = 0, t_median = 0, R_mean = 0, R_median = 0;  // of the variant's output
  double t_mean_dnn = 0, R_mean_dnn = 0;                      // of its network alone
  int pairs = 0;
};

// base: data, schedule and the base network; base.out_dir is the ablation's folder.
// progress(variant index, variants, epoch, batch, batches, loss).
std::optional<std::vector<AblationResult>> RunAblation(
    const TrainOptions& base, const std::string& test_cache, const std::vector<std::string>& only,
    const std::function<void(int, int, int, int, int, double)>& progress, std::string* error);

std::string AblationTableMarkdown(const std::vector<AblationResult>& rows);
std::string AblationTableCsv(const std::vector<AblationResult>& rows);

}  // namespace uafusion
