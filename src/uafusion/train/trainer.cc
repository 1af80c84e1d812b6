#include "uafusion/train/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <stdexcept>

#include "uafusion/data/procedural_texture.h"
#include "uafusion/data/training_cache.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/net/model_io.h"
#include "uafusion/train/pose_step.h"

namespace uafusion {

namespace fs = std::filesystem;

void TrainOptions::Check() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("TrainOptions: ") + what);
  };
  need(!train_cache.empty(), "train_cache is empty");
  need(!out_dir.empty(), "out_dir is empty");
  need(epochs >= 1, "epochs >= 1");
  need(batch_size >= 1, "batch_size >= 1");
  need(lr > 0 && lr_final_ratio > 0 && lr_final_ratio <= 1, "lr > 0, lr_final_ratio in (0, 1]");
  need(weight_decay >= 0 && rotation_weight >= 0, "weight_decay, rotation_weight >= 0");
  need(threads >= 1, "threads >= 1");
  net.Check();
}

nlohmann::json EpochResult::ToJson() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"epoch", epoch},
          {"lr", lr},
          {"train_loss", num(train_loss)},
          {"val_loss", num(val_loss)},
          {"val_err_t_g", num(val_err_t_g)},
          {"val_err_t_d", num(val_err_t_d)},
          {"val_err_t_f", num(val_err_t_f)},
          {"val_err_R_g", num(val_err_R_g)},
          {"val_err_R_d", num(val_err_R_d)},
          {"val_err_R_f", num(val_err_R_f)},
          {"seconds", seconds},
          {"pairs_per_second", pairs_per_second},
          {"best", best}};
}

std::optional<std::array<double, 5>> MedianLogLambda(const std::string& path, int max_pairs,
                                                     std::string* error) {
  auto cache = TrainingCacheReader::Open(path, error);
  if (!cache) return std::nullopt;
  std::array<std::vector<double>, 5> logs;
  const int64_t n = max_pairs > 0 ? std::min<int64_t>(max_pairs, cache->size()) : cache->size();
  for (int64_t i = 0; i < n; ++i) {
    const auto p = cache->Read(i, error);
    if (!p) return std::nullopt;
    if (!p->geometry_ok()) continue;
    for (int j = 0; j < 5; ++j)
      if (p->lambda_g[j] > 0) logs[j].push_back(std::log(p->lambda_g[j]));
  }
  std::array<double, 5> out{};
  for (int j = 0; j < 5; ++j) {
    if (logs[j].empty()) {
      *error = path + ": no pair with a geometric solution, so no median lambda_g";
      return std::nullopt;
    }
    out[j] = Median(logs[j]);
  }
  return out;
}

