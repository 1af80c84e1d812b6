#include "uafusion/io/dataset_readers.h"

#include "uafusion/io/demon_h5.h"
#include "uafusion/io/scannet_banet.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace uafusion {

namespace fs = std::filesystem;

namespace {

struct Line {
  int number = 0;
  std::vector<std::string> tokens;
};

// Non-empty, non-comment lines split on whitespace; nullopt if the file cannot be opened.
std::optional<std::vector<Line>> ReadLines(const fs::path& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = "cannot open " + path.string();
    return std::nullopt;
  }
  std::vector<Line> out;
  std::string s;
  for (int n = 1; std::getline(in, s); ++n) {
    const size_t first = s.find_first_not_of(" \t\r");
    if (first == std::string::npos || s[first] == '#') continue;
    Line l;
    l.number = n;
    std::istringstream ss(s);
    for (std::string t; ss >> t;) l.tokens.push_back(t);
    out.push_back(std::move(l));
  }
  return out;
}

bool ToDouble(const std::string& s, double* v) {
  try {
    size_t used = 0;
    *v = std::stod(s, &used);
    return used == s.size() && std::isfinite(*v);
  } catch (const std::exception&) {
    return false;
  }
}

// Numbers from tokens[first, first + count); false on a non-number.
bool Numbers(const Line& l, size_t first, size_t count, std::vector<double>* v) {
  if (l.tokens.size() < first + count) return false;
  v->resize(count);
  for (size_t i = 0; i < count; ++i)
    if (!ToDouble(l.tokens[first + i], &(*v)[i])) return false;
  return true;
}

std::string Where(const fs::path& p, const Line& l) {
  return p.string() + ":" + std::to_string(l.number) + ": ";
}

bool IsRotation(const Eigen::Matrix3d& R) {
  return (R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-3 && R.determinant() > 0.0;
}

// T_0to1 from two camera-to-world poses.
Eigen::Matrix4d RelativeFromWorldPoses(const Eigen::Matrix4d& world_from_cam0,
                                       const Eigen::Matrix4d& world_from_cam1) {
  return world_from_cam1.inverse() * world_from_cam0;
}

PairRecord MakePair(int line, const fs::path& img0, const fs::path& img1, const Camera& c0,
                    const Camera& c1, const Eigen::Matrix4d& T_0to1) {
  PairRecord r;
  r.line = line;
  r.image0 = img0.string();
  r.image1 = img1.string();
  r.has_intrinsics = true;
  r.camera0 = c0;
  r.camera1 = c1;
  r.has_ground_truth = true;
  r.T_0to1 = T_0to1;
  return r;
}

}  // namespace

// ---------------------------------------------------------------------------------------- TUM

