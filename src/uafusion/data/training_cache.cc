#include "uafusion/data/training_cache.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <tuple>

#include "uafusion/io/hdf5_file.h"
#include "uafusion/util/atomic_file.h"
#include "uafusion/util/sha256.h"

namespace uafusion {

// ------------------------------------------------------------------------------------ schema

namespace {

// The datasets by their position in TrainingCacheSchema.
enum Dataset : size_t {
  kImages,
  kIndex,
  kImage0,
  kImage1,
  kStatus,
  kThetaG,
  kLambdaG,
  kCovarianceG,
  kThetaGt,
  kCam1FromCam0,
  kK0,
  kK1,
  kK0Net,
  kK1Net,
  kMatchOffset,
  kMatchCount,
  kReport,
  kPx,
  kNormalized,
  kInlier,
  kScore,
  kNumDatasets
};

constexpr bool kDeflated = true, kPlain = false;
constexpr bool kPerMatch = true, kPerPair = false;

}  // namespace

std::vector<CacheDataset> TrainingCacheSchema(int width, int height) {
  using E = CacheElement;
  const uint64_t H = height, W = width, R = kNumReportColumns;
  std::vector<CacheDataset> s(kNumDatasets);
  s[kImages] = {"images", E::kUint8, {2, H, W, 3}, 1, kDeflated, kPerPair};
  s[kIndex] = {"pairs/index", E::kInt64, {}, 1024, kPlain, kPerPair};
  const uint64_t L = kMaxCachedNameBytes;
  s[kImage0] = {"pairs/image0", E::kUint8, {L}, 256, kDeflated, kPerPair};
  s[kImage1] = {"pairs/image1", E::kUint8, {L}, 256, kDeflated, kPerPair};
  s[kStatus] = {"pairs/status", E::kInt32, {}, 1024, kPlain, kPerPair};
  s[kThetaG] = {"pairs/theta_g", E::kFloat64, {5}, 256, kPlain, kPerPair};
  s[kLambdaG] = {"pairs/lambda_g", E::kFloat64, {5}, 256, kPlain, kPerPair};
  s[kCovarianceG] = {"pairs/covariance_g", E::kFloat64, {5, 5}, 256, kPlain, kPerPair};
  s[kThetaGt] = {"pairs/theta_gt", E::kFloat64, {5}, 256, kPlain, kPerPair};
  s[kCam1FromCam0] = {"pairs/T_0to1", E::kFloat64, {4, 4}, 256, kPlain, kPerPair};
  s[kK0] = {"pairs/K0", E::kFloat64, {4}, 256, kPlain, kPerPair};
  s[kK1] = {"pairs/K1", E::kFloat64, {4}, 256, kPlain, kPerPair};
  s[kK0Net] = {"pairs/K0_net", E::kFloat64, {4}, 256, kPlain, kPerPair};
  s[kK1Net] = {"pairs/K1_net", E::kFloat64, {4}, 256, kPlain, kPerPair};
  s[kMatchOffset] = {"pairs/match_offset", E::kInt64, {}, 1024, kPlain, kPerPair};
  s[kMatchCount] = {"pairs/match_count", E::kInt32, {}, 1024, kPlain, kPerPair};
  s[kReport] = {"pairs/report", E::kFloat64, {R}, 256, kPlain, kPerPair};
  s[kPx] = {"matches/px", E::kFloat32, {4}, 4096, kDeflated, kPerMatch};
  s[kNormalized] = {"matches/normalized", E::kFloat32, {4}, 4096, kDeflated, kPerMatch};
  s[kInlier] = {"matches/inlier", E::kUint8, {}, 4096, kDeflated, kPerMatch};
  s[kScore] = {"matches/score", E::kFloat32, {}, 4096, kDeflated, kPerMatch};
  return s;
}

const std::array<ReportColumn, kNumReportColumns> kReportColumns = {{
    {"num_matches", [](const GeometricPoseResult& g) { return double(g.num_matches); }},
    {"num_ransac_inliers",
     [](const GeometricPoseResult& g) { return double(g.num_ransac_inliers); }},
    {"num_inliers", [](const GeometricPoseResult& g) { return double(g.num_inliers); }},
    {"reselect_rounds", [](const GeometricPoseResult& g) { return double(g.reselect_rounds); }},
    {"ba_iterations", [](const GeometricPoseResult& g) { return double(g.ba_report.iterations); }},
    {"ba_converged", [](const GeometricPoseResult& g) { return double(g.ba_report.converged); }},
    {"ba_final_cost", [](const GeometricPoseResult& g) { return g.ba_report.final_cost; }},
    {"ba_final_rms_px", [](const GeometricPoseResult& g) { return g.ba_report.final_rms_px; }},
    {"inlier_sigma_px", [](const GeometricPoseResult& g) { return g.inlier_sigma_px; }},
    {"h_ratio", [](const GeometricPoseResult& g) { return g.h_ratio; }},
    {"median_parallax", [](const GeometricPoseResult& g) { return g.median_parallax_deg; }},
    {"configuration",
     [](const GeometricPoseResult& g) { return double(static_cast<int>(g.configuration)); }},
    {"condition_number",
     [](const GeometricPoseResult& g) { return g.uncertainty.condition_number; }},
    {"flags",  // 1 ill_conditioned, 2 points_ill, 4 rank_deficient
     [](const GeometricPoseResult& g) {
       const PoseUncertainty& u = g.uncertainty;
       return double(u.ill_conditioned * 1 + u.points_ill_conditioned * 2 + u.rank_deficient * 4);
     }},
}};

ReportRow MakeReportRow(const GeometricPoseResult& solved) {
  ReportRow row;
  for (int i = 0; i < kNumReportColumns; ++i) row[i] = kReportColumns[i].value(solved);
  return row;
}

void SetCachedSolution(const GeometricPoseResult& g, const Correspondences& matches,
                       const Camera& camera0, const Camera& camera1, CachedPair* p) {
  SetNetworkGeometry(g, matches, camera0, camera1, p);
  p->camera0 = camera0;
  p->camera1 = camera1;
  p->covariance_g = g.ok() ? g.uncertainty.covariance : PoseMatrix::Zero();
  p->px.clear();
  p->score.clear();
  for (size_t i = 0; i < matches.size(); ++i) {
    const Eigen::Vector2d a = matches.x0[i], b = matches.x1[i];
    p->px.emplace_back(a.x(), a.y(), b.x(), b.y());
    p->score.push_back(i < matches.score.size() ? static_cast<float>(matches.score[i]) : 1.0f);
  }
  p->report = MakeReportRow(g);
}

void SetCachedGroundTruth(const RelativePose& unit, const Eigen::Vector3d& t_metric,
                          CachedPair* p) {
  p->theta_gt = ThetaFromPose(unit);
  p->cam1_from_cam0 = Eigen::Matrix4d::Identity();
  p->cam1_from_cam0.topLeftCorner<3, 3>() = unit.R;
  p->cam1_from_cam0.topRightCorner<3, 1>() = t_metric;
}

namespace {

constexpr const char* kFormat = "uafusion-training-cache";

// ------------------------------------------------------------------- datasets as typed bytes

size_t ElementSize(CacheElement e) {
  switch (e) {
    case CacheElement::kUint8:
      return 1;
    case CacheElement::kInt32:
    case CacheElement::kFloat32:
      return 4;
    case CacheElement::kInt64:
    case CacheElement::kFloat64:
      return 8;
  }
  throw std::logic_error("ElementSize: not a CacheElement");
}

size_t RowBytes(const CacheDataset& d) {
  size_t n = ElementSize(d.element);
  for (uint64_t s : d.row_shape) n *= s;
  return n;
}

// f(T{}), T the C++ type of the numeric element e; returns f's bool.
template <typename F>
bool WithElementType(CacheElement e, F&& f) {
  switch (e) {
    case CacheElement::kUint8:
      return f(uint8_t{});
    case CacheElement::kInt32:
      return f(int32_t{});
    case CacheElement::kInt64:
      return f(int64_t{});
    case CacheElement::kFloat32:
      return f(float{});
    case CacheElement::kFloat64:
      return f(double{});
  }
  throw std::logic_error("WithElementType: not a CacheElement");
}

h5::Handle CreateDataset(hid_t file, const CacheDataset& d, int deflate) {
  const std::vector<hsize_t> shape(d.row_shape.begin(), d.row_shape.end());
  h5::Handle h;
  WithElementType(d.element, [&](auto type) {
    h = h5::CreateRows<decltype(type)>(file, d.name, shape, d.chunk_rows, d.deflated ? deflate : 0);
    return h.valid();
  });
  return h;
}

// Appends whole rows.
bool AppendBytes(hid_t dataset, const CacheDataset& d, const std::vector<unsigned char>& bytes) {
  const hsize_t rows = bytes.size() / RowBytes(d);
  return WithElementType(d.element, [&](auto type) {
    return h5::AppendRows(dataset, reinterpret_cast<const decltype(type)*>(bytes.data()), rows);
  });
}

// Reads rows [begin, begin + count).
bool ReadBytes(hid_t dataset, const CacheDataset& d, hsize_t begin, hsize_t count,
               std::vector<unsigned char>* bytes) {
  bytes->resize(count * RowBytes(d));
  return WithElementType(d.element, [&](auto type) {
    return h5::ReadRows(dataset, begin, count, reinterpret_cast<decltype(type)*>(bytes->data()));
  });
}

// ----------------------------------------------------------------------- a pair as raw rows

// One pair's part of every dataset, as the bytes HDF5 writes and reads: its row of each per-pair
// dataset (the text of a string one), its rows of each per-match one.
using RawPair = std::array<std::vector<unsigned char>, kNumDatasets>;

template <typename T>
void Put(RawPair* raw, Dataset d, const T* data, size_t count) {
  std::vector<unsigned char>& bytes = (*raw)[d];
  bytes.resize(count * sizeof(T));
  if (count > 0) std::memcpy(bytes.data(), data, bytes.size());
}

// A name as its fixed-length row, NUL-padded (callers check IsCacheableName first).
void PutName(RawPair* raw, Dataset d, const std::string& name) {
  if (!IsCacheableName(name))
    throw std::invalid_argument("training cache: an image name longer than " +
                                std::to_string(kMaxCachedNameBytes) + " bytes or with a NUL");
  std::vector<unsigned char>& bytes = (*raw)[d];
  bytes.assign(kMaxCachedNameBytes, 0);
  std::copy(name.begin(), name.end(), bytes.begin());
}

std::string GetName(const RawPair& raw, Dataset d) {
  const std::vector<unsigned char>& bytes = raw[d];
  const auto end = std::find(bytes.begin(), bytes.end(), 0);
  return std::string(bytes.begin(), end);
}

template <typename T>
void Get(const RawPair& raw, Dataset d, T* out, size_t count) {
  if (raw[d].size() != count * sizeof(T)) throw std::logic_error("Get: size differs from schema");
  if (count > 0) std::memcpy(out, raw[d].data(), raw[d].size());
}

std::array<double, 4> Intrinsics(const Camera& c) { return {c.fx, c.fy, c.cx, c.cy}; }

Camera CameraFrom(const RawPair& raw, Dataset d) {
  double v[4];
  Get(raw, d, v, 4);
  return Camera{v[0], v[1], v[2], v[3]};
}

// Row-major copies, so that h5py sees [.., 5, 5] and [.., 4, 4] as written.
std::vector<double> RowMajor(const Eigen::MatrixXd& M) {
  std::vector<double> out;
  for (int r = 0; r < M.rows(); ++r)
    for (int c = 0; c < M.cols(); ++c) out.push_back(M(r, c));
  return out;
}

template <typename Matrix>
void FromRowMajor(const RawPair& raw, Dataset d, Matrix* M) {
  std::vector<double> v(M->size());
  Get(raw, d, v.data(), v.size());
  for (size_t i = 0; i < v.size(); ++i) (*M)(i / M->cols(), i % M->cols()) = v[i];
}

void PutImages(RawPair* raw, const cv::Mat& image0, const cv::Mat& image1) {
  std::vector<unsigned char>& bytes = (*raw)[kImages];
  bytes.clear();
  for (const cv::Mat* image : {&image0, &image1}) {
    const cv::Mat img = image->clone();  // continuous
    bytes.insert(bytes.end(), img.data, img.data + img.total() * 3);
  }
}

RawPair Encode(const CachedPair& p, int64_t match_offset) {
  RawPair raw;
  PutImages(&raw, p.net_image0, p.net_image1);
  Put(&raw, kIndex, &p.index, 1);
  PutName(&raw, kImage0, p.image0);
  PutName(&raw, kImage1, p.image1);
  const int32_t status = static_cast<int32_t>(p.status), count = static_cast<int32_t>(p.px.size());
  Put(&raw, kStatus, &status, 1);
  Put(&raw, kThetaG, p.theta_g.data(), kNumPoseParams);
  Put(&raw, kLambdaG, p.lambda_g.data(), kNumPoseParams);
  Put(&raw, kCovarianceG, RowMajor(p.covariance_g).data(), p.covariance_g.size());
  Put(&raw, kThetaGt, p.theta_gt.data(), kNumPoseParams);
  Put(&raw, kCam1FromCam0, RowMajor(p.cam1_from_cam0).data(), p.cam1_from_cam0.size());
  Put(&raw, kK0, Intrinsics(p.camera0).data(), 4);
  Put(&raw, kK1, Intrinsics(p.camera1).data(), 4);
  Put(&raw, kK0Net, Intrinsics(p.net_camera0).data(), 4);
  Put(&raw, kK1Net, Intrinsics(p.net_camera1).data(), 4);
  Put(&raw, kMatchOffset, &match_offset, 1);
  Put(&raw, kMatchCount, &count, 1);
  Put(&raw, kReport, p.report.data(), p.report.size());
  Put(&raw, kPx, reinterpret_cast<const float*>(p.px.data()), 4 * p.px.size());
  Put(&raw, kNormalized, reinterpret_cast<const float*>(p.normalized.data()),
      4 * p.normalized.size());
  Put(&raw, kInlier, p.inlier.data(), p.inlier.size());
  Put(&raw, kScore, p.score.data(), p.score.size());
  return raw;
}

CachedPair Decode(const RawPair& raw, int width, int height) {
  CachedPair p;
  const size_t plane = static_cast<size_t>(width) * height * 3;
  const unsigned char* images = raw[kImages].data();
  p.net_image0 = cv::Mat(height, width, CV_8UC3, const_cast<unsigned char*>(images)).clone();
  p.net_image1 =
      cv::Mat(height, width, CV_8UC3, const_cast<unsigned char*>(images + plane)).clone();
  Get(raw, kIndex, &p.index, 1);
  p.image0 = GetName(raw, kImage0);
  p.image1 = GetName(raw, kImage1);
  int32_t status = 0, count = 0;
  Get(raw, kStatus, &status, 1);
  p.status = static_cast<GeometricStatus>(status);
  Get(raw, kThetaG, p.theta_g.data(), kNumPoseParams);
  Get(raw, kLambdaG, p.lambda_g.data(), kNumPoseParams);
  FromRowMajor(raw, kCovarianceG, &p.covariance_g);
  Get(raw, kThetaGt, p.theta_gt.data(), kNumPoseParams);
  FromRowMajor(raw, kCam1FromCam0, &p.cam1_from_cam0);
  p.camera0 = CameraFrom(raw, kK0);
  p.camera1 = CameraFrom(raw, kK1);
  p.net_camera0 = CameraFrom(raw, kK0Net);
  p.net_camera1 = CameraFrom(raw, kK1Net);
  Get(raw, kMatchCount, &count, 1);
  Get(raw, kReport, p.report.data(), p.report.size());
  p.px.resize(count);
  p.normalized.resize(count);
  p.inlier.resize(count);
  p.score.resize(count);
  Get(raw, kPx, reinterpret_cast<float*>(p.px.data()), 4 * p.px.size());
  Get(raw, kNormalized, reinterpret_cast<float*>(p.normalized.data()), 4 * p.normalized.size());
  Get(raw, kInlier, p.inlier.data(), p.inlier.size());
  Get(raw, kScore, p.score.data(), p.score.size());
  return p;
}

// The metadata's checksum, stored as the file attribute metadata_sha256: the format, version,
// image size and source, and the schema's dataset names and row shapes (so a cache whose
// attributes were damaged or edited is refused; the rows themselves are HDF5's to check).
std::string MetadataDigest(int width, int height, const std::string& source) {
  Sha256 sha;
  sha.Update(std::string(kFormat) + "\n" + std::to_string(kTrainingCacheVersion) + "\n" +
             std::to_string(width) + "x" + std::to_string(height) + "\n" + source + "\n");
  for (const CacheDataset& d : TrainingCacheSchema(width, height)) {
    std::string shape;
    for (auto n : d.row_shape) shape += " " + std::to_string(n);
    sha.Update(d.name + shape + "\n");
  }
  return sha.HexDigest();
}

}  // namespace

// ------------------------------------------------------------------------------------ writer

struct TrainingCacheWriter::Impl {
  h5::Handle file;
  std::vector<CacheDataset> schema;
  std::vector<h5::Handle> datasets;  // one a schema entry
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
  impl->file = h5::CreateFile(path, /*checksummed=*/true);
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
  h5::WriteStringAttribute(f, "metadata_sha256", MetadataDigest(width, height, source));
  impl->schema = TrainingCacheSchema(width, height);
  for (const CacheDataset& d : impl->schema) {
    impl->datasets.push_back(CreateDataset(f, d, deflate));
    if (!impl->datasets.back().valid()) {
      *error = path + ": cannot create the cache's datasets";
      return std::nullopt;
    }
  }
  std::string columns;
  for (const ReportColumn& c : kReportColumns)
    columns += (columns.empty() ? "" : ",") + std::string(c.name);
  h5::WriteStringAttribute(impl->datasets[kReport].get(), "columns", columns);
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
  const RawPair raw = Encode(p, m.num_matches);
  m.num_matches += n;
  for (size_t d = 0; d < kNumDatasets; ++d)
    if (!AppendBytes(m.datasets[d].get(), m.schema[d], raw[d])) return false;
  return true;
}

bool TrainingCacheWriter::Close() {
  if (!impl_) return true;
  bool ok = H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL) >= 0;
  for (h5::Handle& d : impl_->datasets) ok = d.Close() && ok;
  ok = impl_->file.Close() && ok;
  impl_.reset();
  return ok;
}

