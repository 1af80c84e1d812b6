#include "uafusion/data/training_cache.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <tuple>

#include "uafusion/io/hdf5_file.h"

namespace uafusion {

namespace {

constexpr const char* kFormat = "uafusion-training-cache";

std::array<double, 4> Intrinsics(const Camera& c) { return {c.fx, c.fy, c.cx, c.cy}; }
Camera CameraFrom(const double* v) { return Camera{v[0], v[1], v[2], v[3]}; }

// Row-major copies, so that h5py sees [.., 5, 5] and [.., 4, 4] as written.
std::vector<double> RowMajor(const Eigen::MatrixXd& M) {
  std::vector<double> out;
  for (int r = 0; r < M.rows(); ++r)
    for (int c = 0; c < M.cols(); ++c) out.push_back(M(r, c));
  return out;
}

struct Datasets {
  h5::Handle images, index, image0, image1, status, theta_g, lambda_g, covariance_g, theta_gt,
      T_0to1, K0, K1, K0_net, K1_net, match_offset, match_count, report, px, normalized, inlier,
      score;
  bool AllValid() const {
    for (const h5::Handle* h :
         {&images,       &index,       &image0, &image1, &status,     &theta_g, &lambda_g,
          &covariance_g, &theta_gt,    &T_0to1, &K0,     &K1,         &K0_net,  &K1_net,
          &match_offset, &match_count, &report, &px,     &normalized, &inlier,  &score})
      if (!h->valid()) return false;
    return true;
  }
};

Datasets OpenAll(hid_t f) {
  Datasets d;
  d.images = h5::OpenDataset(f, "images");
  d.index = h5::OpenDataset(f, "pairs/index");
  d.image0 = h5::OpenDataset(f, "pairs/image0");
  d.image1 = h5::OpenDataset(f, "pairs/image1");
  d.status = h5::OpenDataset(f, "pairs/status");
  d.theta_g = h5::OpenDataset(f, "pairs/theta_g");
  d.lambda_g = h5::OpenDataset(f, "pairs/lambda_g");
  d.covariance_g = h5::OpenDataset(f, "pairs/covariance_g");
  d.theta_gt = h5::OpenDataset(f, "pairs/theta_gt");
  d.T_0to1 = h5::OpenDataset(f, "pairs/T_0to1");
  d.K0 = h5::OpenDataset(f, "pairs/K0");
  d.K1 = h5::OpenDataset(f, "pairs/K1");
  d.K0_net = h5::OpenDataset(f, "pairs/K0_net");
  d.K1_net = h5::OpenDataset(f, "pairs/K1_net");
  d.match_offset = h5::OpenDataset(f, "pairs/match_offset");
  d.match_count = h5::OpenDataset(f, "pairs/match_count");
  d.report = h5::OpenDataset(f, "pairs/report");
  d.px = h5::OpenDataset(f, "matches/px");
  d.normalized = h5::OpenDataset(f, "matches/normalized");
  d.inlier = h5::OpenDataset(f, "matches/inlier");
  d.score = h5::OpenDataset(f, "matches/score");
  return d;
}

}  // namespace

// ------------------------------------------------------------------------------------ writer

struct TrainingCacheWriter::Impl {
  h5::Handle file;
  Datasets ds;
  int width = 0, height = 0;
  int64_t num_matches = 0;
};

TrainingCacheWriter::TrainingCacheWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TrainingCacheWriter::TrainingCacheWriter(TrainingCacheWriter&&) noexcept = default;
TrainingCacheWriter& TrainingCacheWriter::operator=(TrainingCacheWriter&&) noexcept = default;
TrainingCacheWriter::~TrainingCacheWriter() = default;

std::optional<TrainingCacheWriter> TrainingCacheWriter::Create(const std::string& path, int width,
                                                               int height,
                                                               const std::string& source,
                                                               int deflate, std::string* error) {
  if (width < 8 || height < 8 || deflate < 0 || deflate > 9)
    throw std::invalid_argument("TrainingCacheWriter: width/height >= 8 and deflate in [0, 9]");
  auto impl = std::make_unique<Impl>();
  impl->file = h5::CreateFile(path);
  if (!impl->file.valid()) {
    *error = path + ": cannot create";
    return std::nullopt;
  }
  const hid_t f = impl->file.get();
  h5::WriteStringAttribute(f, "format", kFormat);
  h5::WriteIntAttribute(f, "version", {kTrainingCacheVersion});
  h5::WriteIntAttribute(f, "width", {width});
  h5::WriteIntAttribute(f, "height", {height});
  h5::WriteStringAttribute(f, "source", source);
  std::string columns;
  for (const char* c : kReportColumns) columns += std::string(columns.empty() ? "" : ",") + c;
  const hsize_t H = height, W = width;
  Datasets& d = impl->ds;
  d.images = h5::CreateRows<uint8_t>(f, "images", {2, H, W, 3}, 1, deflate);
  d.index = h5::CreateRows<int64_t>(f, "pairs/index", {}, 1024, 0);
  d.image0 = h5::CreateStringRows(f, "pairs/image0", 256);
  d.image1 = h5::CreateStringRows(f, "pairs/image1", 256);
  d.status = h5::CreateRows<int32_t>(f, "pairs/status", {}, 1024, 0);
  d.theta_g = h5::CreateRows<double>(f, "pairs/theta_g", {5}, 256, 0);
  d.lambda_g = h5::CreateRows<double>(f, "pairs/lambda_g", {5}, 256, 0);
  d.covariance_g = h5::CreateRows<double>(f, "pairs/covariance_g", {5, 5}, 256, 0);
  d.theta_gt = h5::CreateRows<double>(f, "pairs/theta_gt", {5}, 256, 0);
  d.T_0to1 = h5::CreateRows<double>(f, "pairs/T_0to1", {4, 4}, 256, 0);
  d.K0 = h5::CreateRows<double>(f, "pairs/K0", {4}, 256, 0);
  d.K1 = h5::CreateRows<double>(f, "pairs/K1", {4}, 256, 0);
  d.K0_net = h5::CreateRows<double>(f, "pairs/K0_net", {4}, 256, 0);
  d.K1_net = h5::CreateRows<double>(f, "pairs/K1_net", {4}, 256, 0);
  d.match_offset = h5::CreateRows<int64_t>(f, "pairs/match_offset", {}, 1024, 0);
  d.match_count = h5::CreateRows<int32_t>(f, "pairs/match_count", {}, 1024, 0);
  d.report = h5::CreateRows<double>(f, "pairs/report", {kNumReportColumns}, 256, 0);
  d.px = h5::CreateRows<float>(f, "matches/px", {4}, 4096, deflate);
  d.normalized = h5::CreateRows<float>(f, "matches/normalized", {4}, 4096, deflate);
  d.inlier = h5::CreateRows<uint8_t>(f, "matches/inlier", {}, 4096, deflate);
  d.score = h5::CreateRows<float>(f, "matches/score", {}, 4096, deflate);
  if (!d.AllValid()) {
    *error = path + ": cannot create the cache's datasets";
    return std::nullopt;
  }
  h5::WriteStringAttribute(d.report.get(), "columns", columns);
  impl->width = width;
  impl->height = height;
  return TrainingCacheWriter(std::move(impl));
}

bool TrainingCacheWriter::Append(const CachedPair& p) {
  Impl& m = *impl_;
  for (const cv::Mat* img : {&p.net_image0, &p.net_image1})
    if (img->type() != CV_8UC3 || img->cols != m.width || img->rows != m.height)
      throw std::invalid_argument("TrainingCacheWriter: images must be CV_8UC3 of the cache size");
  const size_t n = p.px.size();
  if (p.normalized.size() != n || p.inlier.size() != n || p.score.size() != n)
    throw std::invalid_argument("TrainingCacheWriter: match arrays differ in length");
  std::vector<uint8_t> both(2 * p.net_image0.total() * 3);
  for (int v = 0; v < 2; ++v) {
    const cv::Mat img = (v ? p.net_image1 : p.net_image0).clone();  // continuous
    std::copy(img.data, img.data + img.total() * 3, both.begin() + v * img.total() * 3);
  }
  const Datasets& d = m.ds;
  const int64_t offset = m.num_matches;
  const int32_t count = static_cast<int32_t>(n), status = p.status;
  const auto K0 = Intrinsics(p.camera0), K1 = Intrinsics(p.camera1);
  const auto K0n = Intrinsics(p.net_camera0), K1n = Intrinsics(p.net_camera1);
  const std::vector<double> cov = RowMajor(p.covariance_g), T = RowMajor(p.T_0to1);
  bool ok =
      h5::AppendRows(d.images.get(), both.data(), 1) &&
      h5::AppendRows(d.index.get(), &p.index, 1) && h5::AppendString(d.image0.get(), p.image0) &&
      h5::AppendString(d.image1.get(), p.image1) && h5::AppendRows(d.status.get(), &status, 1) &&
      h5::AppendRows(d.theta_g.get(), p.theta_g.data(), 1) &&
      h5::AppendRows(d.lambda_g.get(), p.lambda_g.data(), 1) &&
      h5::AppendRows(d.covariance_g.get(), cov.data(), 1) &&
      h5::AppendRows(d.theta_gt.get(), p.theta_gt.data(), 1) &&
      h5::AppendRows(d.T_0to1.get(), T.data(), 1) && h5::AppendRows(d.K0.get(), K0.data(), 1) &&
      h5::AppendRows(d.K1.get(), K1.data(), 1) && h5::AppendRows(d.K0_net.get(), K0n.data(), 1) &&
      h5::AppendRows(d.K1_net.get(), K1n.data(), 1) &&
      h5::AppendRows(d.match_offset.get(), &offset, 1) &&
      h5::AppendRows(d.match_count.get(), &count, 1) &&
      h5::AppendRows(d.report.get(), p.report.data(), 1);
  if (ok && n > 0)
    ok = h5::AppendRows(d.px.get(), p.px[0].data(), n) &&
         h5::AppendRows(d.normalized.get(), p.normalized[0].data(), n) &&
         h5::AppendRows(d.inlier.get(), p.inlier.data(), n) &&
         h5::AppendRows(d.score.get(), p.score.data(), n);
  m.num_matches += n;
  return ok;
}

void TrainingCacheWriter::Close() {
  if (!impl_) return;
  H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL);
  impl_.reset();
}

