#include "uafusion/train/trainer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <stdexcept>

#include "uafusion/data/training_cache.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/net/model_io.h"
#include "uafusion/train/pose_step.h"
#include "uafusion/util/atomic_file.h"
#include "uafusion/util/hash.h"
#include "uafusion/util/json_number.h"
#include "uafusion/util/statistics.h"
#include "uafusion/util/timer.h"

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
  need(grad_clip >= 0 && std::isfinite(grad_clip), "grad_clip >= 0 and finite");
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

EpochResult EpochResult::FromJson(const nlohmann::json& j) {
  auto num = [](const nlohmann::json& v) { return v.is_null() ? NAN : v.get<double>(); };
  // Absent: the default (a record written before the field existed).
  auto optional_num = [&](const char* key, double* v) {
    if (j.contains(key)) *v = num(j.at(key));
  };
  EpochResult r;
  r.epoch = JsonInteger<int>(j.at("epoch"), "epoch");
  r.train_loss = num(j.at("train_loss"));
  r.val_loss = num(j.at("val_loss"));
  r.best = j.at("best").get<bool>();
  optional_num("lr", &r.lr);
  optional_num("val_err_t_g", &r.val_err_t_g);
  optional_num("val_err_t_d", &r.val_err_t_d);
  optional_num("val_err_t_f", &r.val_err_t_f);
  optional_num("val_err_R_g", &r.val_err_R_g);
  optional_num("val_err_R_d", &r.val_err_R_d);
  optional_num("val_err_R_f", &r.val_err_R_f);
  optional_num("seconds", &r.seconds);
  optional_num("pairs_per_second", &r.pairs_per_second);
  return r;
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

// Every draw of an epoch comes from its own stream, a pure function of (seed, epoch, stream), so
// a resumed run draws what an uninterrupted one does: kShuffleStream orders the epoch's pairs,
// and SubsetStream(k) draws the point subset of the pair at position k of that order (whichever
// process and batch it falls to).
constexpr int kShuffleStream = -1;
int SubsetStream(int64_t position) { return static_cast<int>(position) + 1; }

uint64_t EpochSeed(uint64_t seed, int epoch, int stream) {
  return MixHash(MixHash(seed * 7919ULL + epoch) + 104729ULL * stream);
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

void Add(const torch::Tensor& theta_row, const PoseVector& gt, MethodErrors* errors) {
  PoseVector v;
  for (int j = 0; j < 5; ++j) v[j] = theta_row[j].item<double>();
  const PoseErrors e = ComputePoseErrors(PoseFromTheta(v), PoseFromTheta(gt));
  errors->err_t.push_back(e.trans_deg);
  errors->err_R.push_back(e.rot_deg);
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
      if (p.geometry_ok()) {
        Add(b.theta_g[i], p.theta_gt, &ev.geometric);
      } else {
        ev.geometric.err_t.push_back(PoseErrors{}.trans_deg);
        ev.geometric.err_R.push_back(PoseErrors{}.rot_deg);
      }
      Add(s.net.theta[i], p.theta_gt, &ev.network);
      Add(s.theta_output[i], p.theta_gt, &ev.output);
      ev.geometry_ok.push_back(p.geometry_ok());
    }
  }
  if (n > 0) ev.loss = loss / n;
  return ev;
}

}  // namespace

std::optional<CacheEvaluation> EvaluateOnCache(PoseNet& net, const std::string& path,
                                               int batch_size, std::string* error) {
  auto cache = TrainingCacheReader::Open(path, error);
  if (!cache) return std::nullopt;
  return Evaluate(net, *cache, batch_size, 1.0, error);
}