// ------------------------------------------------------------------------------------ reader

struct TrainingCacheReader::Impl {
  h5::Handle file;
  std::vector<CacheDataset> schema;
  std::vector<h5::Handle> datasets;  // one a schema entry
  int width = 0, height = 0;
  int64_t size = 0, num_matches = 0;
  std::string source, path;

  bool OpenDatasets(std::string* error);
};

TrainingCacheReader::TrainingCacheReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TrainingCacheReader::TrainingCacheReader(TrainingCacheReader&&) noexcept = default;
TrainingCacheReader& TrainingCacheReader::operator=(TrainingCacheReader&&) noexcept = default;
TrainingCacheReader::~TrainingCacheReader() = default;
int64_t TrainingCacheReader::size() const { return impl_->size; }
int TrainingCacheReader::width() const { return impl_->width; }
int TrainingCacheReader::height() const { return impl_->height; }
std::string TrainingCacheReader::source() const { return impl_->source; }

namespace {

// The file attributes: a cache of this version, with its image size.
bool ReadAttributes(hid_t f, const std::string& path, int* width, int* height, std::string* source,
                    std::string* error) {
  // The version (an integer) first: a cache of another version is not read further, so its
  // strings are never read with this version's types.
  const auto version = h5::ReadIntAttribute(f, "version");
  const auto format = version ? h5::ReadStringAttribute(f, "format") : std::nullopt;
  const auto w = h5::ReadIntAttribute(f, "width"), h = h5::ReadIntAttribute(f, "height");
  if (!version) {
    *error = path + ": not a uafusion training cache (no version attribute)";
    return false;
  }
  if (version->size() != 1 || (*version)[0] != kTrainingCacheVersion) {
    *error = path + ": training cache version " +
             (version && !version->empty() ? std::to_string((*version)[0]) : "?") +
             ", this build reads version " + std::to_string(kTrainingCacheVersion) +
             "; remove it and run uafusion prepare again";
    return false;
  }
  if (!format || *format != kFormat) {
    *error = path + ": not a uafusion training cache (no format attribute)";
    return false;
  }
  if (!w || !h || w->size() != 1 || h->size() != 1) {
    *error = path + ": training cache without width/height";
    return false;
  }
  // The writer's own bounds below, the network's above: a larger claim is damage.
  if ((*w)[0] < 8 || (*h)[0] < 8 || (*w)[0] > 4096 || (*h)[0] > 4096) {
    *error = path + ": training cache width/height outside [8, 4096] (damaged)";
    return false;
  }
  *width = static_cast<int>((*w)[0]);
  *height = static_cast<int>((*h)[0]);
  *source = h5::ReadStringAttribute(f, "source").value_or("");
  const auto digest = h5::ReadStringAttribute(f, "metadata_sha256");
  if (!digest || *digest != MetadataDigest(*width, *height, *source)) {
    *error = path + ": checksum mismatch (metadata_sha256): the cache's metadata is damaged";
    return false;
  }
  return true;
}

// Whether the file is in the checksummed HDF5 format, from its first bytes, before libhdf5
// parses any of it: in the earliest format nothing is checksummed, and libhdf5 1.10 over-reads
// the heap on some damaged chunks of such a file (the fuzz target found one).
bool HasChecksummedFormat(const std::string& path, std::string* error) {
  const std::optional<int> superblock = h5::SuperblockVersion(path);
  if (!superblock) {
    *error = path + ": not a readable HDF5 file (missing, truncated or damaged)";
    return false;
  }
  if (*superblock < 2) {
    *error = path + ": not a uafusion training cache of version " +
             std::to_string(kTrainingCacheVersion) +
             " (its HDF5 format carries no checksums: an older cache, or another file); remove "
             "it and run uafusion prepare again";
    return false;
  }
  return true;
}

}  // namespace

