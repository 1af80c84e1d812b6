#include "uafusion/io/calibration_geometry.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "uafusion/io/sigma_correction_file.h"

namespace uafusion {
namespace {

// A correction as loaded from a file: SigmaCorrectionFromJson keeps the file's checksum.
SigmaCorrection Loaded(double weight) {
  SigmaCorrection c;
  c.weights(kAlpha, 0) = weight;
  c.ransac = "lo-ransac";
  return SigmaCorrectionFromJson(SigmaCorrectionToJson(c, {}));
}

TEST(CalibrationGeometry, TheCorrectionIsNamedByItsFilesChecksum) {
  GeometricPoseOptions o;
  EXPECT_EQ(SigmaCorrectionIdentity(o), "none");
  o.uncertainty.scale_by_residual_variance = false;
  EXPECT_EQ(SigmaCorrectionIdentity(o), "none, unscaled");
  o.uncertainty.scale_by_residual_variance = true;
  o.sigma_correction = Loaded(0.5);
  const nlohmann::json j = SigmaCorrectionToJson(o.sigma_correction, {});
  EXPECT_EQ(SigmaCorrectionIdentity(o), "sha256:" + j["sha256"].get<std::string>());
  o.sigma_correction.sha256.clear();  // made in code: nothing to compare
  EXPECT_EQ(SigmaCorrectionIdentity(o), "");
}

TEST(CalibrationGeometry, TheSameGeometrySaysNothingAnotherIsNamed) {
  GeometricPoseOptions fitted;
  fitted.sigma_correction = Loaded(0.5);
  fitted.sigma_correction.file = "a.json";
  SigmaCalibration c;
  EXPECT_EQ(CalibrationGeometryMismatch(c, fitted), "");  // a file from before the fields
  RecordCalibrationGeometry(fitted, &c);
  EXPECT_EQ(c.geometric_ransac, "lo-ransac");
  EXPECT_EQ(CalibrationGeometryMismatch(c, fitted), "");

  GeometricPoseOptions other = fitted;
  other.ransac.method = RansacMethod::kUsacMagsac;
  std::string m = CalibrationGeometryMismatch(c, other);
  EXPECT_NE(m.find("fitted with RANSAC lo-ransac (this run: magsac)"), std::string::npos) << m;
  EXPECT_EQ(m.find("correction"), std::string::npos) << m;

  other = fitted;
  other.sigma_correction = Loaded(0.25);  // refitted: other weights, other checksum
  other.sigma_correction.file = "b.json";
  m = CalibrationGeometryMismatch(c, other);
  EXPECT_NE(m.find("another geometric sigma correction (this run: b.json)"), std::string::npos)
      << m;
  other.sigma_correction = SigmaCorrection{};  // --sigma-correction none
  other.ransac.method = RansacMethod::kUsacMagsac;
  m = CalibrationGeometryMismatch(c, other);
  EXPECT_NE(m.find("RANSAC lo-ransac (this run: magsac) and another geometric sigma correction "
                   "(this run: none)"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("calibrate again"), std::string::npos) << m;
  EXPECT_EQ(std::count(m.begin(), m.end(), '\n'), 0);  // one line
  // The same content under another path is the same correction.
  other = fitted;
  other.sigma_correction.file = "/elsewhere/a_copy.json";
  EXPECT_EQ(CalibrationGeometryMismatch(c, other), "");
}

TEST(CalibrationGeometry, TheRecordRoundTripsThroughTheModelsJson) {
  GeometricPoseOptions o;
  o.uncertainty.scale_by_residual_variance = false;
  SigmaCalibration c;
  RecordCalibrationGeometry(o, &c);
  const SigmaCalibration back = SigmaCalibrationFromJson(ToJson(c));
  EXPECT_EQ(back.geometric_ransac, "lo-ransac");
  EXPECT_EQ(back.geometric_sigma_correction, "none, unscaled");
  // Not recorded: no keys, so a model written before them loads and saves again unchanged.
  const nlohmann::json old = ToJson(SigmaCalibration{});
  EXPECT_FALSE(old.contains("geometric_ransac"));
  EXPECT_FALSE(old.contains("geometric_sigma_correction"));
  EXPECT_EQ(SigmaCalibrationFromJson(old).geometric_ransac, "");
}

}  // namespace
}  // namespace uafusion
