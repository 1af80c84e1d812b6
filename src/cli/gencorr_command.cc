// uafusion gencorr --out cache.h5 --count N [--seed S] [--shard K/N]: a training cache of generated
// correspondence-level samples (data/correspondence_generator.h), solved by the geometric solver,
// with blank images; resumable and sharded like prepare (data/prepare_cache.h).
#include <fmt/format.h>

#include <iostream>

#include "cache_build_flags.h"
#include "commands.h"
#include "resource_usage.h"
#include "uafusion/data/correspondence_generator.h"

namespace uafusion::cli {

namespace {

struct GencorrArgs {
  std::string out, shard;
  bool quiet = false;
  CorrespondenceCacheOptions options;
};

int Run(GencorrArgs& a) {
  ParseShardFlag(a.shard, &a.options);
  try {
    a.options.Check();
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
  CacheProgressBar bar("gencorr", !a.quiet);
  std::string err;
  const auto report = GenerateCorrespondenceCache(a.options, a.out, bar.Callback(), &err);
  bar.Finish();
  if (!report) throw CommandError(err);
  const double failed_share =
      report->processed > 0 ? double(report->geometry_failed) / report->processed : 0.0;
  std::cout << fmt::format(
      "{}: {} samples in shard {}/{}; {} done before, {} made now ({} with geometry failed, "
      "{:.1f}%) in {:.1f} s ({:.1f} ms a sample); the cache holds {} pairs; peak RSS {:.0f} MiB\n",
      a.out, report->in_shard, a.options.shard, a.options.num_shards, report->already_done,
      report->processed, report->geometry_failed, 100.0 * failed_share, report->seconds,
      report->processed > 0 ? 1e3 * report->seconds / report->processed : 0.0, report->cache_pairs,
      PeakRssMiB());
  return 0;
}

}  // namespace

void AddGencorrCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<GencorrArgs>();
  CorrespondenceCacheOptions& o = args->options;
  o.width = 128;  // the points matter here, not the blank images: keep the rows small
  o.height = 96;
  CLI::App* sub = app.add_subcommand(
      "gencorr",
      "Generate correspondence-level training samples (no images), solve each, write the cache");
  sub->add_option("--out", args->out, "The cache (.h5); OUT.parts/ holds finished samples")
      ->required();
  sub->add_option("--count", o.count, "Samples (rows 0 to N-1)")->required();
  sub->add_option("--seed", o.seed, "Row i is drawn from MixHash(MixHash(seed) + i)")
      ->capture_default_str();
  AddCacheBuildFlags(sub, &o, &args->shard);
  sub->add_option("--rows-per-part", o.rows_per_part,
                  "Samples per part file (what a kill can lose per thread)")
      ->capture_default_str();
  sub->add_flag("--quiet", args->quiet, "No progress bar");
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