// Every dataset of the schema, present, of one length per kind of row and of the schema's row
// shape (so that a row read fills its buffer exactly), with checksummed chunks.
bool TrainingCacheReader::Impl::OpenDatasets(std::string* error) {
  schema = TrainingCacheSchema(width, height);
  for (const CacheDataset& d : schema) datasets.push_back(h5::OpenDataset(file.get(), d.name));
  for (const h5::Handle& h : datasets)
    if (!h.valid()) {
      *error = path + ": training cache is missing datasets (damaged or written by an older build)";
      return false;
    }
  size = static_cast<int64_t>(h5::NumRows(datasets[kIndex].get()));
  num_matches = static_cast<int64_t>(h5::NumRows(datasets[kPx].get()));
  for (size_t i = 0; i < kNumDatasets; ++i) {
    const CacheDataset& d = schema[i];
    const hid_t h = datasets[i].get();
    if (static_cast<int64_t>(h5::NumRows(h)) != (d.per_match ? num_matches : size)) {
      *error = path + ": training cache datasets differ in length (an interrupted write?)";
      return false;
    }
    if (!h5::HasChunkChecksums(h)) {
      *error = path + ": " + d.name + " dataset has no chunk checksums (not written by uafusion)";
      return false;
    }
    if (h5::RowShape(h) != std::vector<hsize_t>(d.row_shape.begin(), d.row_shape.end())) {
      *error = path + ": " + d.name + " dataset does not match " +
               (i == kImages ? "width/height" : "the cache schema");
      return false;
    }
  }
  return true;
}

