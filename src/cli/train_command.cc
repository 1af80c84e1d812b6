// uafusion train --train cache.h5 [--val val.h5] --out DIR [--config cfg.json] [overrides]:
// trains the network on the training cache (train/trainer.h).
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "progress_bar.h"
#include "resource_usage.h"
#include "uafusion/train/ablation.h"
#include "uafusion/train/distributed.h"
#include "uafusion/train/trainer.h"
#include "uafusion/util/atomic_file.h"
#include "uafusion/util/json_number.h"

namespace uafusion::cli {

namespace {

struct TrainArgs {
  std::string config, train, val, out;
  std::vector<std::string> net_overrides;
  std::optional<int> epochs, batch_size, threads, max_train_pairs, stop_after;
  std::optional<double> lr;
  std::optional<uint64_t> seed;
  bool resume = false, quiet = false;
  std::string init_model;  // --init
  int rank = 0, world_size = 1;
  std::string rendezvous;
};

// A config file: {"train": {...TrainOptions fields...}, "net": {...NetConfig fields...}}.
void ApplyConfigFile(const std::string& path, TrainOptions* o) {
  std::ifstream in(path);
  if (!in) throw CommandError("cannot read config " + path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw CommandError(path + ": not JSON (" + e.what() + ")");
  }
  try {
    for (const auto& [k, v] : j.items()) {
      if (k == "net") {
        o->net = NetConfigFromJson(v, o->net);
      } else if (k == "train") {
        for (const auto& [tk, tv] : v.items()) {
          if (tk == "epochs")
            o->epochs = JsonInteger<int>(tv, tk);
          else if (tk == "batch_size")
            o->batch_size = JsonInteger<int>(tv, tk);
          else if (tk == "lr")
            o->lr = tv;
          else if (tk == "lr_final_ratio")
            o->lr_final_ratio = tv;
          else if (tk == "weight_decay")
            o->weight_decay = tv;
          else if (tk == "rotation_weight")
            o->rotation_weight = tv;
          else if (tk == "grad_clip")
            o->grad_clip = tv;
          else if (tk == "seed")
            o->seed = JsonInteger<uint64_t>(tv, tk);
          else if (tk == "threads")
            o->threads = JsonInteger<int>(tv, tk);
          else if (tk == "max_train_pairs")
            o->max_train_pairs = JsonInteger<int>(tv, tk);
          else
            throw CommandError(path + ": unknown train field '" + tk + "'");
        }
      } else {
        throw CommandError(path + ": unknown section '" + k + "' (train, net)");
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw CommandError(path + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw CommandError(path + ": " + e.what());
  }
}

TrainOptions OptionsFrom(const TrainArgs& a) {
  TrainOptions o;
  if (!a.config.empty()) ApplyConfigFile(a.config, &o);
  o.train_cache = a.train;
  o.val_cache = a.val;
  o.out_dir = a.out;
  if (a.epochs) o.epochs = *a.epochs;
  if (a.batch_size) o.batch_size = *a.batch_size;
  if (a.threads) o.threads = *a.threads;
  if (a.max_train_pairs) o.max_train_pairs = *a.max_train_pairs;
  if (a.stop_after) o.stop_after_epochs = *a.stop_after;
  if (a.lr) o.lr = *a.lr;
  if (a.seed) o.seed = *a.seed;
  o.resume = a.resume;
  o.init_model = a.init_model;
  for (const std::string& kv : a.net_overrides) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) throw CommandError("--net takes key=value, got '" + kv + "'");
    nlohmann::json v;
    try {
      v = nlohmann::json::parse(kv.substr(eq + 1));
    } catch (const std::exception&) {
      v = kv.substr(eq + 1);  // a bare word is a string
    }
    try {
      o.net = NetConfigFromJson({{kv.substr(0, eq), v}}, o.net);
    } catch (const std::invalid_argument& e) {
      throw CommandError(std::string("--net ") + kv + ": " + e.what());
    }
  }
  try {
    o.Check();
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
  return o;
}

int Run(const TrainArgs& a) {
  const TrainOptions o = OptionsFrom(a);
  std::string err;
  ParallelContext parallel;
  if (a.world_size > 1) {
    if (a.rendezvous.empty()) throw CommandError("--world-size > 1 needs --rendezvous");
    auto ctx = MakeGlooContext(a.rendezvous, a.rank, a.world_size, &err);
    if (!ctx) throw CommandError(err);
    parallel = *ctx;
  }
  ProgressBar bar(0, "train", !a.quiet && a.rank == 0);
  const auto result = Train(
      o,
      [&](int epoch, int batch, int batches, double loss) {
        bar.Set(size_t(epoch) * batches + batch, size_t(o.epochs) * batches,
                fmt::format("epoch {}/{} loss {:.4f}", epoch + 1, o.epochs, loss));
      },
      &err, parallel);
  bar.Finish();
  if (!result) throw CommandError(err);
  if (!o.init_model.empty() && !o.resume)
    std::cout << fmt::format("init {}: {} tensors copied, {} new\n", o.init_model,
                             result->init_copied, result->init_fresh);
  for (const EpochResult& e : result->epochs)
    std::cout << fmt::format("epoch {:3d}  train {:.4f}  val {:.4f}  t_f {:.2f}  R_f {:.2f}{}\n",
                             e.epoch, e.train_loss, e.val_loss, e.val_err_t_f, e.val_err_R_f,
                             e.best ? "  best" : "");
  std::cout << fmt::format("best epoch {} (val loss {:.4f}); model {}; peak RSS {:.0f} MiB\n",
                           result->best_epoch, result->best_selection_loss, result->model_path,
                           PeakRssMiB());
  return 0;
}

struct AblateArgs {
  TrainArgs train;
  std::string test, only;
};

int RunAblate(AblateArgs& a) {
  const TrainOptions o = OptionsFrom(a.train);
  std::vector<std::string> only;
  std::stringstream ss(a.only);
  for (std::string k; std::getline(ss, k, ',');) only.push_back(k);
  ProgressBar bar(0, "ablate", !a.train.quiet);
  std::string err;
  const auto rows = RunAblation(
      o, a.test.empty() ? o.val_cache : a.test, only,
      [&](int v, int nv, int epoch, int batch, int batches, double loss) {
        const size_t per = size_t(o.epochs) * batches;
        bar.Set(v * per + size_t(epoch) * batches + batch, nv * per,
                fmt::format("variant {}/{} epoch {} loss {:.4f}", v + 1, nv, epoch + 1, loss));
      },
      &err);
  bar.Finish();
  if (!rows) throw CommandError(err);
  const std::string md = AblationTableMarkdown(*rows);
  const std::filesystem::path out(o.out_dir);
  if (!WriteStringAtomically((out / "ablation.md").string(), "the ablation table", md, &err) ||
      !WriteStringAtomically((out / "ablation.csv").string(), "the ablation table",
                             AblationTableCsv(*rows), &err))
    throw CommandError(err);
  std::cout << md;
  return 0;
}

}  // namespace

void AddAblateCommand(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<AblateArgs>();
  CLI::App* sub = app.add_subcommand(
      "ablate", "Train and evaluate the paper's Table 3 variants (resumable per variant)");
  sub->add_option("--train", a->train.train, "Training cache")->required();
  sub->add_option("--val", a->train.val, "Validation cache (model selection)");
  sub->add_option("--test", a->test, "Evaluation cache (default: --val)");
  sub->add_option("--out", a->train.out, "Output folder: one folder a variant, ablation.md/csv")
      ->required();
  sub->add_option("--config", a->train.config, "JSON config of the base model and schedule");
  std::string keys;  // from the table itself, so the help never misses a variant
  for (const AblationVariant& v : Table3Variants()) keys += (keys.empty() ? "" : ", ") + v.key;
  sub->add_option("--only", a->only, "Comma-separated variant keys: " + keys);
  sub->add_option("--net", a->train.net_overrides, "Base network override key=value");
  sub->add_option("--epochs", a->train.epochs, "Epochs a variant");
  sub->add_option("--batch-size", a->train.batch_size, "Pairs per step");
  sub->add_option("--seed", a->train.seed, "Seed (the same for every variant)");
  sub->add_option("--threads", a->train.threads, "LibTorch threads");
  sub->add_option("--max-train-pairs", a->train.max_train_pairs, "Use the first N pairs only");
  sub->add_flag("--quiet", a->train.quiet, "No progress bar");
  sub->callback([a, exit_code] { *exit_code = RunAblate(*a); });
}

void AddTrainCommand(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* sub = app.add_subcommand("train", "Train the network on a training cache");
  sub->add_option("--train", a->train, "Training cache (uafusion prepare)")->required();
  sub->add_option("--val", a->val, "Validation cache (held-out scenes)");
  sub->add_option("--out", a->out, "Output folder: model.pt, checkpoint.pt, log.jsonl")->required();
  sub->add_option("--config", a->config, "JSON config: {\"train\": {...}, \"net\": {...}}");
  sub->add_option("--net", a->net_overrides, "Network config override key=value (repeatable)");
  sub->add_option("--epochs", a->epochs, "Epochs");
  sub->add_option("--batch-size", a->batch_size, "Pairs per step");
  sub->add_option("--lr", a->lr, "Initial learning rate");
  sub->add_option("--seed", a->seed, "Seed");
  sub->add_option("--threads", a->threads, "LibTorch threads");
  sub->add_option("--max-train-pairs", a->max_train_pairs, "Use the first N pairs only");
  sub->add_option("--stop-after", a->stop_after, "Stop after N epochs of this run");
  sub->add_flag("--resume", a->resume, "Continue from OUT/checkpoint.pt");
  sub->add_option("--init", a->init_model,
                  "Start from this model's weights (fine-tuning; the same network config, but for "
                  "pose_solver and pose_from_geometry, whose new heads start fresh)");
  sub->add_option("--rank", a->rank, "This process's rank (data-parallel training)");
  sub->add_option("--world-size", a->world_size, "Number of training processes");
  sub->add_option("--rendezvous", a->rendezvous,
                  "file:PATH (shared filesystem) or tcp:HOST:PORT, for --world-size > 1");
  sub->add_flag("--quiet", a->quiet, "No progress bar");
  sub->callback([a, exit_code] { *exit_code = Run(*a); });
}

}  // namespace uafusion::cli