// ------------------------------------------------------------------------------------ reader

struct TrainingCacheReader::Impl {
  h5::Handle file;
  Datasets ds;
  int width = 0, height = 0;
  int64_t size = 0, num_matches = 0;
  std::string source, path;
};

TrainingCacheReader::TrainingCacheReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TrainingCacheReader::TrainingCacheReader(TrainingCacheReader&&) noexcept = default;
TrainingCacheReader& TrainingCacheReader::operator=(TrainingCacheReader&&) noexcept = default;
TrainingCacheReader::~TrainingCacheReader() = default;
int64_t TrainingCacheReader::size() const { return impl_->size; }
int TrainingCacheReader::width() const { return impl_->width; }
int TrainingCacheReader::height() const { return impl_->height; }
std::string TrainingCacheReader::source() const { return impl_->source; }

std::optional<TrainingCacheReader> TrainingCacheReader::Open(const std::string& path,
                                                             std::string* error) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->file = h5::OpenFile(path, false);
  if (!impl->file.valid()) {
    *error = path + ": not a readable HDF5 file (missing, truncated or damaged)";
    return std::nullopt;
  }
  const hid_t f = impl->file.get();
  const auto format = h5::ReadStringAttribute(f, "format");
  const auto version = h5::ReadIntAttribute(f, "version");
  const auto width = h5::ReadIntAttribute(f, "width"), height = h5::ReadIntAttribute(f, "height");
  if (!format || *format != kFormat) {
    *error = path + ": not a uafusion training cache (no format attribute)";
    return std::nullopt;
  }
  if (!version || version->size() != 1 || (*version)[0] != kTrainingCacheVersion) {
    *error = path + ": training cache version " +
             (version && !version->empty() ? std::to_string((*version)[0]) : "?") +
             ", this build reads version " + std::to_string(kTrainingCacheVersion) +
             "; run uafusion prepare again";
    return std::nullopt;
  }
  if (!width || !height || width->size() != 1 || height->size() != 1) {
    *error = path + ": training cache without width/height";
    return std::nullopt;
  }
  impl->width = static_cast<int>((*width)[0]);
  impl->height = static_cast<int>((*height)[0]);
  impl->source = h5::ReadStringAttribute(f, "source").value_or("");
  impl->ds = OpenAll(f);
  if (!impl->ds.AllValid()) {
    *error = path + ": training cache is missing datasets (damaged or written by an older build)";
    return std::nullopt;
  }
  impl->size = static_cast<int64_t>(h5::NumRows(impl->ds.index.get()));
  impl->num_matches = static_cast<int64_t>(h5::NumRows(impl->ds.px.get()));
  const Datasets& d = impl->ds;
  for (const h5::Handle* h : {&d.images, &d.status, &d.theta_g, &d.lambda_g, &d.report,
                              &d.match_offset, &d.match_count, &d.image0, &d.T_0to1})
    if (static_cast<int64_t>(h5::NumRows(h->get())) != impl->size) {
      *error = path + ": training cache datasets differ in length (an interrupted write?)";
      return std::nullopt;
    }
  const std::vector<hsize_t> img_shape = h5::RowShape(d.images.get());
  if (img_shape != std::vector<hsize_t>{2, hsize_t(impl->height), hsize_t(impl->width), 3}) {
    *error = path + ": images dataset does not match width/height";
    return std::nullopt;
  }
  return TrainingCacheReader(std::move(impl));
}