std::optional<TrainingCacheReader> TrainingCacheReader::Open(const std::string& path,
                                                             std::string* error) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  if (!HasChecksummedFormat(path, error)) return std::nullopt;
  impl->file = h5::OpenFile(path, false);
  if (!impl->file.valid()) {
    *error = path + ": not a readable HDF5 file (missing, truncated or damaged)";
    return std::nullopt;
  }
  if (!ReadAttributes(impl->file.get(), path, &impl->width, &impl->height, &impl->source, error))
    return std::nullopt;
  if (!impl->OpenDatasets(error)) return std::nullopt;
  return TrainingCacheReader(std::move(impl));
}

std::vector<int64_t> TrainingCacheReader::Indices() const {
  std::vector<int64_t> out(impl_->size);
  if (!out.empty()) h5::ReadRows(impl_->datasets[kIndex].get(), 0, out.size(), out.data());
  return out;
}

std::optional<CachedPair> TrainingCacheReader::Read(int64_t row, std::string* error) const {
  const Impl& m = *impl_;
  if (row < 0 || row >= m.size)
    throw std::out_of_range("TrainingCacheReader::Read: row out of range");
  RawPair raw;
  bool ok = true;
  for (size_t d = 0; ok && d < kNumDatasets; ++d)
    if (!m.schema[d].per_match) ok = ReadBytes(m.datasets[d].get(), m.schema[d], row, 1, &raw[d]);
  int64_t offset = -1;
  int32_t count = -1;
  if (ok) {
    Get(raw, kMatchOffset, &offset, 1);
    Get(raw, kMatchCount, &count, 1);
  }
  if (!ok || offset < 0 || count < 0 || offset + count > m.num_matches) {
    *error = m.path + ": pair row " + std::to_string(row) + " cannot be read (damaged file)";
    return std::nullopt;
  }
  for (size_t d = 0; ok && d < kNumDatasets; ++d)
    if (m.schema[d].per_match)
      ok = ReadBytes(m.datasets[d].get(), m.schema[d], offset, count, &raw[d]);
  if (!ok) {
    *error = m.path + ": matches of pair row " + std::to_string(row) + " cannot be read";
    return std::nullopt;
  }
  return Decode(raw, m.width, m.height);
}

