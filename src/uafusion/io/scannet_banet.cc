#include "uafusion/io/scannet_banet.h"

#include <Eigen/Geometry>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace uafusion {

namespace {

namespace fs = std::filesystem;

bool ReadMatrix4(const fs::path& path, Eigen::Matrix4d* M, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path.string() + ": cannot open";
    return false;
  }
  // strtod, not operator>>, so that ScanNet's "-inf" rows parse (and are then rejected).
  std::string tok;
  for (int i = 0; i < 16; ++i) {
    char* end = nullptr;
    // The whole token must be the number (an embedded NUL would end strtod early).
    if (!(in >> tok) || ((*M)(i / 4, i % 4) = std::strtod(tok.c_str(), &end),
                         end == tok.c_str() || end != tok.c_str() + tok.size())) {
      *error = path.string() + ": not a 4x4 matrix";
      return false;
    }
  }
  if (!M->allFinite()) {
    *error = path.string() + ": has inf or nan (ScanNet marks frames without tracking so)";
    return false;
  }
  return true;
}

// A SensReader export names frames <id>.jpg; some exports keep frame-XXXXXX.color.jpg.
fs::path ColourPath(const fs::path& scene, int id) {
  const fs::path plain = scene / "color" / (std::to_string(id) + ".jpg");
  if (fs::exists(plain)) return plain;
  char name[64];
  std::snprintf(name, sizeof(name), "frame-%06d.color.jpg", id);
  return scene / "rgb" / name;
}

}  // namespace

std::optional<std::vector<PairRecord>> ReadScannetBanet(const std::string& list,
                                                        const ScannetBanetOptions& o,
                                                        std::string* error) {
  std::ifstream in(list);
  if (!in) {
    *error = list + ": cannot open";
    return std::nullopt;
  }
  if (o.root.empty() || !fs::is_directory(o.root)) {
    *error = list + ": the ScanNet export root '" + o.root + "' is not a folder (give ,root=DIR)";
    return std::nullopt;
  }
  // Frame ids of at most 9 digits fit an int. libstdc++'s regex recurses per character, so a
  // line is matched only when it is of a path's length.
  static const std::regex frame_re(R"(.*/(scene\d{4}_\d{2})/rgb/frame-(\d{1,9})\.color\.jpg\s*)");
  constexpr size_t kMaxLine = 4096;
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line.find_first_not_of(" \t\r") != std::string::npos)
      lines.push_back(line);
  if (lines.size() % 4 != 0) {
    *error = list + ": " + std::to_string(lines.size()) + " lines, not a multiple of 4";
    return std::nullopt;
  }
  std::vector<PairRecord> out;
  for (size_t i = 0; i < lines.size(); i += 4) {
    std::smatch m0, m1;
    if (lines[i].size() > kMaxLine || lines[i + 1].size() > kMaxLine ||
        !std::regex_match(lines[i], m0, frame_re) ||
        !std::regex_match(lines[i + 1], m1, frame_re) || m0[1] != m1[1]) {
      *error = list + ":" + std::to_string(i + 1) +
               ": expected two .../sceneXXXX_XX/rgb/frame-N.color.jpg lines of one scene";
      return std::nullopt;
    }
    const fs::path scene = fs::path(o.root) / m0[1].str();
    const int id0 = std::stoi(m0[2]), id1 = std::stoi(m1[2]);
    Eigen::Matrix4d c2w0, c2w1, K4;
    if (!ReadMatrix4(scene / "pose" / (std::to_string(id0) + ".txt"), &c2w0, error) ||
        !ReadMatrix4(scene / "pose" / (std::to_string(id1) + ".txt"), &c2w1, error) ||
        !ReadMatrix4(scene / "intrinsic" / "intrinsic_depth.txt", &K4, error))
      return std::nullopt;
    PairRecord r;
    r.line = static_cast<int>(i) + 1;
    r.image0 = ColourPath(scene, id0).string();
    r.image1 = ColourPath(scene, id1).string();
    r.has_intrinsics = true;
    r.camera0 = r.camera1 = Camera{K4(0, 0), K4(1, 1), K4(0, 2), K4(1, 2)};
    if (!r.camera0.IsValid()) {
      *error = (scene / "intrinsic" / "intrinsic_depth.txt").string() +
               ": needs focal lengths in [0.001, 1e8] px and |cx|, |cy| <= 1e8";
      return std::nullopt;
    }
    r.resize_width = o.width;
    r.resize_height = o.height;
    r.has_ground_truth = true;
    r.cam1_from_cam0 = c2w1.inverse() * c2w0;
    const Eigen::Matrix3d R = r.cam1_from_cam0.topLeftCorner<3, 3>();
    // Written so that NaN (a singular pose inverted) fails too.
    if (!((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-3) ||
        !(r.cam1_from_cam0.topRightCorner<3, 1>().cwiseAbs().maxCoeff() <= 1e100)) {
      *error = list + ":" + std::to_string(i + 1) + ": the poses do not give a rotation";
      return std::nullopt;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace uafusion