namespace {

uint64_t EpochSeed(uint64_t seed, int epoch, int batch) {
  return MixHash(MixHash(seed * 7919ULL + epoch) + 104729ULL * batch);
}

double CosineLr(const TrainOptions& o, int64_t step, int64_t total) {
  const double f = total > 1 ? double(step) / double(total - 1) : 0.0;
  const double lo = o.lr * o.lr_final_ratio;
  return lo + 0.5 * (o.lr - lo) * (1.0 + std::cos(M_PI * f));
}

std::optional<std::vector<CachedPair>> ReadRows(const TrainingCacheReader& cache,
                                                const std::vector<int64_t>& rows,
                                                std::string* error) {
  std::vector<CachedPair> out;
  for (int64_t r : rows) {
    auto p = cache.Read(r, error);
    if (!p) return std::nullopt;
    out.push_back(std::move(*p));
  }
  return out;
}

PoseErrors ErrorsOf(const torch::Tensor& theta_row, const PoseVector& gt) {
  PoseVector v;
  for (int j = 0; j < 5; ++j) v[j] = theta_row[j].item<double>();
  return ComputePoseErrors(PoseFromTheta(v), PoseFromTheta(gt));
}

// Every pair of a cache through the network, a batch at a time, in eval mode.
std::optional<CacheEvaluation> Evaluate(PoseNet& net, const TrainingCacheReader& cache,
                                        int batch_size, double rotation_weight,
                                        std::string* error) {
  torch::NoGradGuard no_grad;
  net->eval();
  CacheEvaluation ev;
  double loss = 0;
  const int64_t n = cache.size();
  for (int64_t begin = 0; begin < n; begin += batch_size) {
    std::vector<int64_t> rows;
    for (int64_t r = begin; r < std::min<int64_t>(n, begin + batch_size); ++r) rows.push_back(r);
    const auto pairs = ReadRows(cache, rows, error);
    if (!pairs) return std::nullopt;
    const PoseBatch b = MakePoseBatch(*pairs, net->config(), nullptr);
    const PoseStep s = RunPoseStep(net, b, rotation_weight);
    loss += s.loss.item<double>() * rows.size();
    for (size_t i = 0; i < rows.size(); ++i) {
      const CachedPair& p = (*pairs)[i];
      const PoseErrors e[3] = {p.geometry_ok() ? ErrorsOf(b.theta_g[i], p.theta_gt) : PoseErrors{},
                               ErrorsOf(s.net.theta[i], p.theta_gt),
                               ErrorsOf(s.theta_output[i], p.theta_gt)};
      for (int k = 0; k < 3; ++k) {
        ev.err_t[k].push_back(e[k].trans_deg);
        ev.err_R[k].push_back(e[k].rot_deg);
      }
      ev.geometry_ok.push_back(p.geometry_ok());
    }
  }
  if (n > 0) ev.loss = loss / n;
  return ev;
}

double MeanOf(const std::vector<double>& v) {
  return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

}  // namespace

std::optional<CacheEvaluation> EvaluateOnCache(PoseNet& net, const std::string& path,
                                               int batch_size, std::string* error) {
  auto cache = TrainingCacheReader::Open(path, error);
  if (!cache) return std::nullopt;
  return Evaluate(net, *cache, batch_size, 1.0, error);
}

namespace {

bool SaveCheckpoint(PoseNet& net, torch::optim::Adam& adam, const nlohmann::json& state,
                    const std::string& path, std::string* error) {
  const std::string tmp = path + ".tmp";
  try {
    torch::serialize::OutputArchive archive, model, optim;
    net->save(model);
    adam.save(optim);
    archive.write("model", model);
    archive.write("optimizer", optim);
    archive.write("state", c10::IValue(state.dump()));
    archive.save_to(tmp);
  } catch (const std::exception& e) {
    *error = path + ": cannot write the checkpoint (" + std::string(e.what()).substr(0, 160) + ")";
    return false;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) *error = path + ": cannot write the checkpoint (" + ec.message() + ")";
  return !ec;
}

}  // namespace

std::optional<TrainResult> Train(const TrainOptions& o_in, const TrainProgress& progress,
                                 std::string* error, const ParallelContext& par) {
  TrainOptions o = o_in;
  o.Check();
  torch::set_num_threads(o.threads);
  auto train = TrainingCacheReader::Open(o.train_cache, error);
  if (!train) return std::nullopt;
  std::optional<TrainingCacheReader> val;
  if (!o.val_cache.empty()) {
    val = TrainingCacheReader::Open(o.val_cache, error);
    if (!val) return std::nullopt;
  }
  const int64_t n_train =
      o.max_train_pairs > 0 ? std::min<int64_t>(o.max_train_pairs, train->size()) : train->size();
  if (n_train == 0) {
    *error = o.train_cache + ": no pairs";
    return std::nullopt;
  }
  if (o.net.uncertainty == UncertaintyMode::kMedian) {
    const auto m = MedianLogLambda(o.train_cache, o.max_train_pairs, error);
    if (!m) return std::nullopt;
    o.net.median_log_lambda = *m;
  }
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  const std::string ckpt = (fs::path(o.out_dir) / "checkpoint.pt").string();
  const std::string model_path = (fs::path(o.out_dir) / "model.pt").string();
  const std::string log_path = (fs::path(o.out_dir) / "log.jsonl").string();

  torch::manual_seed(o.seed);
  PoseNet net(o.net);
  torch::optim::Adam adam(net->parameters(),
                          torch::optim::AdamOptions(o.lr).weight_decay(o.weight_decay));
  TrainResult result;
  result.model_path = model_path;
  result.best_val_loss = INFINITY;
  int start_epoch = 0;
  if (o.resume) {
    if (!fs::exists(ckpt)) {
      *error = ckpt + ": no checkpoint to resume from";
      return std::nullopt;
    }
    try {
      torch::serialize::InputArchive archive, model, optim;
      archive.load_from(ckpt);
      c10::IValue state_value;
      archive.read("state", state_value);
      const nlohmann::json state = nlohmann::json::parse(state_value.toStringRef());
      if (state.at("config") != ToJson(o.net)) {
        *error = ckpt + ": the checkpoint's network config differs from this run's";
        return std::nullopt;
      }
      archive.read("model", model);
      archive.read("optimizer", optim);
      net->load(model);
      adam.load(optim);
      start_epoch = state.at("next_epoch").get<int>();
      result.best_epoch = state.at("best_epoch").get<int>();
      result.best_val_loss =
          state.at("best_val_loss").is_null() ? INFINITY : state.at("best_val_loss").get<double>();
      for (const auto& e : state.at("epochs")) {
        EpochResult r;
        r.epoch = e.at("epoch");
        r.train_loss = e.at("train_loss").is_null() ? NAN : e.at("train_loss").get<double>();
        r.val_loss = e.at("val_loss").is_null() ? NAN : e.at("val_loss").get<double>();
        r.best = e.at("best");
        result.epochs.push_back(r);
      }
    } catch (const std::exception& e) {
      *error = ckpt + ": cannot resume (" + std::string(e.what()).substr(0, 200) + ")";
      return std::nullopt;
    }
  }
  // The log holds the epochs up to the checkpoint; a killed run's later lines are dropped.
  {
    std::vector<std::string> keep;
    std::ifstream in(log_path);
    for (std::string line; std::getline(in, line);) {
      try {
        if (nlohmann::json::parse(line).at("epoch").get<int>() < start_epoch) keep.push_back(line);
      } catch (const std::exception&) {
      }
    }
    std::ofstream out(log_path, std::ios::trunc);
    for (const std::string& l : keep) out << l << "\n";
  }
  const int64_t batches = (n_train + o.batch_size - 1) / o.batch_size;
  const int64_t total_steps = batches * o.epochs;
  net->train();
  int epochs_this_run = 0;
  for (int epoch = start_epoch; epoch < o.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<int64_t> order(n_train);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937_64 shuffle_rng(EpochSeed(o.seed, epoch, -1));
    std::shuffle(order.begin(), order.end(), shuffle_rng);
    double loss_sum = 0;
    EpochResult er;
    er.epoch = epoch;
    for (int64_t b = 0; b < batches; ++b) {
      const int64_t begin = b * o.batch_size,
                    end = std::min<int64_t>(n_train, begin + o.batch_size);
      // This process's slice of the global batch.
      const int64_t n = end - begin;
      const int64_t lo = begin + n * par.rank / par.world_size,
                    hi = begin + n * (par.rank + 1) / par.world_size;
      const double lr = CosineLr(o, epoch * batches + b, total_steps);
      for (auto& g : adam.param_groups())
        static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
      er.lr = lr;
      adam.zero_grad();
      double local_loss = 0;
      if (hi > lo) {
        const auto pairs =
            ReadRows(*train, std::vector<int64_t>(order.begin() + lo, order.begin() + hi), error);
        if (!pairs) return std::nullopt;
        // The subset draws depend on the pair's place in the epoch, not on which process has it.
        std::vector<uint64_t> seeds;
        for (int64_t k = lo; k < hi; ++k) seeds.push_back(EpochSeed(o.seed, epoch, int(k) + 1));
        const PoseBatch batch = MakePoseBatch(*pairs, o.net, &seeds);
        const PoseStep s = RunPoseStep(net, batch, o.rotation_weight);
        // The mean over the global batch, whatever its split.
        const torch::Tensor loss = s.loss * (double(hi - lo) / double(n));
        loss.backward();
        local_loss = loss.item<double>();
      }
      if (par.world_size > 1) {
        std::vector<torch::Tensor> grads;
        for (auto& p : net->parameters()) {
          if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
          grads.push_back(p.grad());
        }
        grads.push_back(torch::tensor({local_loss}, torch::kFloat64));
        par.all_reduce_sum(grads);
        local_loss = grads.back().item<double>();
      }
      adam.step();
      loss_sum += local_loss;
      if (progress)
        progress(epoch, static_cast<int>(b + 1), static_cast<int>(batches),
                 loss_sum / double(b + 1));
    }
    er.train_loss = loss_sum / double(batches);
    if (val) {
      const auto v = Evaluate(net, *val, o.batch_size, o.rotation_weight, error);
      if (!v) return std::nullopt;
      net->train();
      er.val_loss = v->loss;
      er.val_err_t_g = MeanOf(v->err_t[0]), er.val_err_t_d = MeanOf(v->err_t[1]);
      er.val_err_t_f = MeanOf(v->err_t[2]);
      er.val_err_R_g = MeanOf(v->err_R[0]), er.val_err_R_d = MeanOf(v->err_R[1]);
      er.val_err_R_f = MeanOf(v->err_R[2]);
    } else {
      er.val_loss = NAN;
    }
    er.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    er.pairs_per_second = n_train / er.seconds;
    const double score = std::isfinite(er.val_loss) ? er.val_loss : er.train_loss;
    er.best = score < result.best_val_loss;
    if (er.best) {
      result.best_val_loss = score;
      result.best_epoch = epoch;
      if (par.rank == 0 && !SaveModel(net, model_path, error)) return std::nullopt;
    }
    result.epochs.push_back(er);
    if (par.rank == 0) {
      std::ofstream(log_path, std::ios::app) << er.ToJson().dump() << "\n";
      nlohmann::json state = {{"config", ToJson(o.net)},
                              {"next_epoch", epoch + 1},
                              {"best_epoch", result.best_epoch},
                              {"best_val_loss", std::isfinite(result.best_val_loss)
                                                    ? nlohmann::json(result.best_val_loss)
                                                    : nlohmann::json()},
                              {"epochs", nlohmann::json::array()}};
      for (const EpochResult& e : result.epochs) state["epochs"].push_back(e.ToJson());
      if (!SaveCheckpoint(net, adam, state, ckpt, error)) return std::nullopt;
    }
    if (o.stop_after_epochs > 0 && ++epochs_this_run >= o.stop_after_epochs) break;
  }
  return result;
}

}  // namespace uafusion