std::vector<int64_t> TrainingCacheReader::Indices() const {
  std::vector<int64_t> out(impl_->size);
  if (!out.empty()) h5::ReadRows(impl_->ds.index.get(), 0, out.size(), out.data());
  return out;
}

std::optional<CachedPair> TrainingCacheReader::Read(int64_t row, std::string* error) const {
  const Impl& m = *impl_;
  if (row < 0 || row >= m.size)
    throw std::out_of_range("TrainingCacheReader::Read: row out of range");
  const Datasets& d = m.ds;
  CachedPair p;
  std::vector<uint8_t> both(2ull * m.width * m.height * 3);
  double cov[25], T[16], K0[4], K1[4], K0n[4], K1n[4];
  int64_t offset = 0;
  int32_t count = 0, status = 0;
  const hsize_t r = row;
  bool ok = h5::ReadRows(d.images.get(), r, 1, both.data()) &&
            h5::ReadRows(d.index.get(), r, 1, &p.index) &&
            h5::ReadRows(d.status.get(), r, 1, &status) &&
            h5::ReadRows(d.theta_g.get(), r, 1, p.theta_g.data()) &&
            h5::ReadRows(d.lambda_g.get(), r, 1, p.lambda_g.data()) &&
            h5::ReadRows(d.covariance_g.get(), r, 1, cov) &&
            h5::ReadRows(d.theta_gt.get(), r, 1, p.theta_gt.data()) &&
            h5::ReadRows(d.T_0to1.get(), r, 1, T) && h5::ReadRows(d.K0.get(), r, 1, K0) &&
            h5::ReadRows(d.K1.get(), r, 1, K1) && h5::ReadRows(d.K0_net.get(), r, 1, K0n) &&
            h5::ReadRows(d.K1_net.get(), r, 1, K1n) &&
            h5::ReadRows(d.match_offset.get(), r, 1, &offset) &&
            h5::ReadRows(d.match_count.get(), r, 1, &count) &&
            h5::ReadRows(d.report.get(), r, 1, p.report.data());
  const auto name0 = ok ? h5::ReadString(d.image0.get(), r) : std::nullopt;
  const auto name1 = ok ? h5::ReadString(d.image1.get(), r) : std::nullopt;
  if (!ok || !name0 || !name1 || offset < 0 || count < 0 || offset + count > m.num_matches) {
    *error = m.path + ": pair row " + std::to_string(row) + " cannot be read (damaged file)";
    return std::nullopt;
  }
  p.image0 = *name0;
  p.image1 = *name1;
  p.status = status;
  const size_t plane = static_cast<size_t>(m.width) * m.height * 3;
  p.net_image0 = cv::Mat(m.height, m.width, CV_8UC3, both.data()).clone();
  p.net_image1 = cv::Mat(m.height, m.width, CV_8UC3, both.data() + plane).clone();
  for (int i = 0; i < 25; ++i) p.covariance_g(i / 5, i % 5) = cov[i];
  for (int i = 0; i < 16; ++i) p.T_0to1(i / 4, i % 4) = T[i];
  p.camera0 = CameraFrom(K0);
  p.camera1 = CameraFrom(K1);
  p.net_camera0 = CameraFrom(K0n);
  p.net_camera1 = CameraFrom(K1n);
  p.px.resize(count);
  p.normalized.resize(count);
  p.inlier.resize(count);
  p.score.resize(count);
  if (count > 0 && !(h5::ReadRows(d.px.get(), offset, count, p.px[0].data()) &&
                     h5::ReadRows(d.normalized.get(), offset, count, p.normalized[0].data()) &&
                     h5::ReadRows(d.inlier.get(), offset, count, p.inlier.data()) &&
                     h5::ReadRows(d.score.get(), offset, count, p.score.data()))) {
    *error = m.path + ": matches of pair row " + std::to_string(row) + " cannot be read";
    return std::nullopt;
  }
  return p;
}

