#include "cache_build_flags.h"

#include <cstdio>

#include "commands.h"

namespace uafusion::cli {

void AddCacheBuildFlags(CLI::App* app, CacheBuildOptions* o, std::string* shard) {
  app->add_option("--width", o->width, "Network image width")->capture_default_str();
  app->add_option("--height", o->height, "Network image height")->capture_default_str();
  app->add_option("--threads", o->num_threads, "Rows made in parallel")->capture_default_str();
  app->add_option("--shard", *shard, "K/N: only the rows with index % N == K");
  app->add_option("--deflate", o->deflate, "HDF5 deflate level, 0 to 9")->capture_default_str();
}

void ParseShardFlag(const std::string& s, CacheBuildOptions* o) {
  if (s.empty()) return;
  int k = -1, n = -1;
  char slash = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &k, &slash, &n, &extra) != 3 || slash != '/' || n < 1 ||
      k < 0 || k >= n)
    throw CommandError("--shard must be K/N with 0 <= K < N, e.g. 0/4 (got '" + s + "')");
  o->shard = k;
  o->num_shards = n;
}

}  // namespace uafusion::cli
