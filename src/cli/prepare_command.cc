// uafusion prepare (--pairs FILE | --dataset SPEC) --out cache.h5 [--shard K/N]: the training
// cache (data/training_cache.h), resumable and sharded (data/prepare_cache.h).
// uafusion prepare --merge --out cache.h5 shard0.h5 shard1.h5 ...: one cache from the shards.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "cache_build_flags.h"
#include "commands.h"
#include "pipeline_flags.h"
#include "resource_usage.h"
#include "uafusion/data/prepare_cache.h"
#include "uafusion/io/dataset_readers.h"

namespace uafusion::cli {

namespace {

struct PrepareArgs {
  std::string pairs, dataset, out, shard;
  bool merge = false, concatenate = false, quiet = false;
  std::vector<std::string> inputs;
  int max_pairs = 0;
  PrepareOptions options;
  PipelineFlags flags;
};

int Merge(const PrepareArgs& a) {
  if (a.inputs.empty()) throw CommandError("--merge needs the shard caches to merge");
  if (std::filesystem::exists(a.out))
    throw CommandError(a.out + " exists; merge writes a new file");
  std::string err;
  const auto n = MergeTrainingCaches(a.inputs, a.out, a.options.deflate, &err, a.concatenate);
  if (!n) throw CommandError(err);
  std::cout << fmt::format("merged {} caches: {} pairs into {}\n", a.inputs.size(), *n, a.out);
  return 0;
}

int Run(PrepareArgs& a) {
  if (a.merge) return Merge(a);
  if (!a.inputs.empty()) throw CommandError("positional caches are for --merge only");
  ResolvePipelineFlags(a.flags, &a.options.pipeline);
  // The rows are made side by side already.
  if (a.options.num_threads > 1) a.options.pipeline.geometric.num_threads = 1;
  ParseShardFlag(a.shard, &a.options);
  if (a.pairs.empty() == a.dataset.empty())
    throw CommandError("give exactly one of --pairs and --dataset");
  try {
    a.options.Check();
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
  std::string err;
  a.options.source = a.pairs.empty() ? a.dataset : a.pairs;
  auto pairs = a.pairs.empty() ? ReadDataset(a.dataset, &err) : ReadPairsFile(a.pairs, &err);
  if (!pairs) throw CommandError(err);
  if (pairs->empty()) throw CommandError(a.options.source + ": no pairs");
  for (const PairRecord& p : *pairs)
    if (!p.has_intrinsics || !p.has_ground_truth)
      throw CommandError(fmt::format("{}:{}: prepare needs K0, K1 and T_0to1 on every line",
                                     a.options.source, p.line));
  if (a.max_pairs > 0 && static_cast<int>(pairs->size()) > a.max_pairs) pairs->resize(a.max_pairs);
  CacheProgressBar bar("prepare", !a.quiet);
  const auto report = PrepareCache(*pairs, a.out, a.options, bar.Callback(), &err);
  bar.Finish();
  if (!report) throw CommandError(err);
  std::cout << fmt::format(
      "{}: {} pairs in shard {}/{}; {} done before, {} solved now ({} with geometry failed, "
      "kept with lambda_g = 0) in {:.1f} s ({:.2f} pairs/s); the cache holds {} pairs; peak RSS "
      "{:.0f} MiB\n",
      a.out, report->in_shard, a.options.shard, a.options.num_shards, report->already_done,
      report->processed, report->geometry_failed, report->seconds,
      report->seconds > 0 ? report->processed / report->seconds : 0.0, report->cache_pairs,
      PeakRssMiB());
  if (report->image_errors > 0)
    throw CommandError(
        fmt::format("{} pairs not cached, their images did not read (first: {}); "
                    "fix them and run again to add them",
                    report->image_errors, report->first_image_error));
  NoteSigmaCorrection(a.flags, a.options.pipeline.geometric);  // the cache stores lambda_g as it is
  return 0;
}

}  // namespace

void AddPrepareCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<PrepareArgs>();
  CLI::App* sub = app.add_subcommand(
      "prepare", "Run the geometric solver once per pair and write the HDF5 training cache");
  sub->add_option("--pairs", args->pairs, "SuperGlue pairs file with K and T_0to1");
  sub->add_option("--dataset", args->dataset, "A dataset spec, as for eval --dataset");
  sub->add_option("--out", args->out, "The cache (.h5); OUT.parts/ holds finished pairs")
      ->required();
  AddCacheBuildFlags(sub, &args->options, &args->shard);
  sub->add_option("--max-pairs", args->max_pairs, "Use at most this many pairs (0: all)");
  sub->add_flag("--merge", args->merge, "Merge the positional caches into --out");
  sub->add_flag("--concatenate", args->concatenate,
                "With --merge: the inputs are different sources; their rows follow one another, "
                "renumbered (not shards of one list)");
  sub->add_option("inputs", args->inputs, "Caches to merge (with --merge)");
  sub->add_flag("--quiet", args->quiet, "No progress bar");
  AddPipelineFlags(sub, &args->options.pipeline, &args->flags);
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
