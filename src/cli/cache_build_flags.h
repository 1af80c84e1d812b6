// The flags of the commands that build a training cache resumably (prepare, gencorr): the
// network image size, threads, shard and deflate of CacheBuildOptions, and its progress bar.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <mutex>
#include <string>

#include "progress_bar.h"
#include "uafusion/data/prepare_cache.h"

namespace uafusion::cli {

// --width, --height, --threads, --shard K/N (into *shard, for ParseShardFlag), --deflate; the
// defaults are *options' own.
void AddCacheBuildFlags(CLI::App* app, CacheBuildOptions* options, std::string* shard);

// "K/N" into options->shard and num_shards (nothing when empty); throws CommandError.
void ParseShardFlag(const std::string& shard, CacheBuildOptions* options);

// A progress callback that moves *bar (the workers call it one at a time already; the mutex
// keeps the bar safe should that change).
class CacheProgressBar {
 public:
  CacheProgressBar(const std::string& label, bool enabled) : bar_(0, label, enabled) {}
  CacheProgress Callback() {
    return [this](int done, int total, const std::string& status) {
      std::lock_guard<std::mutex> lock(mu_);
      bar_.Set(done, total, status);
    };
  }
  void Finish() { bar_.Finish(); }

 private:
  ProgressBar bar_;
  std::mutex mu_;
};

}  // namespace uafusion::cli
