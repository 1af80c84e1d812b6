#include "uafusion/io/calibration_geometry.h"

#include <vector>

namespace uafusion {

std::string SigmaCorrectionIdentity(const GeometricPoseOptions& o) {
  const SigmaCorrection& c = o.sigma_correction;
  if (c.empty()) return o.uncertainty.scale_by_residual_variance ? "none" : "none, unscaled";
  return c.sha256.empty() ? "" : "sha256:" + c.sha256;
}

void RecordCalibrationGeometry(const GeometricPoseOptions& o, SigmaCalibration* c) {
  c->geometric_ransac = ToString(o.ransac.method);
  c->geometric_sigma_correction = SigmaCorrectionIdentity(o);
}

std::string CalibrationGeometryMismatch(const SigmaCalibration& c, const GeometricPoseOptions& o) {
  std::vector<std::string> differs;
  const std::string ransac = ToString(o.ransac.method);
  if (!c.geometric_ransac.empty() && c.geometric_ransac != ransac)
    differs.push_back("RANSAC " + c.geometric_ransac + " (this run: " + ransac + ")");
  const std::string correction = SigmaCorrectionIdentity(o);
  if (!c.geometric_sigma_correction.empty() && !correction.empty() &&
      c.geometric_sigma_correction != correction) {
    const std::string name = o.sigma_correction.Name();
    differs.push_back("another geometric sigma correction (this run: " +
                      (name.empty() ? correction : name) + ")");
  }
  if (differs.empty()) return "";
  std::string line = "the model's sigma calibration was fitted with ";
  for (size_t i = 0; i < differs.size(); ++i) line += (i ? " and " : "") + differs[i];
  return line +
         ", so its geometric and fused scales may be off (calibrate again with this run's "
         "options)";
}

}  // namespace uafusion