std::optional<std::vector<PairRecord>> ReadTum(const std::string& dir, const TumOptions& o,
                                               std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<std::vector<PairRecord>> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (o.gap < 1 || o.stride < 1 || !(o.max_dt > 0))
    return fail("tum: gap, stride and max_dt must be positive");
  Camera cam;
  if (o.camera) {
    cam = *o.camera;
  } else {
    // The TUM RGB-D benchmark's published colour intrinsics (its images are not undistorted).
    const std::string name = fs::path(dir).lexically_normal().string();
    if (name.find("freiburg1") != std::string::npos)
      cam = {517.3, 516.5, 318.6, 255.3};
    else if (name.find("freiburg2") != std::string::npos)
      cam = {520.9, 521.0, 325.1, 249.7};
    else if (name.find("freiburg3") != std::string::npos)
      cam = {535.4, 539.2, 320.1, 247.6};
    else
      return fail("tum: " + dir + " does not name freiburg1/2/3; give K=fx:fy:cx:cy");
  }
  const fs::path rgb_path = fs::path(dir) / "rgb.txt", gt_path = fs::path(dir) / "groundtruth.txt";
  const auto rgb = ReadLines(rgb_path, error);
  if (!rgb) return std::nullopt;
  const auto gt = ReadLines(gt_path, error);
  if (!gt) return std::nullopt;
  std::vector<std::pair<double, Eigen::Matrix4d>> poses;  // world_from_cam by timestamp
  for (const Line& l : *gt) {
    std::vector<double> v;
    if (l.tokens.size() != 8 || !Numbers(l, 0, 8, &v))
      return fail(Where(gt_path, l) + "expected 'timestamp tx ty tz qx qy qz qw'");
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      return fail(Where(gt_path, l) + "quaternion is not a rotation (norm " +
                  std::to_string(q.norm()) + ")");
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
    T.topRightCorner<3, 1>() << v[1], v[2], v[3];
    poses.emplace_back(v[0], T);
  }
  std::sort(poses.begin(), poses.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  struct Frame {
    int line;
    fs::path image;
    Eigen::Matrix4d pose;
  };
  std::vector<Frame> frames;
  for (const Line& l : *rgb) {
    double ts;
    if (l.tokens.size() != 2 || !ToDouble(l.tokens[0], &ts))
      return fail(Where(rgb_path, l) + "expected 'timestamp filename'");
    auto it = std::lower_bound(poses.begin(), poses.end(), ts,
                               [](const auto& p, double t) { return p.first < t; });
    double best = o.max_dt;
    const Eigen::Matrix4d* pose = nullptr;
    for (auto c : {it, it == poses.begin() ? it : it - 1})
      if (c != poses.end() && std::abs(c->first - ts) <= best) {
        best = std::abs(c->first - ts);
        pose = &c->second;
      }
    if (!pose)
      return fail(Where(rgb_path, l) + "no groundtruth.txt entry within " +
                  std::to_string(o.max_dt) + " s of " + l.tokens[0]);
    frames.push_back({l.number, fs::path(dir) / l.tokens[1], *pose});
  }
  std::vector<PairRecord> out;
  for (size_t i = 0; i + o.gap < frames.size(); i += o.stride)
    out.push_back(MakePair(frames[i].line, frames[i].image, frames[i + o.gap].image, cam, cam,
                           RelativeFromWorldPoses(frames[i].pose, frames[i + o.gap].pose)));
  return out;
}

// -------------------------------------------------------------------------------------- KITTI

std::optional<std::vector<PairRecord>> ReadKitti(const std::string& seq_dir, const KittiOptions& o,
                                                 std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<std::vector<PairRecord>> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (o.gap < 1 || o.stride < 1) return fail("kitti: gap and stride must be positive");
  const fs::path seq(seq_dir);
  const fs::path calib_path = seq / "calib.txt";
  const auto calib = ReadLines(calib_path, error);
  if (!calib) return std::nullopt;
  std::optional<Camera> cam;
  for (const Line& l : *calib) {
    if (l.tokens.empty() || l.tokens[0] != "P0:") continue;
    std::vector<double> p;
    if (!Numbers(l, 1, 12, &p)) return fail(Where(calib_path, l) + "P0 needs 12 numbers");
    if (p[1] != 0.0 || p[4] != 0.0) return fail(Where(calib_path, l) + "P0 has skew");
    cam = Camera{p[0], p[5], p[2], p[6]};
    if (!cam->IsValid()) return fail(Where(calib_path, l) + "P0 has a non-positive focal length");
  }
  if (!cam) return fail(calib_path.string() + ": no P0 line");
  fs::path poses_path = o.poses_file;
  if (poses_path.empty()) {
    poses_path = seq / "poses.txt";
    if (!fs::exists(poses_path))
      poses_path = seq.parent_path().parent_path() / "poses" / (seq.filename().string() + ".txt");
  }
  const auto lines = ReadLines(poses_path, error);
  if (!lines) return std::nullopt;
  std::vector<Eigen::Matrix4d> poses;  // world_from_cam0 of each frame
  std::vector<int> line_of;
  for (const Line& l : *lines) {
    std::vector<double> v;
    if (l.tokens.size() != 12 || !Numbers(l, 0, 12, &v))
      return fail(Where(poses_path, l) + "expected 12 numbers (3x4 row-major)");
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    for (int k = 0; k < 12; ++k) T(k / 4, k % 4) = v[k];
    if (!IsRotation(T.topLeftCorner<3, 3>()))
      return fail(Where(poses_path, l) + "pose rotation is not a rotation matrix");
    poses.push_back(T);
    line_of.push_back(l.number);
  }
  auto image = [&](size_t i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", i);
    return seq / "image_0" / name;
  };
  std::vector<PairRecord> out;
  for (size_t i = 0; i + o.gap < poses.size(); i += o.stride)
    out.push_back(MakePair(line_of[i], image(i), image(i + o.gap), *cam, *cam,
                           RelativeFromWorldPoses(poses[i], poses[i + o.gap])));
  return out;
}

// ------------------------------------------------------------------------------------- COLMAP

std::optional<std::vector<PairRecord>> ReadColmap(const std::string& model_dir,
                                                  const ColmapOptions& o, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<std::vector<PairRecord>> {
    if (error) *error = why;
    return std::nullopt;
  };
  const fs::path model(model_dir);
  const fs::path cameras_path = model / "cameras.txt", images_path = model / "images.txt";
  const auto cam_lines = ReadLines(cameras_path, error);
  if (!cam_lines) return std::nullopt;
  std::map<std::string, Camera> cameras;
  for (const Line& l : *cam_lines) {
    if (l.tokens.size() < 5)
      return fail(Where(cameras_path, l) + "expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]'");
    const std::string& m = l.tokens[1];
    std::vector<double> p;
    if (!Numbers(l, 4, l.tokens.size() - 4, &p))
      return fail(Where(cameras_path, l) + "parameters must be numbers");
    Camera c;
    if (m == "SIMPLE_PINHOLE" && p.size() == 3)
      c = {p[0], p[0], p[1], p[2]};
    else if (m == "PINHOLE" && p.size() == 4)
      c = {p[0], p[1], p[2], p[3]};
    else if ((m == "SIMPLE_RADIAL" && p.size() == 4 && p[3] == 0.0) ||
             (m == "RADIAL" && p.size() == 5 && p[3] == 0.0 && p[4] == 0.0))
      c = {p[0], p[0], p[1], p[2]};
    else
      return fail(Where(cameras_path, l) + "camera model " + m +
                  " with distortion is not supported; undistort first (colmap image_undistorter)");
    if (!c.IsValid()) return fail(Where(cameras_path, l) + "non-positive focal length");
    // COLMAP puts the centre of the top-left pixel at (0.5, 0.5); OpenCV at (0, 0).
    c.cx -= 0.5;
    c.cy -= 0.5;
    cameras[l.tokens[0]] = c;
  }
  const auto img_lines = ReadLines(images_path, error);
  if (!img_lines) return std::nullopt;
  struct Image {
    int line;
    std::string name, camera;
    Eigen::Matrix4d cam_from_world;
    std::set<long> points;
  };
  std::vector<Image> images;
  // images.txt alternates a pose line and a points line; ReadLines drops an empty points line, so
  // a pose line is recognized by its 10 tokens with a quaternion.
  for (size_t i = 0; i < img_lines->size(); ++i) {
    const Line& l = (*img_lines)[i];
    std::vector<double> v;
    if (l.tokens.size() != 10 || !Numbers(l, 1, 7, &v))
      return fail(Where(images_path, l) +
                  "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME'");
    const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      return fail(Where(images_path, l) + "quaternion is not a rotation");
    if (!cameras.count(l.tokens[8]))
      return fail(Where(images_path, l) + "unknown CAMERA_ID " + l.tokens[8]);
    Image im;
    im.line = l.number;
    im.camera = l.tokens[8];
    im.name = l.tokens[9];
    im.cam_from_world.setIdentity();
    im.cam_from_world.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
    im.cam_from_world.topRightCorner<3, 1>() << v[4], v[5], v[6];
    if (i + 1 < img_lines->size() && (*img_lines)[i + 1].number == l.number + 1) {
      const Line& pts = (*img_lines)[++i];
      if (pts.tokens.size() % 3 != 0)
        return fail(Where(images_path, pts) + "expected 'X Y POINT3D_ID' triples");
      for (size_t k = 2; k < pts.tokens.size(); k += 3) {
        const long id = std::atol(pts.tokens[k].c_str());
        if (id >= 0) im.points.insert(id);
      }
    }
    images.push_back(std::move(im));
  }
  fs::path images_dir = o.images_dir;
  if (images_dir.empty()) {
    images_dir = model.parent_path() / "images";
    if (!fs::exists(images_dir)) images_dir = model.parent_path().parent_path() / "images";
  }
  std::vector<std::pair<size_t, size_t>> chosen;
  if (!o.pairs_file.empty()) {
    std::map<std::string, size_t> by_name;
    for (size_t i = 0; i < images.size(); ++i) by_name[images[i].name] = i;
    const auto lines = ReadLines(o.pairs_file, error);
    if (!lines) return std::nullopt;
    for (const Line& l : *lines) {
      if (l.tokens.size() < 2 || !by_name.count(l.tokens[0]) || !by_name.count(l.tokens[1]))
        return fail(Where(o.pairs_file, l) + "expected two image names of the model");
      chosen.emplace_back(by_name[l.tokens[0]], by_name[l.tokens[1]]);
    }
  } else {
    std::vector<std::tuple<size_t, size_t, size_t>> scored;  // shared points, i, j
    for (size_t i = 0; i < images.size(); ++i)
      for (size_t j = i + 1; j < images.size(); ++j) {
        size_t shared = 0;
        for (long id : images[i].points) shared += images[j].points.count(id);
        if (static_cast<int>(shared) >= o.min_covisible) scored.emplace_back(shared, i, j);
      }
    std::sort(scored.begin(), scored.end(),
              [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
    if (static_cast<int>(scored.size()) > o.max_pairs) scored.resize(o.max_pairs);
    for (const auto& [s, i, j] : scored) chosen.emplace_back(i, j);
  }
  std::vector<PairRecord> out;
  for (const auto& [i, j] : chosen) {
    const Image &a = images[i], &b = images[j];
    out.push_back(MakePair(a.line, images_dir / a.name, images_dir / b.name, cameras[a.camera],
                           cameras[b.camera], b.cam_from_world * a.cam_from_world.inverse()));
  }
  return out;
}

// --------------------------------------------------------------------------------------- spec

namespace {
constexpr const char* kDatasetKinds = "tum, kitti, colmap, pairs, demon-h5, scannet-banet";
}  // namespace

std::optional<std::vector<PairRecord>> ReadDataset(const std::string& spec, std::string* error) {
  const size_t colon = spec.find(':');
  if (colon == std::string::npos) {
    if (error)
      *error = "dataset '" + spec + "' must be KIND:PATH (" + std::string(kDatasetKinds) + ")";
    return std::nullopt;
  }
  const std::string kind = spec.substr(0, colon);
  std::vector<std::string> parts;
  std::stringstream ss(spec.substr(colon + 1));
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  if (parts.empty() || parts[0].empty()) {
    if (error) *error = "dataset '" + spec + "' has no path";
    return std::nullopt;
  }
  std::map<std::string, std::string> kv;
  for (size_t i = 1; i < parts.size(); ++i) {
    const size_t eq = parts[i].find('=');
    if (eq == std::string::npos) {
      if (error) *error = "dataset option '" + parts[i] + "' must be key=value";
      return std::nullopt;
    }
    kv[parts[i].substr(0, eq)] = parts[i].substr(eq + 1);
  }
  auto take_int = [&](const char* key, int* v) {
    if (!kv.count(key)) return true;
    try {
      *v = std::stoi(kv[key]);
    } catch (const std::exception&) {
      return false;
    }
    kv.erase(key);
    return true;
  };
  auto bad = [&](const std::string& why) -> std::optional<std::vector<PairRecord>> {
    if (error) *error = "dataset '" + spec + "': " + why;
    return std::nullopt;
  };
  std::optional<std::vector<PairRecord>> out;
  if (kind == "pairs") {
    out = ReadPairsFile(parts[0], error);
  } else if (kind == "tum") {
    TumOptions o;
    if (!take_int("gap", &o.gap) || !take_int("stride", &o.stride))
      return bad("gap/stride must be integers");
    if (kv.count("max_dt")) {
      if (!ToDouble(kv["max_dt"], &o.max_dt)) return bad("max_dt must be a number");
      kv.erase("max_dt");
    }
    if (kv.count("K")) {
      std::string k = kv["K"];
      std::replace(k.begin(), k.end(), ':', ',');
      o.camera = Camera::Parse(k);
      if (!o.camera || !o.camera->IsValid())
        return bad("K must be fx:fy:cx:cy with positive focal lengths");
      kv.erase("K");
    }
    if (!kv.empty()) return bad("unknown option " + kv.begin()->first);
    out = ReadTum(parts[0], o, error);
  } else if (kind == "kitti") {
    KittiOptions o;
    if (!take_int("gap", &o.gap) || !take_int("stride", &o.stride))
      return bad("gap/stride must be integers");
    if (kv.count("poses")) o.poses_file = kv["poses"], kv.erase("poses");
    if (!kv.empty()) return bad("unknown option " + kv.begin()->first);
    out = ReadKitti(parts[0], o, error);
  } else if (kind == "colmap") {
    ColmapOptions o;
    if (!take_int("min_covisible", &o.min_covisible) || !take_int("max_pairs", &o.max_pairs))
      return bad("min_covisible/max_pairs must be integers");
    if (kv.count("images")) o.images_dir = kv["images"], kv.erase("images");
    if (kv.count("pairs")) o.pairs_file = kv["pairs"], kv.erase("pairs");
    if (!kv.empty()) return bad("unknown option " + kv.begin()->first);
    out = ReadColmap(parts[0], o, error);
  } else if (kind == "demon-h5") {
    if (!kv.empty()) return bad("unknown option " + kv.begin()->first);
    out = ReadDemonH5(parts[0], error);
  } else if (kind == "scannet-banet") {
    ScannetBanetOptions o;
    if (!take_int("width", &o.width) || !take_int("height", &o.height))
      return bad("width/height must be integers");
    if (kv.count("root")) o.root = kv["root"], kv.erase("root");
    if (!kv.empty()) return bad("unknown option " + kv.begin()->first);
    out = ReadScannetBanet(parts[0], o, error);
  } else {
    return bad("unknown kind '" + kind + "' (" + kDatasetKinds + ")");
  }
  return out;
}

}  // namespace uafusion
