#include "uafusion/features/match_import.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "uafusion/features/npz_reader.h"

namespace uafusion {

namespace {
// Pixel coordinates beyond this are no image's; K^-1 x of larger ones loses every digit.
constexpr double kMaxPixel = 1e7;
bool IsPixel(double v) { return std::abs(v) <= kMaxPixel; }  // false on NaN too
}  // namespace

std::optional<Correspondences> ReadMatchesText(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = "cannot open matches file " + path;
    return std::nullopt;
  }
  Correspondences c;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    std::vector<double> v;
    double x;
    while (ss >> x) v.push_back(x);
    if (!ss.eof()) {
      if (error) *error = path + ":" + std::to_string(line_no) + ": not a number";
      return std::nullopt;
    }
    if (v.empty()) continue;
    if (v.size() != 4 && v.size() != 5) {
      if (error)
        *error = path + ":" + std::to_string(line_no) + ": expected 'x0 y0 x1 y1 [score]', got " +
                 std::to_string(v.size()) + " numbers";
      return std::nullopt;
    }
    for (size_t k = 0; k < v.size(); ++k)
      if (!std::isfinite(v[k]) || (k < 4 && !IsPixel(v[k]))) {
        if (error)
          *error = path + ":" + std::to_string(line_no) +
                   ": coordinates must be finite pixels within +-1e7 (and the score finite)";
        return std::nullopt;
      }
    c.Add({v[0], v[1]}, {v[2], v[3]}, v.size() == 5 ? v[4] : 1.0);
  }
  return c;
}

std::optional<Correspondences> ReadMatchesNpz(const std::string& path, std::string* error) {
  auto arrays = ReadNpz(path, error);
  if (!arrays) return std::nullopt;
  for (const char* key : {"keypoints0", "keypoints1", "matches"})
    if (!arrays->count(key)) {
      if (error) *error = path + ": missing array '" + key + "'";
      return std::nullopt;
    }
  const NpyArray& k0 = arrays->at("keypoints0");
  const NpyArray& k1 = arrays->at("keypoints1");
  const NpyArray& m = arrays->at("matches");
  const NpyArray* conf =
      arrays->count("match_confidence") ? &arrays->at("match_confidence") : nullptr;
  const size_t n0 = k0.shape.empty() ? 0 : k0.shape[0];
  const size_t n1 = k1.shape.empty() ? 0 : k1.shape[0];
  // Counts from the data read, which ParseNpy checked against the shapes.
  if (k0.shape.size() != 2 || k0.shape[1] != 2 || k1.shape.size() != 2 || k1.shape[1] != 2 ||
      k0.data.size() != 2 * n0 || k1.data.size() != 2 * n1 || m.data.size() != n0 ||
      (conf && conf->data.size() != n0)) {
    if (error) *error = path + ": array shapes do not match SuperGlue's layout";
    return std::nullopt;
  }
  Correspondences c;
  for (size_t i = 0; i < n0; ++i) {
    const double j = m.data[i];
    // An index (float dtypes too): NaN or 2.5 is an error, not cast to size_t (undefined).
    if (!(j == std::floor(j))) {
      if (error) *error = path + ": matches[" + std::to_string(i) + "] is not an integer index";
      return std::nullopt;
    }
    if (j < 0) continue;
    if (j >= static_cast<double>(n1)) {
      if (error) *error = path + ": matches[" + std::to_string(i) + "] is out of range";
      return std::nullopt;
    }
    const size_t jj = static_cast<size_t>(j);
    for (double v : {k0.data[2 * i], k0.data[2 * i + 1], k1.data[2 * jj], k1.data[2 * jj + 1]})
      if (!IsPixel(v)) {
        if (error) *error = path + ": keypoint coordinates must be finite pixels within +-1e7";
        return std::nullopt;
      }
    c.Add({k0.data[2 * i], k0.data[2 * i + 1]}, {k1.data[2 * jj], k1.data[2 * jj + 1]},
          conf ? conf->data[i] : 1.0);
  }
  return c;
}

std::optional<Correspondences> ImportMatches(const std::string& path, std::string* error) {
  if (path.size() > 4 && path.compare(path.size() - 4, 4, ".npz") == 0)
    return ReadMatchesNpz(path, error);
  return ReadMatchesText(path, error);
}

}  // namespace uafusion