namespace {

// ------------------------------------------------------------------------ a run's files

struct RunFiles {
  std::string checkpoint;  // the network, Adam's state and the record, at each epoch's end
  std::string model;       // the best epoch's network
  std::string log;         // one JSON line an epoch
};

RunFiles MakeRunFiles(const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  const fs::path d(out_dir);
  return {(d / "checkpoint.pt").string(), (d / "model.pt").string(), (d / "log.jsonl").string()};
}

// Checkpoint keys. The selection loss was written as best_val_loss before, and is read so too.
constexpr const char* kBestLossKey = "best_selection_loss";
constexpr const char* kOldBestLossKey = "best_val_loss";

nlohmann::json CheckpointState(const NetConfig& config, int next_epoch, const TrainResult& r) {
  const double best = r.best_selection_loss;
  nlohmann::json state = {
      {"config", ToJson(config)},
      {"next_epoch", next_epoch},
      {"best_epoch", r.best_epoch},
      {kBestLossKey, std::isfinite(best) ? nlohmann::json(best) : nlohmann::json()},
      {"epochs", nlohmann::json::array()}};
  for (const EpochResult& e : r.epochs) state["epochs"].push_back(e.ToJson());
  return state;
}

bool SaveCheckpoint(PoseNet& net, torch::optim::Adam& adam, const nlohmann::json& state,
                    const std::string& path, std::string* error) {
  auto write = [&](const std::string& tmp, std::string* err) {
    torch::serialize::OutputArchive archive, model, optim;
    net->save(model);
    adam.save(optim);
    archive.write("model", model);
    archive.write("optimizer", optim);
    const std::string text = state.dump();
    archive.write("state", c10::IValue(text));
    // The network and the record, checked on resume (Adam's moments are not covered).
    archive.write("uafusion_sha256", c10::IValue(NetworkDigest(net, {text})));
    return WriteArchiveBytes(archive, tmp, err);
  };
  return WriteFileAtomically(path, "the checkpoint", write, error);
}

// The network, Adam and the record of the epochs before next_epoch (*start_epoch), from the
// checkpoint of a run with this network config. Throws on a damaged checkpoint.
bool LoadCheckpoint(const std::string& path, const NetConfig& config, PoseNet& net,
                    torch::optim::Adam& adam, TrainResult* result, int* start_epoch,
                    std::string* error) {
  torch::serialize::InputArchive archive, model, optim;
  if (!OpenCheckedArchive(path, &archive, error)) return false;
  c10::IValue state_value;
  archive.read("state", state_value);
  const nlohmann::json state = nlohmann::json::parse(state_value.toStringRef());
  if (state.at("config") != ToJson(config)) {
    *error = path + ": the checkpoint's network config differs from this run's";
    return false;
  }
  archive.read("model", model);
  archive.read("optimizer", optim);
  net->load(model);
  adam.load(optim);
  c10::IValue digest;
  if (archive.try_read("uafusion_sha256", digest) &&
      (!digest.isString() ||
       digest.toStringRef() != NetworkDigest(net, {state_value.toStringRef()}))) {
    *error = path + ": checksum mismatch (uafusion_sha256): the checkpoint is damaged";
    return false;
  }
  *start_epoch = JsonInteger<int>(state.at("next_epoch"), "next_epoch");
  result->best_epoch = JsonInteger<int>(state.at("best_epoch"), "best_epoch");
  const nlohmann::json& best =
      state.at(state.contains(kBestLossKey) ? kBestLossKey : kOldBestLossKey);
  result->best_selection_loss = best.is_null() ? INFINITY : best.get<double>();
  for (const auto& e : state.at("epochs")) result->epochs.push_back(EpochResult::FromJson(e));
  return true;
}

bool Resume(const std::string& path, const NetConfig& config, PoseNet& net,
            torch::optim::Adam& adam, TrainResult* result, int* start_epoch, std::string* error) {
  if (!fs::exists(path)) {
    *error = path + ": no checkpoint to resume from";
    return false;
  }
  try {
    return LoadCheckpoint(path, config, net, adam, result, start_epoch, error);
  } catch (const std::exception& e) {
    *error = path + ": cannot resume (" + std::string(e.what()).substr(0, 200) + ")";
    return false;
  }
}

// The log holds the epochs up to the checkpoint; a killed run's later lines are dropped.
bool KeepLogBefore(const std::string& path, int start_epoch, std::string* error) {
  std::string keep;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    try {
      if (JsonInteger<int>(nlohmann::json::parse(line).at("epoch"), "epoch") < start_epoch)
        keep += line + "\n";
    } catch (const std::exception&) {
    }
  }
  return WriteStringAtomically(path, "the training log", keep, error);
}

// ------------------------------------------------------------------------------- an epoch

// What the epochs of a run share.
struct TrainRun {
  const TrainOptions& o;
  const ParallelContext& par;
  const TrainingCacheReader& train;
  int64_t n_train;  // the first this many cache rows are trained on
  int64_t batches;  // global batches an epoch
  PoseNet& net;
  torch::optim::Adam& adam;
};