// ------------------------------------------------------------------------------------- merge

namespace {

struct MergePlan {
  std::vector<std::tuple<int64_t, size_t, int64_t>> order;  // (pair index, input, row), sorted
  int width = 0, height = 0;                                // of every input
  std::string source;                                       // the first input's
};

// The rows of every input in pair-index order, with only one file open at a time (there may be
// tens of thousands of parts, each with HDF5's chunk caches).
std::optional<MergePlan> PlanMerge(const std::vector<std::string>& inputs, bool concatenate,
                                   std::string* error) {
  if (inputs.empty()) {
    *error = "merge: no input caches";
    return std::nullopt;
  }
  MergePlan plan;
  for (size_t k = 0; k < inputs.size(); ++k) {
    auto r = TrainingCacheReader::Open(inputs[k], error);
    if (!r) return std::nullopt;
    if (k == 0) {
      plan.width = r->width(), plan.height = r->height(), plan.source = r->source();
    } else if (r->width() != plan.width || r->height() != plan.height) {
      *error = inputs[k] + ": image size " + std::to_string(r->width()) + "x" +
               std::to_string(r->height()) + " differs from " + inputs[0] + "'s";
      return std::nullopt;
    }
    const std::vector<int64_t> idx = r->Indices();
    for (size_t row = 0; row < idx.size(); ++row)
      plan.order.emplace_back(concatenate ? static_cast<int64_t>(plan.order.size()) : idx[row], k,
                              static_cast<int64_t>(row));
  }
  std::sort(plan.order.begin(), plan.order.end());
  for (size_t i = 1; i < plan.order.size(); ++i)
    if (std::get<0>(plan.order[i]) == std::get<0>(plan.order[i - 1])) {
      *error = "merge: pair " + std::to_string(std::get<0>(plan.order[i])) + " is in both " +
               inputs[std::get<1>(plan.order[i - 1])] + " and " +
               inputs[std::get<1>(plan.order[i])] + " (overlapping shards?)";
      return std::nullopt;
    }
  return plan;
}

// The planned rows appended to writer, each input opened once as the order reaches it.
bool CopyRows(const MergePlan& plan, const std::vector<std::string>& inputs,
              TrainingCacheWriter* writer, std::string* error) {
  std::optional<TrainingCacheReader> open;
  size_t open_input = inputs.size();
  for (const auto& [index, input, row] : plan.order) {
    if (input != open_input) {
      open.reset();
      open = TrainingCacheReader::Open(inputs[input], error);
      if (!open) return false;
      open_input = input;
    }
    auto pair = open->Read(row, error);
    if (!pair) return false;
    pair->index = index;  // the same unless the merge concatenates
    if (!writer->Append(*pair)) {
      *error = "an HDF5 write failed (disk full?)";
      return false;
    }
  }
  return true;
}

}  // namespace

std::optional<int64_t> MergeTrainingCaches(const std::vector<std::string>& inputs,
                                           const std::string& output, int deflate,
                                           std::string* error, bool concatenate) {
  if (deflate < 0 || deflate > 9)  // a programmer error, thrown here and not reported as a write
    throw std::invalid_argument("TrainingCacheWriter: width/height >= 8 and deflate in [0, 9]");
  const std::optional<MergePlan> plan = PlanMerge(inputs, concatenate, error);
  if (!plan) return std::nullopt;
  auto write = [&](const std::string& tmp, std::string* why) {
    auto writer =
        TrainingCacheWriter::Create(tmp, plan->width, plan->height, plan->source, deflate, why);
    if (!writer || !CopyRows(*plan, inputs, &*writer, why)) return false;
    if (writer->Close()) return true;
    *why = "an HDF5 write failed at close (disk full?)";
    return false;
  };
  if (!WriteFileAtomically(output, "the merged training cache", write, error)) return std::nullopt;
  return static_cast<int64_t>(plan->order.size());
}

}  // namespace uafusion
