#include "uafusion/io/pairs_file.h"

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "uafusion/util/parse_number.h"

namespace uafusion {

namespace {
// Rotations are quarter turns; beyond this they are not a number anyone means, and casting a
// larger double to int is undefined.
constexpr double kMaxQuarterTurns = 1e6;
// Metric translations beyond this overflow the norm the errors are computed from.
constexpr double kMaxTranslation = 1e100;
}  // namespace

std::string PairRecordProblem(const PairRecord& r) {
  if (r.has_intrinsics && !(r.camera0.IsValid() && r.camera1.IsValid()))
    return "K0/K1 needs focal lengths in [0.001, 1e8] px and |cx|, |cy| <= 1e8";
  if (!r.has_ground_truth) return "";
  const Eigen::Matrix3d R = r.cam1_from_cam0.topLeftCorner<3, 3>();
  // Written so that NaN (entries whose products overflow) fails too.
  if (!((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-3) ||
      !(R.determinant() > 0.0))
    return "T_0to1 rotation is not a rotation matrix";
  if (!((r.cam1_from_cam0.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() <= 1e-9))
    return "T_0to1 last row must be 0 0 0 1";
  if (!(r.cam1_from_cam0.topRightCorner<3, 1>().cwiseAbs().maxCoeff() <= kMaxTranslation))
    return "T_0to1 translation is out of range (|t_i| <= 1e100)";
  return "";
}

std::optional<std::vector<PairRecord>> ReadPairsFile(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = "cannot open pairs file " + path;
    return std::nullopt;
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::vector<PairRecord> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    // A UTF-8 byte-order mark (editors on Windows write one) is not part of the first name.
    if (line_no == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    auto fail = [&](const std::string& why) {
      if (error) *error = where + why;
      return std::nullopt;
    };
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::vector<std::string> tok;
    for (std::string t; ss >> t;) tok.push_back(t);
    if (tok.size() != 2 && tok.size() != 4 && tok.size() != 22 && tok.size() != 38)
      return fail(
          "expected 2, 4, 22 or 38 fields (img0 img1 rot0 rot1 K0[9] K1[9] T_0to1[16]), got " +
          std::to_string(tok.size()));
    PairRecord r;
    r.line = line_no;
    r.image0 = (dir / tok[0]).string();
    r.image1 = (dir / tok[1]).string();
    std::vector<double> v(tok.size(), 0.0);
    for (size_t i = 2; i < tok.size(); ++i)
      if (!ParseDouble(tok[i], &v[i]))
        return fail("field " + std::to_string(i + 1) + " '" + tok[i] + "' is not a number");
    if (tok.size() >= 4) {
      for (int k : {2, 3})
        if (v[k] != std::round(v[k]) || std::abs(v[k]) > kMaxQuarterTurns)
          return fail("rot0/rot1 must be integers (quarter turns), |rot| <= 1e6");
      r.rot0 = static_cast<int>(v[2]);
      r.rot1 = static_cast<int>(v[3]);
    }
    if (tok.size() >= 22) {
      Eigen::Matrix3d K0, K1;
      for (int i = 0; i < 9; ++i) {
        K0(i / 3, i % 3) = v[4 + i];
        K1(i / 3, i % 3) = v[13 + i];
      }
      const auto c0 = Camera::FromK(K0), c1 = Camera::FromK(K1);
      if (!c0 || !c1) return fail("K0/K1 is not a calibration matrix [fx 0 cx; 0 fy cy; 0 0 1]");
      r.has_intrinsics = true;
      r.camera0 = *c0;
      r.camera1 = *c1;
    }
    if (tok.size() == 38) {
      for (int i = 0; i < 16; ++i) r.cam1_from_cam0(i / 4, i % 4) = v[22 + i];
      r.has_ground_truth = true;
    }
    if (const std::string why = PairRecordProblem(r); !why.empty()) return fail(why);
    out.push_back(r);
  }
  return out;
}

}  // namespace uafusion