void SetLr(torch::optim::Adam& adam, double lr) {
  for (auto& g : adam.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

// This process's slice [lo, hi) of the global batch [begin, end) of the epoch's order, forward
// and backward, its loss scaled by the slice's share of the global batch (0 for an empty slice).
std::optional<double> BackwardOnSlice(const TrainRun& run, int epoch,
                                      const std::vector<int64_t>& order, int64_t begin, int64_t end,
                                      std::string* error) {
  const int64_t n = end - begin;
  const int64_t lo = begin + n * run.par.rank / run.par.world_size,
                hi = begin + n * (run.par.rank + 1) / run.par.world_size;
  if (hi <= lo) return 0.0;
  const auto pairs =
      ReadRows(run.train, std::vector<int64_t>(order.begin() + lo, order.begin() + hi), error);
  if (!pairs) return std::nullopt;
  std::vector<uint64_t> seeds;
  for (int64_t k = lo; k < hi; ++k) seeds.push_back(EpochSeed(run.o.seed, epoch, SubsetStream(k)));
  const PoseBatch batch = MakePoseBatch(*pairs, run.o.net, &seeds);
  const PoseStep s = RunPoseStep(run.net, batch, run.o.rotation_weight);
  // The mean over the global batch, whatever its split.
  const torch::Tensor loss = s.loss * (double(hi - lo) / double(n));
  loss.backward();
  return loss.item<double>();
}

// With several processes, the gradients and the loss summed over them: the global batch's.
double SumOverProcesses(const TrainRun& run, double local_loss) {
  if (run.par.world_size <= 1) return local_loss;
  std::vector<torch::Tensor> grads;
  for (auto& p : run.net->parameters()) {
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  grads.push_back(torch::tensor({local_loss}, torch::kFloat64));
  run.par.all_reduce_sum(grads);
  return grads.back().item<double>();
}

// Clips the summed gradient to grad_clip; false (and the gradient left out) when it is not finite.
bool GradientIsUsable(const TrainRun& run) {
  const double max_norm =
      run.o.grad_clip > 0 ? run.o.grad_clip : std::numeric_limits<double>::infinity();
  const double norm = torch::nn::utils::clip_grad_norm_(run.net->parameters(), max_norm);
  return std::isfinite(norm);
}

// One pass over the training pairs in the epoch's order, an optimizer step a global batch: sets
// er's lr (the last step's) and train_loss.
bool TrainEpoch(const TrainRun& run, int epoch, const TrainProgress& progress, EpochResult* er,
                std::string* error) {
  std::vector<int64_t> order(run.n_train);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 shuffle_rng(EpochSeed(run.o.seed, epoch, kShuffleStream));
  std::shuffle(order.begin(), order.end(), shuffle_rng);
  double loss_sum = 0;
  for (int64_t b = 0; b < run.batches; ++b) {
    const int64_t begin = b * run.o.batch_size,
                  end = std::min<int64_t>(run.n_train, begin + run.o.batch_size);
    er->lr = CosineLr(run.o, epoch * run.batches + b, run.batches * run.o.epochs);
    SetLr(run.adam, er->lr);
    run.adam.zero_grad();
    const std::optional<double> local_loss = BackwardOnSlice(run, epoch, order, begin, end, error);
    if (!local_loss) return false;
    const double loss = SumOverProcesses(run, *local_loss);
    if (GradientIsUsable(run)) run.adam.step();
    loss_sum += loss;
    if (progress)
      progress(epoch, static_cast<int>(b + 1), static_cast<int>(run.batches),
               loss_sum / double(b + 1));
  }
  er->train_loss = loss_sum / double(run.batches);
  return true;
}

// er's validation loss and mean errors; NaN loss without a validation cache.
bool Validate(const TrainRun& run, const TrainingCacheReader* val, EpochResult* er,
              std::string* error) {
  if (!val) {
    er->val_loss = NAN;
    return true;
  }
  const auto v = Evaluate(run.net, *val, run.o.batch_size, run.o.rotation_weight, error);
  if (!v) return false;
  run.net->train();
  er->val_loss = v->loss;
  er->val_err_t_g = Mean(v->geometric.err_t), er->val_err_t_d = Mean(v->network.err_t);
  er->val_err_t_f = Mean(v->output.err_t);
  er->val_err_R_g = Mean(v->geometric.err_R), er->val_err_R_d = Mean(v->network.err_R);
  er->val_err_R_f = Mean(v->output.err_R);
  return true;
}

// The epoch's end: the best epoch so far keeps its model (selected by best_selection_loss);
// rank 0 appends the log line and writes the checkpoint.
bool RecordEpoch(const TrainRun& run, const RunFiles& files, EpochResult er, TrainResult* result,
                 std::string* error) {
  const double selection_loss = std::isfinite(er.val_loss) ? er.val_loss : er.train_loss;
  er.best = selection_loss < result->best_selection_loss;
  const bool rank0 = run.par.rank == 0;
  if (er.best) {
    result->best_selection_loss = selection_loss;
    result->best_epoch = er.epoch;
    if (rank0 && !SaveModel(run.net, files.model, error)) return false;
  }
  result->epochs.push_back(er);
  if (!rank0) return true;
  if (!AppendStringToFile(files.log, "the training log", er.ToJson().dump() + "\n", error))
    return false;
  return SaveCheckpoint(run.net, run.adam, CheckpointState(run.o.net, er.epoch + 1, *result),
                        files.checkpoint, error);
}

// The training cache (the first n_train of its rows are used) and the validation cache.
bool OpenCaches(const TrainOptions& o, std::optional<TrainingCacheReader>* train,
                std::optional<TrainingCacheReader>* val, int64_t* n_train, std::string* error) {
  *train = TrainingCacheReader::Open(o.train_cache, error);
  if (!*train) return false;
  if (!o.val_cache.empty()) {
    *val = TrainingCacheReader::Open(o.val_cache, error);
    if (!*val) return false;
  }
  const int64_t size = (*train)->size();
  *n_train = o.max_train_pairs > 0 ? std::min<int64_t>(o.max_train_pairs, size) : size;
  if (*n_train == 0) {
    *error = o.train_cache + ": no pairs";
    return false;
  }
  return true;
}

PoseNet SeededNet(const NetConfig& config, uint64_t seed) {
  torch::manual_seed(seed);
  return PoseNet(config);
}

// Copies the weights of the model at path into net (fine-tuning); false with *error when it does
// not load or its architecture differs from net's. Only pose_solver and pose_from_geometry may
// differ: then a tensor of the same name and shape is copied and the rest (a head the model lacks)
// start fresh.
bool InitFromModel(const std::string& path, PoseNet& net, TrainResult* result, std::string* error) {
  std::optional<PoseNet> init = LoadModel(path, error);
  if (!init) return false;
  NetConfig a = (*init)->config(), b = net->config();
  // What only inference or the loss reads is free to differ; the architecture is not.
  a.gate = b.gate;
  a.inlier_dropout = b.inlier_dropout;
  a.inlier_threshold = b.inlier_threshold;
  a.essential_loss_weight = b.essential_loss_weight;
  a.pose_solver = b.pose_solver;
  a.pose_from_geometry = b.pose_from_geometry;
  if (ToJson(a) != ToJson(b)) {
    *error = path + ": its network config differs from the training config: " + ToJson(a).dump() +
             " against " + ToJson(b).dump();
    return false;
  }
  torch::NoGradGuard no_grad;
  const auto from = (*init)->named_parameters(), from_buffers = (*init)->named_buffers();
  auto copy = [result](torch::OrderedDict<std::string, torch::Tensor> to,
                       const torch::OrderedDict<std::string, torch::Tensor>& source) {
    for (auto& p : to) {
      const torch::Tensor* q = source.find(p.key());
      const bool same = q && q->sizes() == p.value().sizes();
      if (same) p.value().copy_(*q);
      ++(same ? result->init_copied : result->init_fresh);
    }
  };
  copy(net->named_parameters(), from);
  copy(net->named_buffers(), from_buffers);
  return true;
}

}  // namespace

std::optional<TrainResult> Train(const TrainOptions& o_in, const TrainProgress& progress,
                                 std::string* error, const ParallelContext& par) {
  TrainOptions o = o_in;
  o.Check();
  torch::set_num_threads(o.threads);
  std::optional<TrainingCacheReader> train, val;
  int64_t n_train = 0;
  if (!OpenCaches(o, &train, &val, &n_train, error)) return std::nullopt;
  if (o.net.uncertainty == UncertaintyMode::kMedian) {
    const auto m = MedianLogLambda(o.train_cache, o.max_train_pairs, error);
    if (!m) return std::nullopt;
    o.net.median_log_lambda = *m;
  }
  const RunFiles files = MakeRunFiles(o.out_dir);
  PoseNet net = SeededNet(o.net, o.seed);
  torch::optim::Adam adam(net->parameters(),
                          torch::optim::AdamOptions(o.lr).weight_decay(o.weight_decay));
  TrainResult result;
  result.model_path = files.model;
  result.best_selection_loss = INFINITY;
  int start_epoch = 0;
  if (!o.init_model.empty() && !o.resume && !InitFromModel(o.init_model, net, &result, error))
    return std::nullopt;
  if (o.resume && !Resume(files.checkpoint, o.net, net, adam, &result, &start_epoch, error))
    return std::nullopt;
  // Rank 0 alone writes the log (RecordEpoch), so it alone trims it.
  if (par.rank == 0 && !KeepLogBefore(files.log, start_epoch, error)) return std::nullopt;
  const TrainRun run{o,   par, *train, n_train, (n_train + o.batch_size - 1) / o.batch_size,
                     net, adam};
  net->train();
  for (int epoch = start_epoch, this_run = 0; epoch < o.epochs; ++epoch) {
    const Timer timer;
    EpochResult er;
    er.epoch = epoch;
    if (!TrainEpoch(run, epoch, progress, &er, error) ||
        !Validate(run, val ? &*val : nullptr, &er, error))
      return std::nullopt;
    er.seconds = timer.ElapsedSeconds();
    er.pairs_per_second = n_train / er.seconds;
    if (!RecordEpoch(run, files, er, &result, error)) return std::nullopt;
    if (o.stop_after_epochs > 0 && ++this_run >= o.stop_after_epochs) break;
  }
  return result;
}

}  // namespace uafusion