// ------------------------------------------------------------------------------------- merge

std::optional<int64_t> MergeTrainingCaches(const std::vector<std::string>& inputs,
                                           const std::string& output, int deflate,
                                           std::string* error) {
  // First the indices of every input, with only one file open at a time (there may be tens of
  // thousands of parts, each with HDF5's chunk caches), then the pairs in index order.
  std::vector<std::tuple<int64_t, size_t, int64_t>> order;  // (pair index, input, row)
  int width = 0, height = 0;
  std::string source;
  for (size_t k = 0; k < inputs.size(); ++k) {
    auto r = TrainingCacheReader::Open(inputs[k], error);
    if (!r) return std::nullopt;
    if (k == 0) {
      width = r->width(), height = r->height(), source = r->source();
    } else if (r->width() != width || r->height() != height) {
      *error = inputs[k] + ": image size " + std::to_string(r->width()) + "x" +
               std::to_string(r->height()) + " differs from " + inputs[0] + "'s";
      return std::nullopt;
    }
    const std::vector<int64_t> idx = r->Indices();
    for (size_t row = 0; row < idx.size(); ++row)
      order.emplace_back(idx[row], k, static_cast<int64_t>(row));
  }
  if (inputs.empty()) {
    *error = "merge: no input caches";
    return std::nullopt;
  }
  std::sort(order.begin(), order.end());
  for (size_t i = 1; i < order.size(); ++i)
    if (std::get<0>(order[i]) == std::get<0>(order[i - 1])) {
      *error = "merge: pair " + std::to_string(std::get<0>(order[i])) + " is in both " +
               inputs[std::get<1>(order[i - 1])] + " and " + inputs[std::get<1>(order[i])] +
               " (overlapping shards?)";
      return std::nullopt;
    }
  auto writer = TrainingCacheWriter::Create(output, width, height, source, deflate, error);
  if (!writer) return std::nullopt;
  std::optional<TrainingCacheReader> open;
  size_t open_input = inputs.size();
  for (const auto& [index, input, row] : order) {
    if (input != open_input) {
      open.reset();
      open = TrainingCacheReader::Open(inputs[input], error);
      if (!open) return std::nullopt;
      open_input = input;
    }
    const auto pair = open->Read(row, error);
    if (!pair) return std::nullopt;
    if (!writer->Append(*pair)) {
      *error = output + ": write failed (disk full?)";
      return std::nullopt;
    }
  }
  writer->Close();
  return static_cast<int64_t>(order.size());
}

}  // namespace uafusion
