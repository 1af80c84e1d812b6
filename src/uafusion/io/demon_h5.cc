#include "uafusion/io/demon_h5.h"

#include <lz4.h>
#include <webp/decode.h>

#include <Eigen/LU>
#include <cmath>

#include "uafusion/io/hdf5_file.h"
#include "uafusion/util/child_process.h"

namespace uafusion {

namespace {

// A camera from the 17 doubles; the image size is only used to spot normalised intrinsics.
bool ParseCamera(const std::vector<double>& c, int width, int height, Camera* cam,
                 Eigen::Matrix3d* R, Eigen::Vector3d* t, std::string* why) {
  if (c.size() != 17) {
    *why = "camera has " + std::to_string(c.size()) + " values, not 17";
    return false;
  }
  for (double v : c)
    if (!std::isfinite(v)) {
      *why = "camera has a non-finite value";
      return false;
    }
  if (std::abs(c[2]) > 1e-9 * std::abs(c[0])) {
    *why = "camera has skew, which this reader does not model";
    return false;
  }
  *cam = Camera{c[0], c[1], c[3], c[4]};
  // Some conversions store intrinsics normalised by the image size; bring them to pixels.
  if (cam->fx < 4.0 && cam->cx < 2.0 && width > 0) {
    cam->fx *= width;
    cam->cx *= width;
    cam->fy *= height;
    cam->cy *= height;
  }
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) (*R)(row, col) = c[5 + 3 * col + row];
  *t = Eigen::Vector3d(c[14], c[15], c[16]);
  if (!((*R * R->transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-4) ||
      R->determinant() < 0) {
    *why = "camera rotation is not a rotation";
    return false;
  }
  if (!cam->IsValid()) {
    *why = "camera needs focal lengths in [0.001, 1e8] px and |cx|, |cy| <= 1e8";
    return false;
  }
  // As in the pairs file: beyond this the pose's composition and its error norms overflow.
  if (!(t->cwiseAbs().maxCoeff() <= 1e100)) {
    *why = "camera translation is out of range (|t_i| <= 1e100)";
    return false;
  }
  return true;
}

std::optional<std::vector<uint8_t>> ReadBlob(hid_t file, const std::string& path) {
  auto bytes = h5::ReadAll<int8_t>(file, path);
  if (!bytes) return std::nullopt;
  return std::vector<uint8_t>(bytes->begin(), bytes->end());
}

}  // namespace

std::optional<std::vector<PairRecord>> ReadDemonH5(const std::string& path, std::string* error) {
  const h5::Handle file = h5::OpenFile(path, false);
  if (!file.valid()) {
    *error = path + ": not a readable HDF5 file";
    return std::nullopt;
  }
  std::vector<PairRecord> out;
  int index = 0;
  for (const std::string& g : h5::ChildNames(file.get())) {
    if (!g.empty() && g[0] == '.') continue;
    ++index;
    PairRecord rec;
    rec.line = index;
    rec.container = path;
    Camera cams[2];
    Eigen::Matrix3d R[2];
    Eigen::Vector3d t[2];
    for (int v = 0; v < 2; ++v) {
      const std::string view = g + "/frames/t0/v" + std::to_string(v);
      (v ? rec.image1 : rec.image0) = view;
      const auto fail = [&](const std::string& why) {
        *error = path + ": sample '" + g + "' view " + std::to_string(v) + ": " + why;
        return std::nullopt;
      };
      const auto camera = h5::ReadAll<double>(file.get(), view + "/camera");
      if (!camera) return fail("no readable camera dataset");
      const auto image = ReadBlob(file.get(), view + "/image");
      if (!image) return fail("no readable image dataset");
      int w = 0, h = 0;
      if (!WebPGetInfo(image->data(), image->size(), &w, &h)) return fail("image is not WebP");
      std::string why;
      if (!ParseCamera(*camera, w, h, &cams[v], &R[v], &t[v], &why)) return fail(why);
    }
    rec.has_intrinsics = true;
    rec.camera0 = cams[0];
    rec.camera1 = cams[1];
    rec.has_ground_truth = true;
    const Eigen::Matrix3d R01 = R[1] * R[0].transpose();
    rec.cam1_from_cam0.topLeftCorner<3, 3>() = R01;
    rec.cam1_from_cam0.topRightCorner<3, 1>() = t[1] - R01 * t[0];
    out.push_back(rec);
  }
  return out;
}

std::string DemonH5CrashProblem(const std::string& path) {
  constexpr int kTimeoutSeconds = 600;  // reading DeMoN's largest test file takes seconds
  const auto crash = CrashInChildProcess(
      [&] {
        std::string error;
        const auto pairs = ReadDemonH5(path, &error);
        if (!pairs) return;
        for (const PairRecord& r : *pairs)
          for (const std::string& view : {r.image0, r.image1})
            if (ReadDemonImage(path, view, &error)) ReadDemonDepth(path, view, &error);
      },
      kTimeoutSeconds);
  return crash ? path + ": damaged HDF5 file (libhdf5 ended reading it: " + *crash + ")" : "";
}

std::optional<cv::Mat> ReadDemonImage(const std::string& path, const std::string& view,
                                      std::string* error) {
  const h5::Handle file = h5::OpenFile(path, false);
  if (!file.valid()) {
    *error = path + ": not a readable HDF5 file";
    return std::nullopt;
  }
  const auto bytes = ReadBlob(file.get(), view + "/image");
  int w = 0, h = 0;
  if (!bytes || !WebPGetInfo(bytes->data(), bytes->size(), &w, &h)) {
    *error = path + ": " + view + "/image is missing or not WebP";
    return std::nullopt;
  }
  cv::Mat bgr(h, w, CV_8UC3);
  if (!WebPDecodeBGRInto(bytes->data(), bytes->size(), bgr.data, bgr.total() * 3,
                         static_cast<int>(bgr.step))) {
    *error = path + ": " + view + "/image: WebP decoding failed";
    return std::nullopt;
  }
  return bgr;
}

std::optional<cv::Mat> ReadDemonDepth(const std::string& path, const std::string& view,
                                      std::string* error) {
  const h5::Handle file = h5::OpenFile(path, false);
  const h5::Handle ds = file.valid() ? h5::OpenDataset(file.get(), view + "/depth") : h5::Handle();
  const auto extents = ds.valid() ? h5::ReadIntAttribute(ds.get(), "extents") : std::nullopt;
  // WebP's own limit on a side, so that h * w and its float16 bytes stay in an int.
  constexpr int64_t kMaxSide = 16383;
  if (!extents || extents->size() != 2 || (*extents)[0] <= 0 || (*extents)[1] <= 0 ||
      (*extents)[0] > kMaxSide || (*extents)[1] > kMaxSide) {
    *error = path + ": " + view + "/depth is missing or has no [h, w] extents (at most 16383)";
    return std::nullopt;
  }
  const int h = static_cast<int>((*extents)[0]), w = static_cast<int>((*extents)[1]);
  const auto bytes = ReadBlob(file.get(), view + "/depth");
  std::vector<Eigen::half> half(static_cast<size_t>(h) * w);
  const int want = static_cast<int>(half.size() * sizeof(Eigen::half));
  if (!bytes || LZ4_decompress_safe(reinterpret_cast<const char*>(bytes->data()),
                                    reinterpret_cast<char*>(half.data()),
                                    static_cast<int>(bytes->size()), want) != want) {
    *error = path + ": " + view + "/depth is not an LZ4 block of " + std::to_string(h) + "x" +
             std::to_string(w) + " float16";
    return std::nullopt;
  }
  cv::Mat depth(h, w, CV_32F);
  for (int i = 0; i < h * w; ++i) depth.at<float>(i) = static_cast<float>(half[i]);
  return depth;
}

}  // namespace uafusion
