#include "uafusion/io/dataset_readers.h"

#include "uafusion/io/demon_h5.h"
#include "uafusion/io/scannet_banet.h"
#include "uafusion/util/parse_number.h"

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

// Numbers from tokens[first, first + count); false on a non-number.
bool Numbers(const Line& l, size_t first, size_t count, std::vector<double>* v) {
  if (l.tokens.size() < first + count) return false;
  v->resize(count);
  for (size_t i = 0; i < count; ++i)
    if (!ParseDouble(l.tokens[first + i], &(*v)[i])) return false;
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
                    const Camera& c1, const Eigen::Matrix4d& cam1_from_cam0) {
  PairRecord r;
  r.line = line;
  r.image0 = img0.string();
  r.image1 = img1.string();
  r.has_intrinsics = true;
  r.camera0 = c0;
  r.camera1 = c1;
  r.has_ground_truth = true;
  r.cam1_from_cam0 = cam1_from_cam0;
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
    if (l.tokens.size() != 2 || !ParseDouble(l.tokens[0], &ts))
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
    if (!cam->IsValid())
      return fail(Where(calib_path, l) + "P0 has a focal length outside [0.001, 1e8] px");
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

namespace {

// A COLMAP image: its pose line, and the 3D points it observes (for covisibility).
struct ColmapImage {
  int line;
  std::string name, camera;
  Eigen::Matrix4d cam_from_world;
  std::set<long> points;
};

bool Fail(const std::string& why, std::string* error) {
  if (error) *error = why;
  return false;
}

// cameras.txt: pinhole models only (a distortion-free radial model is accepted as pinhole).
bool ReadColmapCameras(const fs::path& path, std::map<std::string, Camera>* cameras,
                       std::string* error) {
  const auto lines = ReadLines(path, error);
  if (!lines) return false;
  for (const Line& l : *lines) {
    if (l.tokens.size() < 5)
      return Fail(Where(path, l) + "expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]'", error);
    const std::string& m = l.tokens[1];
    std::vector<double> p;
    if (!Numbers(l, 4, l.tokens.size() - 4, &p))
      return Fail(Where(path, l) + "parameters must be numbers", error);
    Camera c;
    if (m == "SIMPLE_PINHOLE" && p.size() == 3)
      c = {p[0], p[0], p[1], p[2]};
    else if (m == "PINHOLE" && p.size() == 4)
      c = {p[0], p[1], p[2], p[3]};
    else if ((m == "SIMPLE_RADIAL" && p.size() == 4 && p[3] == 0.0) ||
             (m == "RADIAL" && p.size() == 5 && p[3] == 0.0 && p[4] == 0.0))
      c = {p[0], p[0], p[1], p[2]};
    else
      return Fail(Where(path, l) + "camera model " + m +
                      " with distortion is not supported; undistort first (colmap "
                      "image_undistorter)",
                  error);
    if (!c.IsValid()) return Fail(Where(path, l) + "focal length outside [0.001, 1e8] px", error);
    // COLMAP puts the centre of the top-left pixel at (0.5, 0.5); OpenCV at (0, 0).
    c.cx -= 0.5;
    c.cy -= 0.5;
    (*cameras)[l.tokens[0]] = c;
  }
  return true;
}

// images.txt alternates a pose line and a points line; ReadLines drops an empty points line, so a
// pose line is recognized by its 10 tokens with a quaternion.
bool ReadColmapImages(const fs::path& path, const std::map<std::string, Camera>& cameras,
                      std::vector<ColmapImage>* images, std::string* error) {
  const auto lines = ReadLines(path, error);
  if (!lines) return false;
  for (size_t i = 0; i < lines->size(); ++i) {
    const Line& l = (*lines)[i];
    std::vector<double> v;
    if (l.tokens.size() != 10 || !Numbers(l, 1, 7, &v))
      return Fail(Where(path, l) + "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME'",
                  error);
    const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      return Fail(Where(path, l) + "quaternion is not a rotation", error);
    if (!cameras.count(l.tokens[8]))
      return Fail(Where(path, l) + "unknown CAMERA_ID " + l.tokens[8], error);
    ColmapImage im;
    im.line = l.number;
    im.camera = l.tokens[8];
    im.name = l.tokens[9];
    im.cam_from_world.setIdentity();
    im.cam_from_world.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
    im.cam_from_world.topRightCorner<3, 1>() << v[4], v[5], v[6];
    if (i + 1 < lines->size() && (*lines)[i + 1].number == l.number + 1) {
      const Line& pts = (*lines)[++i];
      if (pts.tokens.size() % 3 != 0)
        return Fail(Where(path, pts) + "expected 'X Y POINT3D_ID' triples", error);
      for (size_t k = 2; k < pts.tokens.size(); k += 3) {
        const long id = std::atol(pts.tokens[k].c_str());
        if (id >= 0) im.points.insert(id);
      }
    }
    images->push_back(std::move(im));
  }
  return true;
}

// The pairs of a pairs file of image names, in its order.
bool ColmapPairsFromFile(const std::string& pairs_file, const std::vector<ColmapImage>& images,
                         std::vector<std::pair<size_t, size_t>>* chosen, std::string* error) {
  std::map<std::string, size_t> by_name;
  for (size_t i = 0; i < images.size(); ++i) by_name[images[i].name] = i;
  const auto lines = ReadLines(pairs_file, error);
  if (!lines) return false;
  for (const Line& l : *lines) {
    if (l.tokens.size() < 2 || !by_name.count(l.tokens[0]) || !by_name.count(l.tokens[1]))
      return Fail(Where(pairs_file, l) + "expected two image names of the model", error);
    chosen->emplace_back(by_name[l.tokens[0]], by_name[l.tokens[1]]);
  }
  return true;
}

// The most covisible pairs (at least min_covisible shared 3D points), most shared first.
std::vector<std::pair<size_t, size_t>> MostCovisiblePairs(const std::vector<ColmapImage>& images,
                                                          const ColmapOptions& o) {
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
  std::vector<std::pair<size_t, size_t>> chosen;
  for (const auto& [s, i, j] : scored) chosen.emplace_back(i, j);
  return chosen;
}

}  // namespace

std::optional<std::vector<PairRecord>> ReadColmap(const std::string& model_dir,
                                                  const ColmapOptions& o, std::string* error) {
  const fs::path model(model_dir);
  std::map<std::string, Camera> cameras;
  std::vector<ColmapImage> images;
  if (!ReadColmapCameras(model / "cameras.txt", &cameras, error) ||
      !ReadColmapImages(model / "images.txt", cameras, &images, error))
    return std::nullopt;
  fs::path images_dir = o.images_dir;
  if (images_dir.empty()) {
    images_dir = model.parent_path() / "images";
    if (!fs::exists(images_dir)) images_dir = model.parent_path().parent_path() / "images";
  }
  std::vector<std::pair<size_t, size_t>> chosen;
  if (!o.pairs_file.empty()) {
    if (!ColmapPairsFromFile(o.pairs_file, images, &chosen, error)) return std::nullopt;
  } else {
    chosen = MostCovisiblePairs(images, o);
  }
  std::vector<PairRecord> out;
  for (const auto& [i, j] : chosen) {
    const ColmapImage &a = images[i], &b = images[j];
    out.push_back(MakePair(a.line, images_dir / a.name, images_dir / b.name, cameras[a.camera],
                           cameras[b.camera], b.cam_from_world * a.cam_from_world.inverse()));
  }
  return out;
}

// --------------------------------------------------------------------------------------- spec

namespace {

constexpr const char* kDatasetKinds = "tum, kitti, colmap, pairs, demon-h5, scannet-banet";

// KIND:PATH[,key=value...]: options are taken one by one; what is left over is an error.
struct DatasetSpec {
  std::string kind, path;
  std::map<std::string, std::string> options;

  bool TakeInt(const char* key, int* v) {
    if (!options.count(key)) return true;
    try {
      *v = std::stoi(options[key]);
    } catch (const std::exception&) {
      return false;
    }
    options.erase(key);
    return true;
  }
  bool TakeDouble(const char* key, double* v) {
    if (!options.count(key)) return true;
    if (!ParseDouble(options[key], v)) return false;
    options.erase(key);
    return true;
  }
  template <typename T>
  void TakeString(const char* key, T* v) {
    if (options.count(key)) *v = options[key], options.erase(key);
  }
};

// nullopt with *error when the spec is not KIND:PATH[,key=value...].
std::optional<DatasetSpec> ParseDatasetSpec(const std::string& spec, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<DatasetSpec> {
    if (error) *error = why;
    return std::nullopt;
  };
  const size_t colon = spec.find(':');
  if (colon == std::string::npos)
    return fail("dataset '" + spec + "' must be KIND:PATH (" + std::string(kDatasetKinds) + ")");
  DatasetSpec d;
  d.kind = spec.substr(0, colon);
  std::vector<std::string> parts;
  std::stringstream ss(spec.substr(colon + 1));
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  if (parts.empty() || parts[0].empty()) return fail("dataset '" + spec + "' has no path");
  d.path = parts[0];
  for (size_t i = 1; i < parts.size(); ++i) {
    const size_t eq = parts[i].find('=');
    if (eq == std::string::npos) return fail("dataset option '" + parts[i] + "' must be key=value");
    d.options[parts[i].substr(0, eq)] = parts[i].substr(eq + 1);
  }
  return d;
}

// The reader's options from the spec; an empty string, or why they are wrong.
std::string TumOptionsFrom(DatasetSpec* d, TumOptions* o) {
  if (!d->TakeInt("gap", &o->gap) || !d->TakeInt("stride", &o->stride))
    return "gap/stride must be integers";
  if (!d->TakeDouble("max_dt", &o->max_dt)) return "max_dt must be a number";
  if (d->options.count("K")) {
    std::string k = d->options["K"];
    std::replace(k.begin(), k.end(), ':', ',');
    o->camera = Camera::Parse(k);
    if (!o->camera || !o->camera->IsValid())
      return "K must be fx:fy:cx:cy with positive focal lengths";
    d->options.erase("K");
  }
  return "";
}

std::string KittiOptionsFrom(DatasetSpec* d, KittiOptions* o) {
  if (!d->TakeInt("gap", &o->gap) || !d->TakeInt("stride", &o->stride))
    return "gap/stride must be integers";
  d->TakeString("poses", &o->poses_file);
  return "";
}

std::string ColmapOptionsFrom(DatasetSpec* d, ColmapOptions* o) {
  if (!d->TakeInt("min_covisible", &o->min_covisible) || !d->TakeInt("max_pairs", &o->max_pairs))
    return "min_covisible/max_pairs must be integers";
  d->TakeString("images", &o->images_dir);
  d->TakeString("pairs", &o->pairs_file);
  return "";
}

std::string ScannetBanetOptionsFrom(DatasetSpec* d, ScannetBanetOptions* o) {
  if (!d->TakeInt("width", &o->width) || !d->TakeInt("height", &o->height))
    return "width/height must be integers";
  d->TakeString("root", &o->root);
  return "";
}

std::optional<std::vector<PairRecord>> ReadAnyDataset(const std::string& spec, std::string* error) {
  std::optional<DatasetSpec> d = ParseDatasetSpec(spec, error);
  if (!d) return std::nullopt;
  auto bad = [&](const std::string& why) -> std::optional<std::vector<PairRecord>> {
    if (error) *error = "dataset '" + spec + "': " + why;
    return std::nullopt;
  };
  // Runs a reader once its options are taken and none is left over.
  auto run = [&](const std::string& why, auto read) -> std::optional<std::vector<PairRecord>> {
    if (!why.empty()) return bad(why);
    if (!d->options.empty()) return bad("unknown option " + d->options.begin()->first);
    return read();
  };
  const std::string& path = d->path;
  if (d->kind == "pairs") return ReadPairsFile(path, error);
  if (d->kind == "tum") {
    TumOptions o;
    return run(TumOptionsFrom(&*d, &o), [&] { return ReadTum(path, o, error); });
  }
  if (d->kind == "kitti") {
    KittiOptions o;
    return run(KittiOptionsFrom(&*d, &o), [&] { return ReadKitti(path, o, error); });
  }
  if (d->kind == "colmap") {
    ColmapOptions o;
    return run(ColmapOptionsFrom(&*d, &o), [&] { return ReadColmap(path, o, error); });
  }
  if (d->kind == "demon-h5")
    return run("", [&]() -> std::optional<std::vector<PairRecord>> {
      if (const std::string crash = DemonH5CrashProblem(path); !crash.empty()) {
        if (error) *error = crash;
        return std::nullopt;
      }
      return ReadDemonH5(path, error);
    });
  if (d->kind == "scannet-banet") {
    ScannetBanetOptions o;
    return run(ScannetBanetOptionsFrom(&*d, &o), [&] { return ReadScannetBanet(path, o, error); });
  }
  return bad("unknown kind '" + d->kind + "' (" + kDatasetKinds + ")");
}

}  // namespace

std::optional<std::vector<PairRecord>> ReadDataset(const std::string& spec, std::string* error) {
  auto pairs = ReadAnyDataset(spec, error);
  if (!pairs) return std::nullopt;
  for (const PairRecord& r : *pairs)
    if (const std::string why = PairRecordProblem(r); !why.empty()) {
      if (error) *error = "dataset '" + spec + "': record " + std::to_string(r.line) + ": " + why;
      return std::nullopt;
    }
  return pairs;
}

}  // namespace uafusion
